//! Hand-written CPU kernels with their own backward (candle custom ops) for the layers that
//! dominate a training step, each with a plain-candle fallback used on other devices and as the
//! reference in the gradient checks.

pub mod activation;
pub mod batch_norm;
pub mod bn_relu;
pub(crate) mod dtype;
pub mod feature_max;
pub mod gemm;
pub mod linear_bn;
pub mod lstm_cell;
pub mod lstm_layer;
pub mod matmul;
pub mod max_pool;
pub mod point_trunk;
pub mod simd;

use candle_core::{CpuStorage, DType, Layout, Result, Storage, Tensor, WithDType};

thread_local! {
    /// Set inside [`with_plain_ops`]: the custom kernels stand aside on this thread.
    static PLAIN: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether the custom kernel applies: CPU tensors of f32 or f64, outside [`with_plain_ops`].
pub fn use_custom(t: &Tensor) -> bool {
    t.device().is_cpu() && matches!(t.dtype(), DType::F32 | DType::F64) && !PLAIN.with(|p| p.get())
}

/// Runs `f` with every op on its plain-candle fallback, the graph other devices (CUDA) run, so
/// that graph can be checked on the CPU against the custom kernels. Only ops dispatched on the
/// calling thread are affected; the previous setting is restored afterwards, also on a panic.
pub fn with_plain_ops<R>(f: impl FnOnce() -> R) -> R {
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            PLAIN.with(|p| p.set(self.0));
        }
    }
    let _restore = Restore(PLAIN.with(|p| p.replace(true)));
    f()
}

/// The contiguous slice a layout addresses inside a CPU storage.
pub(crate) fn slice<'a, T: WithDType>(s: &'a CpuStorage, l: &Layout) -> Result<&'a [T]> {
    let (a, b) = l.contiguous_offsets().ok_or_else(|| candle_core::Error::Msg("custom op: input is not contiguous".into()))?;
    Ok(&s.as_slice::<T>()?[a..b])
}

/// Runs `f` on the contiguous CPU data of `t` (copying it first only if it is strided).
pub(crate) fn with_data<T: WithDType, R>(t: &Tensor, f: impl FnOnce(&[T]) -> R) -> Result<R> {
    with_all(&[t], |d| f(d[0]))
}

/// Runs `f` on the contiguous CPU data of each of `ts`, in order (copying only strided ones).
pub(crate) fn with_all<T: WithDType, R>(ts: &[&Tensor], f: impl FnOnce(&[&[T]]) -> R) -> Result<R> {
    let contiguous = ts.iter().map(|t| t.contiguous()).collect::<Result<Vec<_>>>()?;
    let held: Vec<_> = contiguous.iter().map(|t| t.storage_and_layout()).collect();
    let mut data = Vec::with_capacity(held.len());
    for (s, l) in &held {
        match &**s {
            Storage::Cpu(cpu) => data.push(slice::<T>(cpu, l)?),
            _ => return Err(candle_core::Error::Msg("custom op: expected a CPU tensor".into())),
        }
    }
    Ok(f(&data))
}

/// A CPU tensor of `shape` holding `data`.
pub(crate) fn tensor<T: WithDType>(data: Vec<T>, shape: &[usize], like: &Tensor) -> Result<Tensor> {
    Tensor::from_vec(data, shape, like.device())
}

/// The gradients of a fused linear + batch-norm op as its backward returns them: of the input
/// `h` (K, N), of the kernel (K, C) and of [γ; β] (2, C), on `h`'s device.
pub(crate) type Gradients = (Option<Tensor>, Option<Tensor>, Option<Tensor>);

pub(crate) fn linear_bn_gradients<T: WithDType>(
    dh: Vec<T>,
    dw: Vec<T>,
    dgb: Vec<T>,
    (k, n, c): (usize, usize, usize),
    h: &Tensor,
) -> Result<Gradients> {
    Ok((Some(tensor(dh, &[k, n], h)?), Some(tensor(dw, &[k, c], h)?), Some(tensor(dgb, &[2, c], h)?)))
}
