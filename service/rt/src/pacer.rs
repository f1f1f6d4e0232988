//! [`Pacer`]: a periodic loop on a grid of CLOCK_MONOTONIC, at a chosen offset into every
//! period, that skips the slots it has missed instead of catching up in a burst.

use std::time::Duration;

use crate::clock::{monotonic_ns, sleep_until_ns, sleep_until_ns_or_signal, spin_until_ns};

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
/// when [`Pacer::sleep`] or [`Pacer::spin`] is called is skipped and counted, never served late:
/// after an overrun or a stall the loop stays on its grid.
///
/// ```no_run
/// use std::time::Duration;
/// use cik_rt::Pacer;
///
/// let mut pacer = Pacer::new(1000.0, Duration::from_micros(600))?;
/// for _ in 0..1000 {
///     let tick = pacer.sleep();
///     // ... publish this cycle's goal ...
///     # let _ = tick;
/// }
/// println!("{} slots skipped", pacer.skipped_total());
/// # Ok::<(), cik_rt::PacerError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Pacer {
    period_ns: u64,
    offset_ns: u64,
    next_ns: u64,
    skipped_total: u64,
    /// Skipped slots not yet reported by a [`Tick`] (a sleep cut short by a signal).
    skipped_unreported: u64,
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
        Ok(Self::on_grid(period_ns, offset_ns, monotonic_ns()))
    }

    /// A loop at `rate_hz` whose grid is anchored now: its first slot is one period from now.
    /// For a loop with no phase to choose, such as the service's fixed-rate loop.
    ///
    /// # Errors
    /// [`PacerError::Rate`] for a rate outside 0.001-100000 Hz.
    pub fn starting_now(rate_hz: f64) -> Result<Self, PacerError> {
        let period_ns = Self::period_ns_for(rate_hz)?;
        let now_ns = monotonic_ns();
        Ok(Self::on_grid(period_ns, now_ns % period_ns, now_ns))
    }

    /// The pacer on the grid `k * period_ns + offset_ns` whose first slot is the first one
    /// after `now_ns`.
    fn on_grid(period_ns: u64, offset_ns: u64, now_ns: u64) -> Self {
        let mut next_ns = now_ns / period_ns * period_ns + offset_ns;
        if next_ns <= now_ns {
            next_ns += period_ns;
        }
        Self {
            period_ns,
            offset_ns,
            next_ns,
            skipped_total: 0,
            skipped_unreported: 0,
        }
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

    /// Sleeps until the next slot (an absolute-deadline sleep: no drift), sleeping on after a
    /// signal. The sleep ends late by the kernel's timer slack and a wake-up; the [`Tick`] says
    /// how late.
    pub fn sleep(&mut self) -> Tick {
        self.turn(sleep_until_ns)
    }

    /// As [`Pacer::sleep`], but `None` when a signal handler cut the sleep short (so that the
    /// caller can look for a termination request); the slot stays due, and the next call
    /// sleeps for it again.
    pub fn sleep_or_signal(&mut self) -> Option<Tick> {
        let slot_ns = self.due(monotonic_ns());
        sleep_until_ns_or_signal(slot_ns).then(|| self.served(monotonic_ns()))
    }

    /// Spins until the next slot: on time to a microsecond, one core busy. Not at SCHED_FIFO on
    /// a kernel with RT throttling: a spinning real-time thread is throttled.
    pub fn spin(&mut self) -> Tick {
        self.turn(spin_until_ns)
    }

    fn turn(&mut self, wait_until_ns: impl FnOnce(u64)) -> Tick {
        wait_until_ns(self.due(monotonic_ns()));
        self.served(monotonic_ns())
    }

    /// The slot to wait for at `now_ns`: the next one, once every slot that has passed (or is
    /// now) is skipped and counted.
    fn due(&mut self, now_ns: u64) -> u64 {
        if self.next_ns <= now_ns {
            let skipped = (now_ns - self.next_ns) / self.period_ns + 1;
            self.next_ns += skipped * self.period_ns;
            self.skipped_total += skipped;
            self.skipped_unreported += skipped;
        }
        self.next_ns
    }

    /// The turn for the slot [`Pacer::due`] gave, reached at `now_ns`.
    fn served(&mut self, now_ns: u64) -> Tick {
        let slot_ns = self.next_ns;
        self.next_ns += self.period_ns;
        Tick {
            slot_ns,
            late_ns: now_ns.saturating_sub(slot_ns),
            skipped: std::mem::take(&mut self.skipped_unreported),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: u64 = 1_000_000;

    #[test]
    fn rates_and_offsets_outside_their_range_are_typed_errors() {
        for bad in [0.0, -5.0, f64::NAN, f64::INFINITY, 1e6] {
            assert!(matches!(
                Pacer::new(bad, Duration::ZERO),
                Err(PacerError::Rate(_))
            ));
            assert!(matches!(Pacer::starting_now(bad), Err(PacerError::Rate(_))));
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

    // The schedule itself, on an injected clock: exact, whatever the host does.

    #[test]
    fn the_first_slot_is_the_first_one_after_now() {
        let mut p = Pacer::on_grid(MS, 400_000, 7 * MS + 500_000);
        assert_eq!(p.due(7 * MS + 500_000), 8 * MS + 400_000);
        // A slot that is exactly now has passed.
        let mut p = Pacer::on_grid(MS, 400_000, 7 * MS + 400_000);
        assert_eq!(p.due(7 * MS + 400_000), 8 * MS + 400_000);
    }

    #[test]
    fn a_grid_anchored_now_starts_one_period_later() {
        let now = 123_456_789;
        let mut p = Pacer::on_grid(10 * MS, now % (10 * MS), now);
        assert_eq!(p.due(now), now + 10 * MS);
        assert_eq!(p.served(now + 10 * MS).skipped, 0);
        assert_eq!(p.due(now + 10 * MS + 1), now + 20 * MS);
    }

    #[test]
    fn after_a_stall_the_missed_slots_are_counted_once_and_the_grid_is_kept() {
        let period = 10 * MS;
        let mut p = Pacer::on_grid(period, 3 * MS, 0);
        let mut slot = p.due(0);
        assert_eq!(slot, 3 * MS);
        let tick = p.served(slot + 50_000);
        assert_eq!(
            (tick.slot_ns, tick.late_ns, tick.skipped),
            (slot, 50_000, 0)
        );
        // The loop (or the whole process) stalls for 200.5 ms after that slot: the 20 slots
        // that passed meanwhile are skipped, and the next one is on the old grid.
        let resumed = slot + 200 * MS + 500_000;
        slot = p.due(resumed);
        assert_eq!(slot, 3 * MS + 21 * period);
        let tick = p.served(slot);
        assert_eq!((tick.slot_ns, tick.late_ns, tick.skipped), (slot, 0, 20));
        assert_eq!(p.skipped_total(), 20);
        // Later turns follow one another, period after period, and skip nothing.
        for k in 1..=100 {
            assert_eq!(p.due(slot + (k - 1) * period + 1), slot + k * period);
            assert_eq!(p.served(slot + k * period).skipped, 0);
        }
        assert_eq!(p.skipped_total(), 20);
    }

    #[test]
    fn slots_skipped_before_a_sleep_cut_short_are_reported_by_the_next_tick() {
        let mut p = Pacer::on_grid(MS, 0, 0);
        // Three slots passed; the sleep for the fourth is cut short by a signal (no `served`).
        assert_eq!(p.due(3 * MS + 10), 4 * MS);
        // Sleeping again for it skips nothing more, and its tick tells of the three.
        assert_eq!(p.due(3 * MS + 20), 4 * MS);
        let tick = p.served(4 * MS);
        assert_eq!((tick.slot_ns, tick.skipped), (4 * MS, 3));
        assert_eq!(p.skipped_total(), 3);
        assert_eq!(p.served(5 * MS).skipped, 0);
    }
}
