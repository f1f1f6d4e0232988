//! [`Pacer`]: a controller's periodic loop on a grid of CLOCK_MONOTONIC, at a chosen offset into
//! every period, that skips the slots it has missed instead of catching up in a burst.

use std::time::Duration;

use rustix::time::{ClockId, Timespec};

use crate::monotonic_ns;

/// Why a [`Pacer`] could not be made.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PacerError {
    /// The rate is not a finite number of hertz in 0.001-100000.
    #[error("rate must be between 0.001 and 100000 Hz, got {0}")]
    Rate(f64),
    /// The offset is not inside the period.
    #[error("offset {offset_ns} ns must be shorter than the period, {period_ns} ns")]
    Offset {
        /// The offset asked for.
        offset_ns: u64,
        /// The period.
        period_ns: u64,
    },
}

/// One turn of a [`Pacer`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tick {
    /// The slot this turn is for (CLOCK_MONOTONIC, ns): `offset` past a multiple of the
    /// period.
    pub slot_ns: u64,
    /// How long after the slot the caller got control back (ns).
    pub late_ns: u64,
    /// Slots skipped just before this one because the loop was behind them.
    pub skipped: u64,
}

/// A periodic loop on a grid of CLOCK_MONOTONIC: slot `k` is at `k * period + offset`.
///
/// Every process on the host shares the grid, so the offset places the loop against anything
/// else periodic: on a kernel without `nohz_full` the scheduler tick takes the cores away at one
/// phase of CLOCK_MONOTONIC, and `cik-bench jitter --period-us P --window-us W --json` tells
/// which offset keeps a window of `W` after the slot clear of it. A slot that has passed
/// when [`Pacer::sleep`] or [`Pacer::spin`] is called is skipped and counted, never served late.
///
/// ```no_run
/// use std::time::Duration;
/// use cik_client::Pacer;
///
/// let mut pacer = Pacer::new(1000.0, Duration::from_micros(600))?;
/// for _ in 0..1000 {
///     let tick = pacer.sleep();
///     // ... publish this cycle's goal ...
///     # let _ = tick;
/// }
/// println!("{} slots skipped", pacer.skipped_total());
/// # Ok::<(), cik_client::PacerError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Pacer {
    period_ns: u64,
    offset_ns: u64,
    next_ns: u64,
    skipped_total: u64,
}

impl Pacer {
    /// A loop at `rate_hz`, `offset` past every multiple of its period; its first slot is the
    /// first one after now.
    ///
    /// # Errors
    /// [`PacerError`] for a rate outside 0.001-100000 Hz or an offset not shorter than the
    /// period.
    pub fn new(rate_hz: f64, offset: Duration) -> Result<Self, PacerError> {
        let period_ns = Self::period_ns_for(rate_hz)?;
        let offset_ns = u64::try_from(offset.as_nanos()).unwrap_or(u64::MAX);
        if offset_ns >= period_ns {
            return Err(PacerError::Offset {
                offset_ns,
                period_ns,
            });
        }
        let now = monotonic_ns();
        let mut next_ns = now / period_ns * period_ns + offset_ns;
        if next_ns <= now {
            next_ns += period_ns;
        }
        Ok(Self {
            period_ns,
            offset_ns,
            next_ns,
            skipped_total: 0,
        })
    }

    /// The period a pacer at `rate_hz` runs with (to the nearest nanosecond).
    ///
    /// # Errors
    /// [`PacerError::Rate`] for a rate outside 0.001-100000 Hz.
    pub fn period_for(rate_hz: f64) -> Result<Duration, PacerError> {
        Self::period_ns_for(rate_hz).map(Duration::from_nanos)
    }

    fn period_ns_for(rate_hz: f64) -> Result<u64, PacerError> {
        if !(rate_hz.is_finite() && (0.001..=100_000.0).contains(&rate_hz)) {
            return Err(PacerError::Rate(rate_hz));
        }
        Ok((1e9 / rate_hz).round() as u64)
    }

    /// The period.
    #[must_use]
    pub fn period(&self) -> Duration {
        Duration::from_nanos(self.period_ns)
    }

    /// The offset into every period.
    #[must_use]
    pub fn offset(&self) -> Duration {
        Duration::from_nanos(self.offset_ns)
    }

    /// Slots skipped so far.
    #[must_use]
    pub fn skipped_total(&self) -> u64 {
        self.skipped_total
    }

    /// Sleeps until the next slot (an absolute-deadline sleep: no drift). The sleep ends late
    /// by the kernel's timer slack and a wake-up; the [`Tick`] says how late.
    pub fn sleep(&mut self) -> Tick {
        self.turn(|slot_ns| {
            let deadline = Timespec {
                tv_sec: (slot_ns / 1_000_000_000) as i64,
                tv_nsec: (slot_ns % 1_000_000_000) as _,
            };
            // Interrupted by a signal: sleep again for what is left.
            while rustix::thread::clock_nanosleep_absolute(ClockId::Monotonic, &deadline).is_err()
                && monotonic_ns() < slot_ns
            {}
        })
    }

    /// Spins until the next slot: on time to a microsecond, one core busy. Not at SCHED_FIFO on
    /// a kernel with RT throttling: a spinning real-time thread is throttled.
    pub fn spin(&mut self) -> Tick {
        self.turn(|slot_ns| {
            while monotonic_ns() < slot_ns {
                std::hint::spin_loop();
            }
        })
    }

    fn turn(&mut self, wait_until: impl FnOnce(u64)) -> Tick {
        let now = monotonic_ns();
        let mut skipped = 0;
        if self.next_ns <= now {
            skipped = (now - self.next_ns) / self.period_ns + 1;
            self.next_ns += skipped * self.period_ns;
            self.skipped_total += skipped;
        }
        let slot_ns = self.next_ns;
        wait_until(slot_ns);
        self.next_ns += self.period_ns;
        Tick {
            slot_ns,
            late_ns: monotonic_ns().saturating_sub(slot_ns),
            skipped,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_and_offsets_outside_their_range_are_typed_errors() {
        for bad in [0.0, -5.0, f64::NAN, f64::INFINITY, 1e6] {
            assert!(matches!(
                Pacer::new(bad, Duration::ZERO),
                Err(PacerError::Rate(_))
            ));
        }
        assert_eq!(
            Pacer::new(1000.0, Duration::from_millis(1)).err(),
            Some(PacerError::Offset {
                offset_ns: 1_000_000,
                period_ns: 1_000_000
            })
        );
    }

    #[test]
    fn every_tick_is_on_the_grid_and_never_early() {
        let mut pacer = Pacer::new(2000.0, Duration::from_micros(123)).unwrap();
        let mut prev: Option<Tick> = None;
        for k in 0..100 {
            let tick = if k % 2 == 0 {
                pacer.sleep()
            } else {
                pacer.spin()
            };
            assert!(monotonic_ns() >= tick.slot_ns, "returned before its slot");
            assert_eq!(tick.slot_ns % 500_000, 123_000, "slot off the grid");
            if let Some(p) = prev {
                assert_eq!(tick.slot_ns - p.slot_ns, 500_000 * (1 + tick.skipped));
            }
            prev = Some(tick);
        }
    }

    #[test]
    fn missed_slots_are_skipped_and_counted_and_the_grid_is_kept() {
        let mut pacer = Pacer::new(1000.0, Duration::from_micros(400)).unwrap();
        let first = pacer.sleep();
        // The caller's work overruns by five periods.
        std::thread::sleep(Duration::from_millis(5));
        let stalled_until = monotonic_ns();
        let next = pacer.spin();
        assert!(next.skipped >= 4, "skipped {}", next.skipped);
        assert_eq!(pacer.skipped_total(), next.skipped);
        assert!(
            next.slot_ns > stalled_until,
            "a passed slot was served late"
        );
        assert_eq!(next.slot_ns % 1_000_000, 400_000);
        assert_eq!(next.slot_ns - first.slot_ns, 1_000_000 * (1 + next.skipped));
    }
}
