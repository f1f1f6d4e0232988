//! `cik-bench jitter`: how much this machine takes a core away from a spinning thread (steal,
//! interrupts, other tasks), the floor under any end-to-end latency tail measured on it, and
//! where in a periodic loop's period those gaps recur.

use anyhow::bail;
use cik_rt::monotonic_ns;
use serde_json::json;

use crate::stats::cpu_model;

/// Arguments of `cik-bench jitter`.
#[derive(Debug, clap::Args)]
pub struct JitterArgs {
    /// Cores to measure, at the same time (one spinning thread each).
    #[arg(long, value_delimiter = ',', default_value = "0,1")]
    cpus: Vec<usize>,
    /// Length of the measurement (s).
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// Length of the operation whose tail you care about (us): the share of such windows
    /// that a gap longer than `--gap-us` falls into is reported.
    #[arg(long, default_value_t = 25.0)]
    window_us: f64,
    /// The gap length that matters (us).
    #[arg(long, default_value_t = 20.0)]
    pub(crate) gap_us: f64,
    /// Period of the loop you will run (us): the gaps are also folded onto it, to find where
    /// in each period a window of `--window-us` meets the fewest of them (a periodic loop
    /// placed there steps around the kernel tick, whose gaps recur at one phase).
    #[arg(long, default_value_t = 1000.0)]
    period_us: f64,
    /// Print JSON (the only format).
    #[arg(long)]
    json: bool,
}

/// Gap thresholds (us) counted per core.
const THRESHOLDS_US: [f64; 6] = [10.0, 20.0, 50.0, 100.0, 200.0, 1000.0];

/// A stretch of time in which a spinning thread did not run.
#[derive(Debug, Clone, Copy)]
pub struct Gap {
    /// When it began (CLOCK_MONOTONIC, ns): the last clock read before it.
    pub start_ns: u64,
    /// How long it lasted (us).
    pub len_us: f64,
}

/// Spins on `cpu` for `seconds`, returning every gap longer than `min_us` between two
/// consecutive reads of the clock.
fn spin(cpu: usize, seconds: f64, min_us: f64) -> Vec<Gap> {
    // Best effort: unpinned, the thread measures whichever cores it runs on.
    let _ = cik_rt::pin_to_cpu(cpu);
    let started = monotonic_ns();
    let end = started + (seconds * 1e9) as u64;
    let min_ns = (min_us * 1e3) as u64;
    let mut gaps = Vec::new();
    let mut last = started;
    loop {
        let now = monotonic_ns();
        if now - last > min_ns {
            gaps.push(Gap {
                start_ns: last,
                len_us: (now - last) as f64 * 1e-3,
            });
        }
        last = now;
        if now >= end {
            return gaps;
        }
    }
}

pub fn run(args: &JitterArgs) -> anyhow::Result<()> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if args.cpus.is_empty() {
        bail!("need at least one --cpus entry");
    }
    for (name, v) in [
        ("--seconds", args.seconds),
        ("--window-us", args.window_us),
        ("--gap-us", args.gap_us),
    ] {
        if !positive(v) {
            bail!("{name} must be > 0, got {v}");
        }
    }
    if !(args.period_us.is_finite() && (10.0..=1e6).contains(&args.period_us)) {
        bail!(
            "--period-us must be between 10 and 1000000, got {}",
            args.period_us
        );
    }
    let gaps = record(args);
    let mut out = report(args, &gaps);
    let period_ns = (args.period_us * 1e3) as u64;
    let window_ns = (args.window_us * 1e3) as u64;
    out["phase"] = quiet_phase(&gaps, args.seconds, period_ns, window_ns, args.gap_us).json();
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

/// Where in a loop's period the machine's gaps fall.
#[derive(Debug, Clone, Copy)]
pub struct QuietPhase {
    /// The loop's period (ns).
    pub period_ns: u64,
    /// The window that should stay clear (ns).
    pub window_ns: u64,
    /// The offset into the period at which a window meets the fewest gaps (ns).
    pub quietest_offset_ns: u64,
    /// Gaps per second meeting a window placed there.
    pub quietest_per_s: f64,
    /// The offset at which a window meets the most (ns).
    pub busiest_offset_ns: u64,
    /// Gaps per second meeting a window placed there.
    pub busiest_per_s: f64,
}

/// Width of the offsets [`quiet_phase`] tries (ns).
const PHASE_BIN_NS: u64 = 10_000;

/// Folds every gap longer than `gap_us` (on any core) onto a period of `period_ns` and finds
/// the offsets at which a window of `window_ns` meets the fewest and the most of them. Among
/// equally quiet offsets it takes the middle of the longest run, the one furthest from a gap.
/// Offsets are tried in bins of 10 us (the last one shorter when the period is not a multiple).
pub fn quiet_phase(
    per_core: &[Vec<Gap>],
    seconds: f64,
    period_ns: u64,
    window_ns: u64,
    gap_us: f64,
) -> QuietPhase {
    let period_ns = period_ns.max(PHASE_BIN_NS);
    let bins = period_ns.div_ceil(PHASE_BIN_NS) as usize;
    let bin_of = |phase_ns: u64| (phase_ns / PHASE_BIN_NS) as usize;
    let mut hits = vec![0u32; bins];
    for g in per_core.iter().flatten().filter(|g| g.len_us > gap_us) {
        // A window starting at `o` meets the gap if o lies in [start - window, end]: fold that
        // interval onto the period and mark every bin it touches.
        let span_ns = window_ns + (g.len_us * 1e3) as u64;
        if span_ns >= period_ns {
            hits.iter_mut().for_each(|h| *h += 1);
            continue;
        }
        let from_ns = (g.start_ns % period_ns + period_ns - window_ns % period_ns) % period_ns;
        let (first, last) = (bin_of(from_ns), bin_of((from_ns + span_ns) % period_ns));
        let count = if from_ns + span_ns < period_ns {
            last - first + 1
        } else {
            bins - first + last + 1
        };
        for k in 0..count.min(bins) {
            hits[(first + k) % bins] += 1;
        }
    }
    let min = hits.iter().copied().min().unwrap_or(0);
    let (busiest, max) = hits
        .iter()
        .copied()
        .enumerate()
        .max_by_key(|&(_, h)| h)
        .unwrap_or((0, 0));
    // The longest circular run of bins at the minimum.
    let (mut best_start, mut best_len, mut run_start, mut run_len) = (0, 0, 0, 0);
    for k in 0..2 * bins {
        if hits[k % bins] == min {
            if run_len == 0 {
                run_start = k;
            }
            run_len += 1;
            if run_len > best_len && run_len <= bins {
                (best_start, best_len) = (run_start, run_len);
            }
        } else {
            run_len = 0;
        }
    }
    let run_middle_ns = best_start as u64 * PHASE_BIN_NS + best_len as u64 * PHASE_BIN_NS / 2;
    let bin_centre_ns = |b: usize| (b as u64 * PHASE_BIN_NS + PHASE_BIN_NS / 2).min(period_ns - 1);
    QuietPhase {
        period_ns,
        window_ns,
        quietest_offset_ns: run_middle_ns % period_ns,
        quietest_per_s: f64::from(min) / seconds,
        busiest_offset_ns: bin_centre_ns(busiest),
        busiest_per_s: f64::from(max) / seconds,
    }
}

impl QuietPhase {
    /// The JSON record.
    pub fn json(&self) -> serde_json::Value {
        json!({
            "period_us": self.period_ns as f64 * 1e-3,
            "window_us": self.window_ns as f64 * 1e-3,
            "quietest_offset_us": self.quietest_offset_ns as f64 * 1e-3,
            "gaps_per_s_in_window_at_quietest": self.quietest_per_s,
            "busiest_offset_us": self.busiest_offset_ns as f64 * 1e-3,
            "gaps_per_s_in_window_at_busiest": self.busiest_per_s,
        })
    }
}

impl JitterArgs {
    /// Both cores of a 2-core machine, `seconds` long, 25 us windows, 20 us gaps.
    pub fn both_cores(seconds: f64) -> Self {
        Self {
            cpus: vec![0, 1],
            seconds,
            window_us: 25.0,
            gap_us: 20.0,
            period_us: 1000.0,
            json: true,
        }
    }
}

/// Spins on every core of `args` at once and returns each core's gaps.
pub fn record(args: &JitterArgs) -> Vec<Vec<Gap>> {
    let min_us = THRESHOLDS_US[0].min(args.gap_us);
    std::thread::scope(|s| {
        let handles: Vec<_> = args
            .cpus
            .iter()
            .map(|&cpu| s.spawn(move || spin(cpu, args.seconds, min_us)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_default())
            .collect()
    })
}

/// The JSON record of `per_core` (as [`record`] returns it for `args`).
pub fn report(args: &JitterArgs, per_core: &[Vec<Gap>]) -> serde_json::Value {
    // A window of `window_us` is hit if a gap > gap_us on any measured core overlaps it.
    let mut hit_s: Vec<(f64, f64)> = per_core
        .iter()
        .flatten()
        .filter(|g| g.len_us > args.gap_us)
        .map(|g| {
            let t = g.start_ns as f64 * 1e-9;
            (t - args.window_us * 1e-6, t + g.len_us * 1e-6)
        })
        .collect();
    hit_s.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut covered = 0.0;
    let mut cur: Option<(f64, f64)> = None;
    for (a, b) in hit_s {
        cur = match cur {
            Some((ca, cb)) if a <= cb => Some((ca, cb.max(b))),
            Some((ca, cb)) => {
                covered += cb - ca;
                Some((a, b))
            }
            None => Some((a, b)),
        };
    }
    if let Some((a, b)) = cur {
        covered += b - a;
    }
    let cores: Vec<_> = args
        .cpus
        .iter()
        .zip(per_core)
        .map(|(cpu, gaps)| {
            let per_s: Vec<_> = THRESHOLDS_US
                .iter()
                .map(|t| {
                    json!({
                        "gap_over_us": t,
                        "per_second": gaps.iter().filter(|g| g.len_us > *t).count() as f64 / args.seconds,
                    })
                })
                .collect();
            let max = gaps.iter().map(|g| g.len_us).fold(0.0f64, f64::max);
            json!({"cpu": cpu, "gaps": per_s, "max_gap_us": max})
        })
        .collect();
    json!({
        "seconds": args.seconds,
        "cores": cores,
        "window_us": args.window_us,
        "gap_us": args.gap_us,
        "windows_hit_fraction": (covered / args.seconds).min(1.0),
        "cpu": cpu_model(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Gaps recurring every period at `phase_us`, `len_us` long, over `periods` periods.
    fn recurring(phase_us: u64, len_us: f64, periods: u64) -> Vec<Gap> {
        (0..periods)
            .map(|k| Gap {
                start_ns: 1_000_000_000_000 + k * 1_000_000 + phase_us * 1000,
                len_us,
            })
            .collect()
    }

    #[test]
    fn the_quietest_offset_is_the_middle_of_the_longest_clear_stretch() {
        // 1 ms period, a 30 us gap at 950 us (one core) and at 300 us (the other): windows of
        // 100 us starting in [200, 330] or [850, 980] meet one (give or take a 10 us bin); [330, 850] is the longest
        // clear stretch.
        let gaps = vec![recurring(950, 30.0, 1000), recurring(300, 30.0, 1000)];
        let q = quiet_phase(&gaps, 1.0, 1_000_000, 100_000, 20.0);
        let quiet_us = q.quietest_offset_ns / 1000;
        assert!((570..=610).contains(&quiet_us), "quietest at {quiet_us} us");
        assert_eq!(q.quietest_per_s, 0.0);
        let busy_us = q.busiest_offset_ns / 1000;
        assert!(
            (200..=340).contains(&busy_us) || (850..=990).contains(&busy_us),
            "busiest at {busy_us} us"
        );
        assert_eq!(q.busiest_per_s, 1000.0);
    }

    #[test]
    fn gaps_folded_across_the_end_of_a_period_that_is_no_multiple_of_a_bin() {
        // 1505 us period (the last bin 5 us long); a 30 us gap every period at 1500 us: windows
        // starting in [1400, 1505) or [0, 25] meet it, so the clear stretch is (25, 1400).
        let period_ns = 1_505_000;
        let gaps = vec![
            (0..1000)
                .map(|k| Gap {
                    start_ns: 1_000_000_000_000 - 1_000_000_000_000 % period_ns
                        + k * period_ns
                        + 1_500_000,
                    len_us: 30.0,
                })
                .collect::<Vec<_>>(),
        ];
        let q = quiet_phase(&gaps, 1.0, period_ns, 100_000, 20.0);
        let quiet_us = q.quietest_offset_ns / 1000;
        assert!((690..=735).contains(&quiet_us), "quietest at {quiet_us} us");
        assert_eq!(q.quietest_per_s, 0.0);
        let busy_us = q.busiest_offset_ns / 1000;
        assert!(busy_us >= 1390 || busy_us <= 35, "busiest at {busy_us} us");
        assert_eq!(q.busiest_per_s, 1000.0);
        assert!(q.busiest_offset_ns < period_ns);
    }

    #[test]
    fn short_gaps_and_gaps_longer_than_the_period_are_handled() {
        // Gaps under the threshold do not count; one longer than the period meets every offset.
        let mut gaps = vec![recurring(500, 5.0, 100)];
        gaps[0].push(Gap {
            start_ns: 7_000_000_123,
            len_us: 3000.0,
        });
        let q = quiet_phase(&gaps, 1.0, 1_000_000, 100_000, 20.0);
        assert_eq!(q.quietest_per_s, 1.0);
        assert_eq!(q.busiest_per_s, 1.0);
    }
}
