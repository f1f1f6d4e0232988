//! Pinning the bench's own threads (the service is started through
//! `cik_client::ServiceProcess`).

/// Pins the calling thread to `cpu` (best effort).
pub fn pin_to(cpu: usize) {
    let mut set = rustix::thread::CpuSet::new();
    set.set(cpu);
    let _ = rustix::thread::sched_setaffinity(None, &set);
}
