//! Where and how the calling thread runs: pinned to a core, kept off one, or at SCHED_FIFO.

use std::io;

use rustix::thread::{CpuSet, sched_setaffinity};

fn invalid() -> io::Error {
    rustix::io::Errno::INVAL.into()
}

/// Pins the calling thread to `cpu`.
///
/// # Errors
/// The OS error when the affinity cannot be set (no such core, not permitted).
pub fn pin_to_cpu(cpu: usize) -> io::Result<()> {
    if cpu >= CpuSet::MAX_CPU {
        return Err(invalid());
    }
    let mut set = CpuSet::new();
    set.set(cpu);
    Ok(sched_setaffinity(None, &set)?)
}

/// Keeps the calling thread off `cpu` (on every other online core), so that its long kernel
/// calls (mapping and locking large segments) cannot delay a real-time thread pinned there on
/// a kernel that is not preemptible.
///
/// # Errors
/// The OS error when the affinity cannot be set, or when `cpu` is the only core.
pub fn avoid_cpu(cpu: usize) -> io::Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    if cores < 2 {
        return Err(invalid());
    }
    let mut set = CpuSet::new();
    for c in (0..cores.min(CpuSet::MAX_CPU)).filter(|c| *c != cpu) {
        set.set(c);
    }
    Ok(sched_setaffinity(None, &set)?)
}

/// Switches the calling thread to SCHED_FIFO at `priority` (1-99).
///
/// rustix offers no `sched_setscheduler`, so this is one of the crate's two unsafe calls.
///
/// # Errors
/// The OS error when refused (not root, RLIMIT_RTPRIO, container policy).
pub fn set_fifo(priority: i32) -> io::Result<()> {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: `param` is a valid, initialised sched_param that outlives the call, which only
    // reads it; pid 0 is the calling thread.
    #[allow(unsafe_code)]
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    if rc != 0 {
        Err(io::Error::last_os_error())
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cores_outside_a_cpu_set_are_refused_not_a_panic() {
        let e = pin_to_cpu(CpuSet::MAX_CPU).unwrap_err();
        assert_eq!(e.raw_os_error(), Some(libc::EINVAL));
    }

    #[test]
    fn a_thread_pinned_to_a_core_runs_there() {
        std::thread::spawn(|| {
            let here = rustix::thread::sched_getaffinity(None).expect("affinity");
            let Some(cpu) = (0..CpuSet::MAX_CPU).find(|c| here.is_set(*c)) else {
                return;
            };
            pin_to_cpu(cpu).expect("pinning to a core of our own mask");
            let now = rustix::thread::sched_getaffinity(None).expect("affinity");
            assert_eq!(now.count(), 1);
            assert!(now.is_set(cpu));
            if avoid_cpu(cpu).is_ok() {
                assert!(!rustix::thread::sched_getaffinity(None).unwrap().is_set(cpu));
            }
        })
        .join()
        .unwrap();
    }
}
