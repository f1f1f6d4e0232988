//! `cik-bench soak`: a long run of the real service under streaming goals, moving obstacles
//! and point clouds coming and going; records its RSS over time, overruns, latency and the
//! goal accounting, and fails on memory growth or an unaccounted goal.

use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use cik_client::{ChainTarget, PoseMsg, ServiceProcess};
use cik_rt::Pacer;
use rand::{Rng, SeedableRng};
use serde_json::json;

use crate::chart;
use crate::stats::{cpu_model, percentile};

/// Arguments of `cik-bench soak`.
#[derive(Debug, clap::Args)]
pub struct SoakArgs {
    /// Robot the service loads.
    #[arg(long, default_value = "ur5")]
    robot: String,
    /// The service's fixed loop rate, and the rate the client publishes goals at (Hz).
    #[arg(long, default_value_t = 1000.0)]
    rate_hz: f64,
    /// Length of the run (s).
    #[arg(long, default_value_t = 600.0)]
    seconds: f64,
    /// Time after which memory must stop growing (s).
    #[arg(long, default_value_t = 5.0)]
    warmup_s: f64,
    /// Largest allowed RSS growth after warm-up (KiB); beyond it the command fails.
    #[arg(long, default_value_t = 1024)]
    max_rss_growth_kib: u64,
    /// A point cloud is added or removed this often (s).
    #[arg(long, default_value_t = 2.0)]
    cloud_every_s: f64,
    /// SCHED_FIFO priority asked of the service's solver thread (0: none).
    #[arg(long, default_value_t = 20)]
    rt_priority: u32,
    /// The cik-service binary (default: `$CIK_SERVICE_BIN`, else next to this one, else on
    /// PATH).
    #[arg(long)]
    service: Option<std::path::PathBuf>,
    /// Print JSON (the only format).
    #[arg(long)]
    json: bool,
    /// Also write SVG plots into this folder: `soak-latency-histogram.svg`,
    /// `soak-latency-over-time.svg` (p50, p99 and max per second) and `soak-rss.svg`.
    #[arg(long)]
    plots: Option<std::path::PathBuf>,
}

/// Resident set size of `pid` in KiB, from `/proc/<pid>/status`.
fn rss_kib(pid: u32) -> anyhow::Result<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status"))
        .with_context(|| format!("reading /proc/{pid}/status"))?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .context("no VmRSS line")
}

fn at(p: [f64; 3]) -> PoseMsg {
    PoseMsg {
        position_m: p,
        quaternion_xyzw: [0.0, 0.0, 0.0, 1.0],
    }
}

pub fn run(args: &SoakArgs) -> anyhow::Result<()> {
    if !(args.rate_hz > 0.0 && args.seconds > args.warmup_s && args.warmup_s >= 0.0) {
        bail!("need --rate-hz > 0 and --seconds > --warmup-s >= 0");
    }
    let rate = format!("{}", args.rate_hz);
    let priority = args.rt_priority.to_string();
    let mut service_args = vec!["--robot", &args.robot, "--rate-hz", &rate, "--cpu", "1"];
    if args.rt_priority > 0 {
        service_args.extend(["--rt-priority", &priority]);
    }
    let mut service = ServiceProcess::builder().args(&service_args);
    if let Some(exe) = &args.service {
        service = service.exe(exe);
    }
    let service = service.start()?;
    let mut c = service.connect()?;
    // Keep this process off the service's core (best effort).
    let _ = cik_rt::pin_to_cpu(0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    c.add_sphere(1, 0.05, at([0.6, 0.4, 0.3]))?;

    let mut rss: Vec<(f64, u64)> = Vec::new();
    let mut latency_us: Vec<f64> = Vec::new();
    let mut latency_at_s: Vec<f64> = Vec::new();
    let (mut sent, mut timeouts, mut clouds) = (0u64, 0u64, 0u64);
    let mut cloud_present = false;
    let mut warm: Option<(u64, u64)> = None; // (RSS KiB, loop allocations) at warm-up end
    let started = Instant::now();
    // The client's loop: one goal a period, a slot it missed skipped.
    let mut pacer = Pacer::starting_now(args.rate_hz)?;
    let mut next_rss_s = 0.0;
    let mut next_cloud_s = args.cloud_every_s;
    loop {
        let t_s = started.elapsed().as_secs_f64();
        if t_s >= args.seconds {
            break;
        }
        let x = 0.05 * (t_s * 1.3).sin();
        let t0 = Instant::now();
        let seq = c.set_goal(ChainTarget::relative(
            [x, 0.03 * (t_s * 0.7).cos(), 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ))?;
        sent += 1;
        c.move_obstacle(1, at([0.6, 0.4 + x, 0.3]))?;
        match c.wait_for_goal(seq, Duration::from_millis(100)) {
            Ok(_) => {
                latency_us.push(t0.elapsed().as_secs_f64() * 1e6);
                latency_at_s.push(t_s);
            }
            Err(_) => timeouts += 1,
        }
        if t_s >= next_cloud_s {
            next_cloud_s += args.cloud_every_s;
            if cloud_present {
                c.remove_obstacle(2)?;
            } else {
                let n = rng.random_range(500..3000);
                let cloud: Vec<[f64; 3]> = (0..n)
                    .map(|_| {
                        [
                            rng.random_range(-0.1..0.1),
                            rng.random_range(-0.1..0.1),
                            rng.random_range(-0.1..0.1),
                        ]
                    })
                    .collect();
                c.add_point_cloud(2, &cloud, at([-0.6, 0.4, 0.4]))?;
                clouds += 1;
            }
            cloud_present = !cloud_present;
        }
        if t_s >= next_rss_s {
            next_rss_s += 1.0;
            rss.push((t_s, rss_kib(service.pid())?));
            if warm.is_none()
                && t_s >= args.warmup_s
                && let Some(s) = c.stats()
            {
                warm = Some((rss.last().map_or(0, |r| r.1), s.stats.loop_allocations));
            }
        }
        pacer.sleep();
    }
    // Let the last goals' accounting reach the status (published about once a second).
    let deadline = Instant::now() + Duration::from_secs(5);
    let status = loop {
        std::thread::sleep(Duration::from_millis(100));
        let s = c.stats().context("no status")?.stats;
        if s.goals_received >= sent || Instant::now() > deadline {
            break s;
        }
    };
    let final_rss = rss_kib(service.pid())?;
    rss.push((started.elapsed().as_secs_f64(), final_rss));
    drop(service);

    let (warm_rss, warm_allocs) = warm.context("the run ended before its warm-up")?;
    let peak_after = rss
        .iter()
        .filter(|(t, _)| *t >= args.warmup_s)
        .map(|r| r.1)
        .max()
        .unwrap_or(warm_rss);
    let growth_kib = peak_after.saturating_sub(warm_rss);
    let accounted = status.goals_answered + status.goals_superseded;
    let unaccounted = sent.saturating_sub(accounted) + status.goals_received.abs_diff(accounted);
    if let Some(dir) = &args.plots {
        write_plots(dir, &latency_at_s, &latency_us, &rss)?;
    }
    latency_us.sort_by(f64::total_cmp);
    let out = json!({
        "robot": args.robot,
        "rate_hz": args.rate_hz,
        "seconds": args.seconds,
        "warmup_s": args.warmup_s,
        "rss_kib": {
            "at_warmup": warm_rss,
            "peak_after_warmup": peak_after,
            "final": final_rss,
            "growth_after_warmup": growth_kib,
            "limit_growth": args.max_rss_growth_kib,
            "samples_t_s_kib": rss,
        },
        "goals": {
            "sent": sent,
            "received": status.goals_received,
            "answered": status.goals_answered,
            "superseded": status.goals_superseded,
            "rejected": status.goals_rejected,
            "unaccounted": unaccounted,
            "client_timeouts": timeouts,
        },
        "latency_us": {
            "p50": percentile(&latency_us, 0.5),
            "p99": percentile(&latency_us, 0.99),
            "p999": percentile(&latency_us, 0.999),
            "max": latency_us.last().copied().unwrap_or(0.0),
        },
        "loop": {
            "cycles": status.cycles,
            "overruns": status.overruns,
            "cycles_skipped": status.cycles_skipped,
            "max_lateness_us": status.max_lateness_ns as f64 * 1e-3,
            "solve_ns_p50_p90_p99_p999_max": status.solve_ns,
            "allocations_after_warmup": status.loop_allocations.saturating_sub(warm_allocs),
            "realtime": status.realtime != 0,
        },
        "obstacles": {
            "clouds_added": clouds,
            "poses_applied": status.poses_applied,
            "shapes_applied": status.shapes_applied,
            "shapes_refused": status.shapes_refused,
        },
        "cpu": cpu_model(),
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    if growth_kib > args.max_rss_growth_kib {
        bail!(
            "RSS grew by {growth_kib} KiB after warm-up (limit {} KiB)",
            args.max_rss_growth_kib
        );
    }
    if unaccounted > 0 {
        bail!("{unaccounted} goals neither answered nor reported superseded");
    }
    Ok(())
}

/// The soak's plots: the latency histogram, latency per second over time, RSS over time.
fn write_plots(
    dir: &std::path::Path,
    at_s: &[f64],
    latency_us: &[f64],
    rss: &[(f64, u64)],
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    chart::latency_histogram(
        &dir.join("soak-latency-histogram.svg"),
        "Soak: goal-to-solution latency",
        &[("goal to solution".to_string(), latency_us.to_vec())],
        80,
    )?;
    // Per whole second of the run: p50, p99 and max of the goals sent in it.
    let seconds = at_s.last().map_or(0, |t| *t as usize + 1);
    let mut per_second: Vec<Vec<f64>> = vec![Vec::new(); seconds];
    for (t, l) in at_s.iter().zip(latency_us) {
        per_second[*t as usize].push(*l);
    }
    let mut lines: [(String, Vec<(f64, f64)>); 3] = [
        ("p50".to_string(), Vec::new()),
        ("p99".to_string(), Vec::new()),
        ("max".to_string(), Vec::new()),
    ];
    for (s, v) in per_second.iter_mut().enumerate() {
        if v.is_empty() {
            continue;
        }
        v.sort_by(f64::total_cmp);
        let x = s as f64 + 0.5;
        lines[0].1.push((x, percentile(v, 0.5)));
        lines[1].1.push((x, percentile(v, 0.99)));
        lines[2].1.push((x, v[v.len() - 1]));
    }
    chart::xy_lines(
        &dir.join("soak-latency-over-time.svg"),
        "Soak: latency per second",
        "time (s)",
        "us",
        &lines,
    )?;
    let rss_mib: Vec<(f64, f64)> = rss.iter().map(|(t, k)| (*t, *k as f64 / 1024.0)).collect();
    chart::xy_lines(
        &dir.join("soak-rss.svg"),
        "Soak: the service's resident set size",
        "time (s)",
        "MiB",
        &[("RSS".to_string(), rss_mib)],
    )
}
