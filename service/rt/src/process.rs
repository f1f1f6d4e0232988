//! Signals between processes: a flag through which a loop that may not sleep learns of
//! SIGINT/SIGTERM, the liveness test of another process, and asking a child to stop.

use std::sync::atomic::{AtomicBool, Ordering};

use rustix::process::{Pid, Signal};

/// Set by [`on_interrupt`]'s handler when SIGINT or SIGTERM arrives.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn mark_interrupted(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Installs a SIGINT/SIGTERM handler that only sets the flag [`interrupted`] reads, replacing
/// any handler installed before (iceoryx2's, whose check sleeps: a spinning loop cannot call
/// it). rustix offers no safe way to install a handler, so this is one of the crate's two
/// unsafe calls.
pub fn on_interrupt() {
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: the handler is async-signal-safe (one atomic store) and lives for the whole
        // program; `signal` only registers it.
        #[allow(unsafe_code)]
        unsafe {
            libc::signal(sig, mark_interrupted as *const () as libc::sighandler_t);
        }
    }
}

/// Whether SIGINT or SIGTERM arrived since [`on_interrupt`] (one atomic load).
#[must_use]
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
}

/// Whether process `pid` exists (`kill(pid, 0)`; a process we may not signal exists too). A
/// number that names no single process (0 or below) is never reported dead.
#[must_use]
pub fn process_alive(pid: i32) -> bool {
    match Pid::from_raw(pid.max(0)) {
        Some(pid) => rustix::process::test_kill_process(pid) != Err(rustix::io::Errno::SRCH),
        None => true,
    }
}

/// Sends SIGTERM to `child` (a service started for a demo or a benchmark).
pub fn terminate(child: &std::process::Child) {
    let _ = rustix::process::kill_process(Pid::from_child(child), Signal::TERM);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_is_alive_and_a_reaped_child_is_not() {
        assert!(process_alive(std::process::id() as i32));
        let mut child = std::process::Command::new("sleep")
            .arg("10")
            .spawn()
            .expect("spawning sleep");
        let pid = child.id() as i32;
        assert!(process_alive(pid));
        terminate(&child);
        let status = child.wait().expect("reaping the child");
        assert!(!status.success(), "SIGTERM should have ended it: {status}");
        assert!(!process_alive(pid));
    }
}
