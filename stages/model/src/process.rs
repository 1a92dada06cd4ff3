//! Process-wide settings that a training process should make once, at the start of `main`
//! before any thread exists: glibc allocator tunables, and candle's element-wise thread pool.

/// Keeps freed memory in the process instead of returning it to the OS and page-faulting it back
/// on every step (glibc's default for large buffers costs 2.7–3.2x on a training step), and, unless
/// `CANDLE_NUM_THREADS` is already set, runs candle's element-wise ops on the calling thread:
/// candle's own pool spin-waits for its workers, which under contention (other stages on the
/// same cores) doubled the CPU time of a training step here. Matmuls still use the rayon pool and
/// this crate's kernels are parallel over channels in it.
pub fn tune_process() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes allocator tunables.
    unsafe {
        libc::mallopt(libc::M_ARENA_MAX, 1);
        libc::mallopt(libc::M_MMAP_MAX, 0);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 30);
        libc::mallopt(libc::M_TOP_PAD, 256 << 20);
    }
    if std::env::var_os("CANDLE_NUM_THREADS").is_none() {
        // Read once by candle when its pool is first used; set before any thread is spawned.
        std::env::set_var("CANDLE_NUM_THREADS", "1");
    }
}
