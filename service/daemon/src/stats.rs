//! Loop statistics: counters and the solve-time histogram, kept without allocation and
//! turned into the status message about once a second.

use cik_rt::Tick;
use cik_schemas::LoopStats;

use crate::histogram::Histogram;

/// Counters of the solver loop.
#[derive(Debug, Clone, Default)]
pub struct Stats {
    /// The counters as published.
    pub wire: LoopStats,
    /// Solve times.
    pub solve: Histogram,
    cycles_at_last_status: u64,
    last_status_ns: u64,
    window_lateness_ns: u64,
}

impl Stats {
    /// Records a turn of the fixed-rate loop: how late it woke past its slot, and the slots it
    /// skipped because the loop was behind them (one overrun, however many slots).
    pub fn record_tick(&mut self, tick: &Tick) {
        self.window_lateness_ns = self.window_lateness_ns.max(tick.late_ns);
        if tick.skipped > 0 {
            self.wire.overruns += 1;
            self.wire.cycles_skipped += tick.skipped;
        }
    }

    /// Records one solve of `ns` nanoseconds.
    pub fn record_solve(&mut self, ns: u64) {
        self.solve.record(ns);
        self.wire.solves += 1;
    }

    /// Whether a status is due at `now_ns` (every `interval_ns`).
    pub fn status_due(&self, now_ns: u64, interval_ns: u64) -> bool {
        now_ns.saturating_sub(self.last_status_ns) >= interval_ns
    }

    /// Fills the derived fields (rate, percentiles, histogram) for a status at `now_ns`.
    pub fn snapshot(&mut self, now_ns: u64) -> LoopStats {
        let dt = now_ns.saturating_sub(self.last_status_ns);
        if self.last_status_ns != 0 && dt > 0 {
            let cycles = self.wire.cycles - self.cycles_at_last_status;
            self.wire.rate_hz = cycles as f64 * 1e9 / dt as f64;
        }
        self.cycles_at_last_status = self.wire.cycles;
        self.last_status_ns = now_ns;
        self.wire.max_lateness_ns = std::mem::take(&mut self.window_lateness_ns);
        self.wire.solve_ns = self.solve.summary();
        self.wire.histogram = *self.solve.buckets();
        self.wire
    }
}
