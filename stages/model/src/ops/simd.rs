//! Runs a kernel compiled for AVX2 where the CPU has it. The crate is built for the baseline
//! x86-64 (SSE2, four f32 lanes) so that its binaries run anywhere; the element-wise loops of the
//! custom ops are written to vectorise and are compiled a second time, inside `avx2`, for twice
//! the lanes — chosen once per call at run time.

/// `f()`, through the AVX2 + FMA compilation where available. Pass `#[inline(always)] || …`: only
/// code inlined into the wrapper (the closure and the `#[inline(always)]` kernels it calls) is
/// compiled for AVX2; a closure left out of line runs the baseline code.
#[inline(always)]
pub fn dispatch<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports the features `avx2` is compiled with (checked just above).
            return unsafe { avx2(f) };
        }
    }
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}
