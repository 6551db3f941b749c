//! The allocator policy training wants: freed memory kept in the process, not handed back to
//! the operating system after every step.
//!
//! burn allocates every activation and gradient of a step afresh (at batch 256 the large ones
//! are 128–256 kB) and frees them at its end. glibc's malloc serves blocks above its mmap
//! threshold (128 kB to start with) with fresh mappings, and trims the top of each heap once
//! 128 kB of it is free, so every step faults its memory back in page by page and the kernel
//! zeroes it. The second thread's heap trims the same way, so on two threads the faults and
//! the kernel's locks cost more still. With the thresholds raised, a step reuses the memory
//! the last one freed. Measured with the anchor's job (`mlp_bench --shards 2`, batch 256,
//! against `--default-heap`, four rounds side by side, medians): 154k → 188k samples/s on two
//! threads, 128k → 125k on one (within the rounds' spread, 109k–140k).

/// Raises glibc's mmap threshold to its maximum (32 MiB) and its trim threshold to 256 MiB,
/// so that the memory of one training step is reused by the next. A process-wide setting:
/// binaries call it once at start, before other threads run; library code never does. Does
/// nothing off glibc (other allocators keep freed memory on their own terms).
pub fn retain_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes two tuning parameters of glibc's allocator; it is called
    // before the program starts other threads, as the documentation above asks of callers.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 256 << 20);
    }
}
