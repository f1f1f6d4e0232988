//! The project's clock, `CLOCK_MONOTONIC` in nanoseconds, and the waits until an absolute time
//! on it.

use rustix::time::{ClockId, Timespec};

const NS_PER_S: u64 = 1_000_000_000;

/// Nanoseconds of `CLOCK_MONOTONIC`: the clock of every timestamp in the messages, one clock
/// for every process on the host.
#[must_use]
pub fn monotonic_ns() -> u64 {
    let t = rustix::time::clock_gettime(ClockId::Monotonic);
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
}
