//! The plain 2-D matrix product (linear layers, the recurrent cells' projections) as a custom op
//! on [`gemm::matmul`], so that it and its gradients sum in the same machine-independent order
//! as the other kernels; candle's own CPU matmul follows the detected cache sizes.

use candle_core::{CpuStorage, CustomOp2, Layout, Result, Shape, Tensor, WithDType};

use super::gemm::{self, Mat};
use super::use_custom;

struct MatMul;

/// The strided 2-D view a layout describes inside its storage.
fn view<'a, T: WithDType>(s: &'a CpuStorage, l: &Layout) -> Result<Mat<'a, T>> {
    let (rows, cols) = l.shape().dims2()?;
    let stride = l.stride();
    let data = &s.as_slice::<T>()?[l.start_offset()..];
    let (rs, cs) = (stride[0], stride[1]);
    let needed = if rows == 0 || cols == 0 { 0 } else { (rows - 1) * rs + (cols - 1) * cs + 1 };
    if needed > data.len() {
        candle_core::bail!("matmul: a {rows} × {cols} view with strides ({rs}, {cs}) runs past its storage");
    }
    Ok(Mat { data, rows, cols, rs, cs })
}

fn product<T: WithDType>(a: Mat<'_, T>, b: Mat<'_, T>) -> Vec<T> {
    let mut out = vec![T::zero(); a.rows * b.cols];
    gemm::matmul(&mut out, b.cols, a, b, false, true);
    out
}

impl CustomOp2 for MatMul {
    fn name(&self) -> &'static str {
        "matmul"
    }

    fn cpu_fwd(&self, sa: &CpuStorage, la: &Layout, sb: &CpuStorage, lb: &Layout) -> Result<(CpuStorage, Shape)> {
        let ((m, k), (kb, n)) = (la.shape().dims2()?, lb.shape().dims2()?);
        if k != kb {
            candle_core::bail!("matmul: shapes {:?} and {:?} do not chain", la.shape(), lb.shape());
        }
        let shape = Shape::from((m, n));
        match (sa, sb) {
            (CpuStorage::F32(_), CpuStorage::F32(_)) => Ok((CpuStorage::F32(product::<f32>(view(sa, la)?, view(sb, lb)?)), shape)),
            (CpuStorage::F64(_), CpuStorage::F64(_)) => Ok((CpuStorage::F64(product::<f64>(view(sa, la)?, view(sb, lb)?)), shape)),
            _ => candle_core::bail!("matmul: only f32 or f64 operands of one dtype"),
        }
    }

    fn bwd(&self, a: &Tensor, b: &Tensor, _out: &Tensor, grad: &Tensor) -> Result<(Option<Tensor>, Option<Tensor>)> {
        Ok((Some(matmul(grad, &b.t()?)?), Some(matmul(&a.t()?, grad)?)))
    }
}

/// `a · b` for 2-D `a` (M, K) and `b` (K, N), either of them a strided view; candle's matmul
/// off the CPU or for other dtypes.
pub fn matmul(a: &Tensor, b: &Tensor) -> Result<Tensor> {
    if !use_custom(a) || a.rank() != 2 || b.rank() != 2 {
        return a.matmul(b);
    }
    a.apply_op2(b, MatMul)
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{Device, Var};

    fn ramp(rows: usize, cols: usize, scale: f64) -> Tensor {
        let v: Vec<f64> = (0..rows * cols).map(|i| ((i * 37 % 101) as f64 - 50.0) * scale).collect();
        Tensor::from_vec(v, (rows, cols), &Device::Cpu).unwrap()
    }

    #[test]
    fn the_product_and_its_gradients_match_candle() {
        // K = 700 crosses a depth block; b is a transposed view.
        let a = Var::from_tensor(&ramp(5, 700, 0.01)).unwrap();
        let bt = Var::from_tensor(&ramp(3, 700, 0.02)).unwrap();
        let ours = matmul(a.as_tensor(), &bt.t().unwrap()).unwrap();
        let theirs = a.as_tensor().matmul(&bt.t().unwrap()).unwrap();
        let diff = (&ours - &theirs).unwrap().abs().unwrap().max_all().unwrap().to_scalar::<f64>().unwrap();
        assert!(diff < 1e-9, "forward differs by {diff}");
        let w = ramp(5, 3, 0.1);
        let g = (ours * &w).unwrap().sum_all().unwrap().backward().unwrap();
        let ga = g.get(a.as_tensor()).unwrap();
        let gb = g.get(bt.as_tensor()).unwrap();
        // d/da (a bᵀ ⊙ w) = w b; d/dbt = wᵀ a.
        let want_a = w.matmul(bt.as_tensor()).unwrap();
        let want_b = w.t().unwrap().matmul(a.as_tensor()).unwrap();
        for (got, want) in [(ga, want_a), (gb, want_b)] {
            let d = (got - want).unwrap().abs().unwrap().max_all().unwrap().to_scalar::<f64>().unwrap();
            assert!(d < 1e-9, "gradient differs by {d}");
        }
    }

    #[test]
    fn mismatched_shapes_are_refused() {
        let a = ramp(2, 3, 1.0);
        let b = ramp(4, 2, 1.0);
        assert!(matmul(&a, &b).is_err());
    }
}
