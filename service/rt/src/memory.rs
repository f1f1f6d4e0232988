//! Locking the process's memory into RAM, so that the real-time loop never takes a page fault.

/// Stack the real-time thread may use below the frame that locks memory.
const STACK_PREFAULT: usize = 512 * 1024;

/// Locks every page the process has mapped now into RAM, after touching `STACK_PREFAULT`
/// bytes of the calling thread's stack so that its deeper frames are mapped (and locked) too.
///
/// Not `MCL_FUTURE`: the service later maps clients' shared-memory segments, hundreds of
/// megabytes for a publisher of million-point clouds, and with `MCL_FUTURE` the kernel would
/// populate and lock every page of each such mapping: RAM pinned for data the solver never
/// reads, mappings refused beyond RLIMIT_MEMLOCK, and long page population under the
/// process's memory-map lock. So everything the loop touches must be allocated before this
/// call (the service's loop allocates nothing afterwards).
///
/// # Errors
/// The OS error when refused (RLIMIT_MEMLOCK).
pub fn lock_memory() -> std::io::Result<()> {
    prefault_stack();
    Ok(rustix::mm::mlockall(rustix::mm::MlockAllFlags::CURRENT)?)
}

#[inline(never)]
fn prefault_stack() {
    let buf = [0u8; STACK_PREFAULT];
    std::hint::black_box(&buf);
}
