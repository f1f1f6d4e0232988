//! `cik-bench jitter`: how much this machine takes a core away from a spinning thread (steal,
//! interrupts, other tasks), the floor under any end-to-end latency tail measured on it.

use std::time::{Duration, Instant};

use anyhow::bail;
use serde_json::json;

use crate::spawn::pin_to;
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
    gap_us: f64,
    /// Print JSON (the only format).
    #[arg(long)]
    json: bool,
}

/// Gap thresholds (us) counted per core.
const THRESHOLDS_US: [f64; 6] = [10.0, 20.0, 50.0, 100.0, 200.0, 1000.0];

/// Spins on `cpu` for `seconds`, returning every gap (us) longer than `min_us` between two
/// consecutive reads of the clock, with the time (s) it began.
fn spin(cpu: usize, seconds: f64, min_us: f64) -> Vec<(f64, f64)> {
    pin_to(cpu);
    let started = Instant::now();
    let end = Duration::from_secs_f64(seconds);
    let mut gaps = Vec::new();
    let mut last = Duration::ZERO;
    loop {
        let now = started.elapsed();
        let gap_us = (now - last).as_secs_f64() * 1e6;
        if gap_us > min_us {
            gaps.push((last.as_secs_f64(), gap_us));
        }
        last = now;
        if now >= end {
            return gaps;
        }
    }
}

pub fn run(args: &JitterArgs) -> anyhow::Result<()> {
    if args.cpus.is_empty() || args.seconds.is_nan() || args.seconds <= 0.0 {
        bail!("need at least one --cpus entry and --seconds > 0");
    }
    let out = measure(args);
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

impl JitterArgs {
    /// Both cores of a 2-core machine, `seconds` long, 25 us windows, 20 us gaps.
    pub fn both_cores(seconds: f64) -> Self {
        Self {
            cpus: vec![0, 1],
            seconds,
            window_us: 25.0,
            gap_us: 20.0,
            json: true,
        }
    }
}

/// Measures and returns the JSON record.
pub fn measure(args: &JitterArgs) -> serde_json::Value {
    let min_us = THRESHOLDS_US[0].min(args.gap_us);
    let per_core: Vec<Vec<(f64, f64)>> = std::thread::scope(|s| {
        let handles: Vec<_> = args
            .cpus
            .iter()
            .map(|&cpu| s.spawn(move || spin(cpu, args.seconds, min_us)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_default())
            .collect()
    });
    // A window of `window_us` is hit if a gap > gap_us on any measured core overlaps it.
    let mut hit_s: Vec<(f64, f64)> = per_core
        .iter()
        .flatten()
        .filter(|(_, g)| *g > args.gap_us)
        .map(|(t, g)| (*t - args.window_us * 1e-6, *t + g * 1e-6))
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
        .zip(&per_core)
        .map(|(cpu, gaps)| {
            let per_s: Vec<_> = THRESHOLDS_US
                .iter()
                .map(|t| {
                    json!({
                        "gap_over_us": t,
                        "per_second": gaps.iter().filter(|(_, g)| g > t).count() as f64 / args.seconds,
                    })
                })
                .collect();
            let max = gaps.iter().map(|g| g.1).fold(0.0f64, f64::max);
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
