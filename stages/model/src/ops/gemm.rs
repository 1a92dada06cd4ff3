//! A bounds-checked front to the `gemm` crate (the kernel behind candle's CPU matmul), for the
//! custom ops' products on strided sub-blocks of their own buffers.

use candle_core::WithDType;

/// A read-only strided matrix view: element (r, c) is `data[r * rs + c * cs]`.
#[derive(Clone, Copy)]
pub struct Mat<'a, T> {
    pub data: &'a [T],
    pub rows: usize,
    pub cols: usize,
    pub rs: usize,
    pub cs: usize,
}

impl<'a, T> Mat<'a, T> {
    /// The row-major `rows × cols` matrix at the start of `data`, with row stride `rs`.
    pub fn rows(data: &'a [T], rows: usize, cols: usize, rs: usize) -> Self {
        Mat { data, rows, cols, rs, cs: 1 }
    }

    /// The transpose (no copy).
    pub fn t(self) -> Self {
        Mat { data: self.data, rows: self.cols, cols: self.rows, rs: self.cs, cs: self.rs }
    }

    /// Whether every element lies inside `data`.
    fn in_bounds(&self) -> bool {
        self.rows == 0 || self.cols == 0 || (self.rows - 1) * self.rs + (self.cols - 1) * self.cs < self.data.len()
    }
}

/// `dst = a · b` (or `dst += a · b` if `accumulate`), `dst` row-major with row stride `dst_rs`;
/// on the rayon pool if `parallel`, else on the calling thread. `T` is f32 or f64.
pub fn matmul<T: WithDType>(dst: &mut [T], dst_rs: usize, a: Mat<'_, T>, b: Mat<'_, T>, accumulate: bool, parallel: bool) {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    assert_eq!(b.rows, k, "matmul: inner dimensions {k} and {}", b.rows);
    assert!(a.in_bounds() && b.in_bounds(), "matmul: operand view outside its buffer");
    assert!(m == 0 || n == 0 || (m - 1) * dst_rs + n <= dst.len(), "matmul: destination too small");
    assert!(n <= dst_rs || m <= 1, "matmul: destination rows overlap");
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            (0..m).for_each(|r| dst[r * dst_rs..r * dst_rs + n].fill(T::zero()));
        }
        return;
    }
    let threads = if parallel { rayon::current_num_threads() } else { 1 };
    let par = if threads > 1 { gemm::Parallelism::Rayon(threads) } else { gemm::Parallelism::None };
    // SAFETY: every element the kernel reads or writes was checked to lie inside its slice above,
    // the destination rows do not overlap, and `dst` is borrowed mutably for the whole call.
    unsafe {
        gemm::gemm::<T>(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            dst_rs as isize,
            accumulate,
            a.data.as_ptr(),
            a.cs as isize,
            a.rs as isize,
            b.data.as_ptr(),
            b.cs as isize,
            b.rs as isize,
            T::one(),
            T::one(),
            false,
            false,
            false,
            par,
        );
    }
}

/// Sum in f64 with independent partial sums, so the loop does not wait on one addition chain.
pub fn sum_f64<T: WithDType>(x: &[T]) -> f64 {
    let mut acc = [0f64; 8];
    let mut chunks = x.chunks_exact(8);
    for ch in &mut chunks {
        for (a, v) in acc.iter_mut().zip(ch) {
            *a += v.to_f64();
        }
    }
    let tail: f64 = chunks.remainder().iter().map(|v| v.to_f64()).sum();
    acc.iter().sum::<f64>() + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strided_products_match_the_definition() {
        // a: 2×3 row-major; b viewed as the transpose of a 2×3 row-major buffer (3×2).
        let a = [1.0f64, 2.0, 3.0, 4.0, 5.0, 6.0];
        let bt = [1.0f64, 0.0, -1.0, 2.0, 1.0, 0.5];
        let mut dst = [10.0f64; 6]; // 2×2 in rows of stride 3
        matmul(&mut dst, 3, Mat::rows(&a, 2, 3, 3), Mat::rows(&bt, 2, 3, 3).t(), false, false);
        let want = [1.0 - 3.0, 2.0 + 2.0 + 1.5, 4.0 - 6.0, 8.0 + 5.0 + 3.0];
        assert_eq!([dst[0], dst[1], dst[3], dst[4]], want);
        assert_eq!([dst[2], dst[5]], [10.0, 10.0], "columns outside the destination are left alone");
        matmul(&mut dst, 3, Mat::rows(&a, 2, 3, 3), Mat::rows(&bt, 2, 3, 3).t(), true, true);
        assert_eq!(dst[0], 2.0 * want[0]);
        assert_eq!(dst[4], 2.0 * want[3]);
    }

    #[test]
    #[should_panic(expected = "outside its buffer")]
    fn a_view_past_its_buffer_is_refused() {
        let a = [1.0f32; 5];
        let mut dst = [0.0f32; 4];
        matmul(&mut dst, 2, Mat::rows(&a, 2, 3, 3), Mat::rows(&a, 3, 2, 2), false, false);
    }

    #[test]
    fn the_partial_sums_add_up() {
        let x: Vec<f32> = (1..=21).map(|i| i as f32).collect();
        assert_eq!(sum_f64(&x), 231.0);
    }
}
