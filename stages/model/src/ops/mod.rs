//! Hand-written CPU kernels with their own backward (candle custom ops) for the layers that
//! dominate a training step, each with a plain-candle fallback used on other devices and as the
//! reference in the gradient checks.

pub mod activation;
pub mod bn_relu;
pub mod feature_max;
pub mod gemm;
pub mod linear_bn;
pub mod lstm_cell;
pub mod lstm_layer;
pub mod max_pool;
pub mod point_trunk;
pub mod simd;

use candle_core::{CpuStorage, DType, Layout, Result, Storage, Tensor, WithDType};

/// Whether the custom kernel applies: CPU tensors of f32 or f64.
pub fn use_custom(t: &Tensor) -> bool {
    t.device().is_cpu() && matches!(t.dtype(), DType::F32 | DType::F64)
}

/// The contiguous slice a layout addresses inside a CPU storage.
pub(crate) fn slice<'a, T: WithDType>(s: &'a CpuStorage, l: &Layout) -> Result<&'a [T]> {
    let (a, b) = l
        .contiguous_offsets()
        .ok_or_else(|| candle_core::Error::Msg("custom op: input is not contiguous".into()))?;
    Ok(&s.as_slice::<T>()?[a..b])
}

/// Runs `f` on the contiguous CPU data of `t` (copying it first only if it is strided).
pub(crate) fn with_data<T: WithDType, R>(t: &Tensor, f: impl FnOnce(&[T]) -> R) -> Result<R> {
    let t = t.contiguous()?;
    let (s, l) = t.storage_and_layout();
    match &*s {
        Storage::Cpu(cpu) => Ok(f(slice::<T>(cpu, l)?)),
        _ => Err(candle_core::Error::Msg("custom op: expected a CPU tensor".into())),
    }
}

/// A CPU tensor of `shape` holding `data`.
pub(crate) fn tensor<T: WithDType>(data: Vec<T>, shape: &[usize], like: &Tensor) -> Result<Tensor> {
    Tensor::from_vec(data, shape, like.device())
}
