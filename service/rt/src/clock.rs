//! The project's clock, `CLOCK_MONOTONIC` in nanoseconds, and the waits until an absolute time
//! on it.

use std::os::fd::BorrowedFd;

use rustix::event::{PollFd, PollFlags};
use rustix::time::{ClockId, Timespec};

const NS_PER_S: u64 = 1_000_000_000;

/// Nanoseconds of `CLOCK_MONOTONIC`: the clock of every timestamp in the messages, one clock
/// for every process on the host.
#[must_use]
pub fn monotonic_ns() -> u64 {
    let t = rustix::time::clock_gettime(ClockId::Monotonic);
    t.tv_sec as u64 * NS_PER_S + t.tv_nsec as u64
}

/// Nanoseconds of CPU time the calling thread has run (`CLOCK_THREAD_CPUTIME_ID`): what a
/// benchmark spent itself, without the time other processes on a shared host took the core.
#[must_use]
pub fn thread_cpu_ns() -> u64 {
    let t = rustix::time::clock_gettime(ClockId::ThreadCPUTime);
    t.tv_sec as u64 * NS_PER_S + t.tv_nsec as u64
}

/// Sleeps until `deadline_ns` of `CLOCK_MONOTONIC`, or until a signal handler runs: whether the
/// deadline was reached (`false`: cut short by a signal, so that the caller can look for a
/// termination request and sleep on). The deadline is absolute: a loop that sleeps to slot
/// after slot does not drift by its wake-up delays.
#[must_use]
pub fn sleep_until_ns_or_signal(deadline_ns: u64) -> bool {
    let deadline = Timespec {
        tv_sec: (deadline_ns / NS_PER_S) as i64,
        tv_nsec: (deadline_ns % NS_PER_S) as _,
    };
    rustix::thread::clock_nanosleep_absolute(ClockId::Monotonic, &deadline).is_ok()
        || monotonic_ns() >= deadline_ns
}

/// Sleeps until `deadline_ns` of `CLOCK_MONOTONIC`, sleeping again for what is left after a
/// signal. Ends late by the kernel's timer slack and a wake-up.
pub fn sleep_until_ns(deadline_ns: u64) {
    while !sleep_until_ns_or_signal(deadline_ns) {}
}

/// Spins until `deadline_ns` of `CLOCK_MONOTONIC`: on time to a microsecond, one core busy.
pub fn spin_until_ns(deadline_ns: u64) {
    while monotonic_ns() < deadline_ns {
        std::hint::spin_loop();
    }
}

/// Sleeps until `fd` is readable (an event arrived) or `CLOCK_MONOTONIC` reaches
/// `deadline_ns`, whichever comes first, to the precision of the kernel's high-resolution
/// timers (`ppoll`); `true` when `fd` is readable. A signal ends the wait early (`false`), as
/// does an error of the descriptor.
pub fn wait_readable_until_ns(fd: BorrowedFd<'_>, deadline_ns: u64) -> bool {
    let left_ns = deadline_ns.saturating_sub(monotonic_ns());
    let timeout = Timespec {
        tv_sec: (left_ns / 1_000_000_000) as _,
        tv_nsec: (left_ns % 1_000_000_000) as _,
    };
    let mut fds = [PollFd::new(&fd, PollFlags::IN)];
    matches!(rustix::event::poll(&mut fds, Some(&timeout)), Ok(n) if n > 0)
        && fds[0].revents().contains(PollFlags::IN)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clock_never_goes_back_and_waits_never_end_early() {
        let t0 = monotonic_ns();
        sleep_until_ns(t0 + 2_000_000);
        let t1 = monotonic_ns();
        assert!(t1 >= t0 + 2_000_000, "slept {} ns of 2 ms", t1 - t0);
        spin_until_ns(t1 + 500_000);
        assert!(monotonic_ns() >= t1 + 500_000);
        // A deadline already passed returns at once, reached.
        assert!(sleep_until_ns_or_signal(t0));
    }

    #[test]
    fn a_readable_descriptor_ends_the_wait_and_a_quiet_one_waits_to_the_deadline() {
        use std::os::fd::AsFd;
        let (a, b) = std::os::unix::net::UnixDatagram::pair().expect("a socket pair");
        let start = monotonic_ns();
        assert!(!wait_readable_until_ns(b.as_fd(), start + 2_000_000));
        assert!(
            monotonic_ns() >= start + 2_000_000,
            "woke before the deadline"
        );
        a.send(&[1]).expect("send");
        // Readable: returns at once, long before this far deadline.
        assert!(wait_readable_until_ns(
            b.as_fd(),
            monotonic_ns() + 60_000_000_000
        ));
        // A deadline in the past only checks.
        let (_c, d) = std::os::unix::net::UnixDatagram::pair().expect("a socket pair");
        assert!(!wait_readable_until_ns(d.as_fd(), 0));
    }
}
