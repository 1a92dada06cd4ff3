//! The custom ops' dense linear algebra on their own buffers: a bounds-checked front to the
//! `gemm` crate (the kernel behind candle's CPU matmul) for products on strided sub-blocks, with
//! an order of summation fixed by the shapes alone, and the small pieces around it — an f64 sum,
//! axpy, and cache-blocked transposes.
//!
//! Why the depth is cut here: `gemm` splits the inner dimension k into blocks whose size it
//! derives from the detected L1 cache (at least 512, and 1 024 on a 48 KiB 12-way L1), and each
//! output element is the sum of its blocks' partial sums, so the same product rounds differently
//! on different CPUs. Called with k ≤ 512 it always takes the whole depth as one block (and its
//! micro-kernels add along k in order, one accumulator per element), so cutting k into fixed
//! [`DEPTH_BLOCK`]-sized pieces, added into the destination in order, makes every element's
//! rounding a function of the shapes alone. Threads split the output, never the depth, so the
//! thread count does not matter either.

use candle_core::WithDType;
use rayon::prelude::*;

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

/// The inner-dimension block of every product: at most the smallest block `gemm` ever picks
/// (512), so that it never splits a piece further.
pub const DEPTH_BLOCK: usize = 512;

/// `dst = a · b` (or `dst += a · b` if `accumulate`), `dst` row-major with row stride `dst_rs`;
/// on the rayon pool if `parallel`, else on the calling thread. `T` is f32 or f64. The depth is
/// summed in [`DEPTH_BLOCK`] pieces, in order, whatever the machine (see the module doc).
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
    for d0 in (0..k).step_by(DEPTH_BLOCK) {
        let kb = DEPTH_BLOCK.min(k - d0);
        // SAFETY: every element the kernel reads or writes was checked to lie inside its slice
        // above (a piece's columns of `a` and rows of `b` lie inside the whole views), the
        // destination rows do not overlap, and `dst` is borrowed mutably for the whole call.
        unsafe {
            gemm::gemm::<T>(
                m,
                n,
                kb,
                dst.as_mut_ptr(),
                1,
                dst_rs as isize,
                accumulate || d0 > 0,
                a.data.as_ptr().add(d0 * a.cs),
                a.cs as isize,
                a.rs as isize,
                b.data.as_ptr().add(d0 * b.rs),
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
}

/// Sum in f64 with independent partial sums, so the loop does not wait on one addition chain.
#[inline(always)]
pub fn sum_f64<T: WithDType>(x: &[T]) -> f64 {
    let (chunks, tail) = x.as_chunks::<8>();
    let mut acc = [0f64; 8];
    for ch in chunks {
        for (a, v) in acc.iter_mut().zip(ch) {
            *a += v.to_f64();
        }
    }
    acc.iter().sum::<f64>() + tail.iter().map(|v| v.to_f64()).sum::<f64>()
}

/// y += a·x.
#[inline(always)]
pub fn axpy<T: WithDType>(y: &mut [T], a: T, x: &[T]) {
    y.iter_mut().zip(x).for_each(|(y, &x)| *y += a * x);
}

/// Rows of output handled together by the transposing kernels: one cache line of f32 input.
const STRIP: usize = 16;

/// The transpose (cols, rows) of the row-major `src` (rows, cols), on the rayon pool.
pub fn transpose<T: WithDType>(src: &[T], rows: usize, cols: usize) -> Vec<T> {
    assert_eq!(src.len(), rows * cols, "transpose: buffer is not {rows} × {cols}");
    let mut dst = vec![T::zero(); rows * cols];
    if rows == 0 || cols == 0 {
        return dst;
    }
    dst.par_chunks_mut(STRIP * rows).enumerate().for_each(|(strip, out)| {
        let c0 = strip * STRIP;
        let cn = out.len() / rows;
        for r in 0..rows {
            for (j, &v) in src[r * cols + c0..r * cols + c0 + cn].iter().enumerate() {
                out[j * rows + r] = v;
            }
        }
    });
    dst
}

/// dst (rows, cols) += srcᵀ + shift per row, with `src` (cols, rows); on the rayon pool.
pub fn add_transposed<T: WithDType>(dst: &mut [T], src: &[T], shift: &[T], rows: usize, cols: usize) {
    assert!(dst.len() == rows * cols && src.len() == rows * cols && shift.len() == rows, "add_transposed: sizes");
    if rows == 0 || cols == 0 {
        return;
    }
    dst.par_chunks_mut(STRIP * cols).enumerate().for_each(|(strip, out)| {
        let r0 = strip * STRIP;
        let rn = out.len() / cols;
        // STRIP × STRIP blocks, each output row's line written once: the output rows are a
        // power-of-two stride apart and would evict each other from the cache otherwise.
        for c0 in (0..cols).step_by(STRIP) {
            let cn = STRIP.min(cols - c0);
            for j in 0..rn {
                let row = &mut out[j * cols + c0..j * cols + c0 + cn];
                for (q, v) in row.iter_mut().enumerate() {
                    *v += src[(c0 + q) * rows + r0 + j] + shift[r0 + j];
                }
            }
        }
    });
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
    fn transposes_round_trip_and_add() {
        // 3 × 37: more than one strip of columns, and a partial one.
        let (rows, cols) = (3usize, 37usize);
        let src: Vec<f32> = (0..rows * cols).map(|i| i as f32).collect();
        let t = transpose(&src, rows, cols);
        assert_eq!(t[5 * rows + 2], src[2 * cols + 5]);
        assert_eq!(transpose(&t, cols, rows), src);
        let mut dst = vec![1.0f32; rows * cols];
        add_transposed(&mut dst, &t, &[10.0, 20.0, 30.0], rows, cols);
        assert_eq!(dst[2 * cols + 5], 1.0 + src[2 * cols + 5] + 30.0);
        assert_eq!(dst[0], 1.0 + 0.0 + 10.0);
    }

    /// Each element as the module doc says it is summed: per depth block, fused multiply-adds
    /// in order from zero, each block's sum then added into the destination.
    fn reference(a: &[f32], b: &[f32], init: &[f32], m: usize, k: usize, n: usize, accumulate: bool) -> Vec<f32> {
        let mut out = init.to_vec();
        for r in 0..m {
            for c in 0..n {
                for d0 in (0..k).step_by(DEPTH_BLOCK) {
                    let mut acc = 0f32;
                    for d in d0..(d0 + DEPTH_BLOCK).min(k) {
                        acc = a[r * k + d].mul_add(b[d * n + c], acc);
                    }
                    let o = &mut out[r * n + c];
                    *o = if d0 == 0 && !accumulate { acc } else { *o + acc };
                }
            }
        }
        out
    }

    #[test]
    fn the_order_of_summation_depends_on_the_shapes_alone() {
        // Large enough for the blocked kernel (not its small-matrix paths), deep enough for three
        // depth blocks. If the cache sizes (or the thread count) entered the rounding, the
        // product could not equal this machine-free reference bit for bit.
        let (m, k, n) = (96usize, 1300usize, 72usize);
        let a: Vec<f32> = (0..m * k).map(|i| ((i * 7919 % 1009) as f32 - 504.0) / 313.0).collect();
        let b: Vec<f32> = (0..k * n).map(|i| ((i * 104_729 % 997) as f32 - 498.0) / 211.0).collect();
        let init: Vec<f32> = (0..m * n).map(|i| (i % 13) as f32 * 0.37).collect();
        for accumulate in [false, true] {
            let want = reference(&a, &b, &init, m, k, n, accumulate);
            for parallel in [false, true] {
                let mut dst = init.clone();
                matmul(&mut dst, n, Mat::rows(&a, m, k, k), Mat::rows(&b, k, n, n), accumulate, parallel);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert!(bits(&dst) == bits(&want), "accumulate {accumulate}, parallel {parallel}: not the reference order");
            }
        }
    }

    #[test]
    fn the_partial_sums_add_up() {
        let x: Vec<f32> = (1..=21).map(|i| i as f32).collect();
        assert_eq!(sum_f64(&x), 231.0);
    }
}
