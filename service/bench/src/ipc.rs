//! `cik-bench ipc`: spawns the real service and measures end-to-end latency from publishing a
//! goal through cik-client to receiving the solution that answers it, in this other process;
//! with `--tunnel`, through two `cik-tunnel`s between two iceoryx2 domains.

use std::io::Write as _;
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use cik_client::{ChainTarget, Client, ServiceProcess, TunnelProcess, free_loopback_port};
use cik_rt::{Pacer, monotonic_ns};
use rand::{Rng, SeedableRng};
use serde_json::json;

use crate::stats::{Summary, cpu_model, percentile as pct};

/// When in its period the client sends each goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Phase {
    /// Strictly periodic, on a grid of CLOCK_MONOTONIC at `--offset-us` into every period.
    Fixed,
    /// A uniform offset in the first half of every period.
    Random,
}

/// The span after a goal is sent that the choice of `--offset-us` keeps clear of the machine's
/// recurring gaps: the round trip and a margin (us).
const ROUND_TRIP_WINDOW_US: f64 = 100.0;

/// Length of the jitter measurement before the run (s).
const JITTER_S: f64 = 2.0;

/// How long the tunnel may take to carry the service's first status across.
const TUNNEL_CONNECT: Duration = Duration::from_secs(30);

/// Arguments of `cik-bench ipc`.
#[derive(Debug, clap::Args)]
pub struct IpcArgs {
    /// Robot the service loads.
    #[arg(long, default_value = "ur5")]
    robot: String,
    /// Goals per second sent by the client.
    #[arg(long, default_value_t = 1000.0)]
    rate_hz: f64,
    /// Length of the run (s).
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// How service and client wait: event (sleep on iceoryx2 events) or busy-poll (both spin).
    #[arg(long, default_value = "event")]
    wait: String,
    /// When in its period each goal is sent: `fixed` (strictly periodic on a grid of
    /// CLOCK_MONOTONIC, as a controller's loop; after a stall it skips the slots it missed
    /// and stays on the grid) or `random` (a uniform offset in the first half of every
    /// period: the run samples every phase, so a goal now and then meets the kernel's tick,
    /// which takes both cores at once).
    #[arg(long, value_enum, default_value_t = Phase::Fixed)]
    phase: Phase,
    /// With `--phase fixed`: how far into every period each goal is sent (us). Default: the
    /// offset at which the jitter measured before the run put the fewest gaps into the
    /// round trip's window, i.e. a loop placed away from the tick, as one tunes a controller
    /// on a kernel without nohz_full.
    #[arg(long)]
    offset_us: Option<f64>,
    /// Also write every measured round trip to this CSV file (CLOCK_MONOTONIC ns: sent,
    /// read by the service, published, received; and the solve time).
    #[arg(long)]
    samples: Option<std::path::PathBuf>,
    /// Also write an SVG of the latency histograms (goal to solution, and the solve alone)
    /// into this folder: `ipc-<wait>-latency-histogram.svg`.
    #[arg(long)]
    plots: Option<std::path::PathBuf>,
    /// The cik-service binary (default: `$CIK_SERVICE_BIN`, else next to this one, else on
    /// PATH).
    #[arg(long)]
    service: Option<std::path::PathBuf>,
    /// Through the network path instead of shared memory: the service runs in an iceoryx2
    /// domain of its own (`$CIK_DOMAIN`) with a `cik-tunnel` listening on loopback, and this
    /// client reaches it through a second `cik-tunnel` in this process's domain, so that
    /// nothing crosses but the Zenoh link (`cik-tunnel` from `$CIK_TUNNEL_BIN`, else next to
    /// this binary, else on PATH; build it with `--features tunnel`).
    #[arg(long)]
    tunnel: bool,
    /// A command to run beside the measurement once the service is up, e.g. a viewer
    /// (`{instance}` is replaced by the service's instance): started through `sh -c` in a
    /// process group of its own, given `--attach-wait-s` to settle, stopped at the end.
    #[arg(long)]
    attach: Option<String>,
    /// Seconds between starting `--attach` and the measurement.
    #[arg(long, default_value_t = 10.0)]
    attach_wait_s: f64,
    /// Print JSON (the only format).
    #[arg(long)]
    json: bool,
}

/// A command run beside the measurement, stopped (its whole process group) when dropped.
struct Attached(std::process::Child);

impl Attached {
    fn start(command: &str, instance: &str) -> anyhow::Result<Self> {
        use std::os::unix::process::CommandExt;
        let child = std::process::Command::new("sh")
            .arg("-c")
            .arg(command.replace("{instance}", instance))
            .process_group(0)
            .spawn()
            .with_context(|| format!("starting `{command}`"))?;
        Ok(Self(child))
    }
}

impl Drop for Attached {
    fn drop(&mut self) {
        if let Ok(pid) = i32::try_from(self.0.id()) {
            // The group this command leads; one already gone is fine.
            let _ = std::process::Command::new("kill")
                .args(["-TERM", "--", &format!("-{pid}")])
                .status();
        }
        let _ = self.0.wait();
    }
}

pub fn run(args: &IpcArgs) -> anyhow::Result<()> {
    let busy = match args.wait.as_str() {
        "event" => false,
        "busy-poll" => true,
        other => bail!("--wait is event or busy-poll, not `{other}`"),
    };
    let mut service_args = vec!["--robot", &args.robot, "--wait", &args.wait, "--cpu", "1"];
    if !busy {
        // SCHED_FIFO for the event-driven loop; busy polling stays SCHED_OTHER (the service
        // refuses a spinning SCHED_FIFO thread).
        service_args.extend(["--rt-priority", "20"]);
    }
    if !(args.rate_hz.is_finite() && (1.0..=20_000.0).contains(&args.rate_hz)) {
        bail!(
            "--rate-hz must be between 1 and 20000, got {}",
            args.rate_hz
        );
    }
    // The client's period, as its pacer will run it.
    let period_ns = Pacer::period_for(args.rate_hz)?.as_nanos() as u64;
    match (args.phase, args.offset_us) {
        (Phase::Random, Some(_)) => {
            bail!("--offset-us places a fixed phase: not with --phase random")
        }
        (Phase::Fixed, Some(o)) if !(o.is_finite() && o >= 0.0 && o * 1e3 < period_ns as f64) => {
            bail!(
                "--offset-us must lie in [0, the period) = [0, {} us), got {o}",
                period_ns as f64 * 1e-3
            )
        }
        _ => {}
    }
    // The machine's own gaps first, with nothing else running: the floor under the tail, and
    // the phase at which they recur.
    let jitter_args = crate::jitter::JitterArgs::both_cores(JITTER_S);
    let gaps = crate::jitter::record(&jitter_args);
    let mut jitter = crate::jitter::report(&jitter_args, &gaps);
    let window_ns = (ROUND_TRIP_WINDOW_US * 1e3) as u64;
    let quiet =
        crate::jitter::quiet_phase(&gaps, JITTER_S, period_ns, window_ns, jitter_args.gap_us);
    jitter["phase"] = quiet.json();
    let offset_ns = match (args.phase, args.offset_us) {
        (Phase::Fixed, Some(o)) => (o * 1e3) as u64,
        (Phase::Fixed, None) => quiet.quietest_offset_ns,
        (Phase::Random, _) => 0,
    };
    let mut service = ServiceProcess::builder().args(&service_args);
    if let Some(exe) = &args.service {
        service = service.exe(exe);
    }
    let far_domain = format!("bench-far-{}", std::process::id());
    if args.tunnel {
        service = service.domain(&far_domain);
    }
    let service = service.start()?;
    let (client, tunnels) = if args.tunnel {
        let endpoint = format!("tcp/127.0.0.1:{}", free_loopback_port()?);
        let near = TunnelProcess::client_side(service.instance(), None, &endpoint)?;
        let far = TunnelProcess::service_side(service.instance(), Some(&far_domain), &endpoint)?;
        let client = near
            .connect(TUNNEL_CONNECT)
            .context("connecting through the tunnel")?;
        (client, Some((near, far)))
    } else {
        (service.connect()?, None)
    };
    // An attached command runs in this process's domain: with --tunnel it sees the service
    // through the tunnel, as a viewer on another host would.
    let attached = match &args.attach {
        Some(command) => {
            let a = Attached::start(command, service.instance())?;
            std::thread::sleep(Duration::from_secs_f64(
                args.attach_wait_s.clamp(0.0, 600.0),
            ));
            Some(a)
        }
        None => None,
    };
    let mut out = measure(args, client, busy, period_ns, offset_ns)?;
    drop(attached);
    out["attached"] = json!(args.attach);
    out["path"] = json!(if args.tunnel {
        "tunnel"
    } else {
        "shared-memory"
    });
    if let Some((near, _)) = &tunnels {
        out["tunnel"] = json!({
            "link": "Zenoh over TCP on loopback, between two iceoryx2 domains",
            "service_domain": far_domain,
            "client_domain": cik_client::process_domain().unwrap_or_else(|| "default".into()),
            "binary": near.exe().display().to_string(),
        });
    }
    out["machine_jitter"] = jitter;
    out["service_ready_line"] = json!(service.ready_line());
    if args.phase == Phase::Fixed {
        out["offset_us"] = json!(offset_ns as f64 * 1e-3);
        out["offset_from"] = json!(if args.offset_us.is_some() {
            "--offset-us"
        } else {
            "quietest phase of the jitter measured before the run"
        });
    }
    drop(tunnels);
    drop(service);
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

fn measure(
    args: &IpcArgs,
    mut client: Client,
    busy: bool,
    period_ns: u64,
    offset_ns: u64,
) -> anyhow::Result<serde_json::Value> {
    if busy {
        client.set_spin(Duration::from_secs(1));
    }
    // Keep this process off the service's core (best effort).
    let _ = cik_rt::pin_to_cpu(0);
    let warmup = 200usize;
    let total = (args.seconds * args.rate_hz) as usize + warmup;
    let mut e2e_us = Vec::with_capacity(total);
    let mut solve_us = Vec::with_capacity(total);
    // Where the time goes (CLOCK_MONOTONIC is one clock for every process on the host):
    // client publish -> service reads the goal, reads -> publishes, publishes -> client has it.
    let (mut to_service_us, mut in_service_us, mut to_client_us) = (
        Vec::with_capacity(total),
        Vec::with_capacity(total),
        Vec::with_capacity(total),
    );
    let mut send_late_us = Vec::with_capacity(total);
    let mut timeouts = 0usize;
    let mut samples = match &args.samples {
        Some(path) => {
            let mut f = std::io::BufWriter::new(
                std::fs::File::create(path)
                    .with_context(|| format!("creating {}", path.display()))?,
            );
            writeln!(f, "sent_ns,goal_read_ns,published_ns,received_ns,solve_ns")?;
            Some(f)
        }
        None => None,
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    // The client's loop: a CLOCK_MONOTONIC grid at `offset_ns`, missed slots skipped.
    let mut pacer = Pacer::new(args.rate_hz, Duration::from_nanos(offset_ns))?;
    for k in 0..total {
        // Event mode spins nowhere, the client included, so that it measures the mode as a
        // sleeping controller runs it: its sleep ends late by the timer slack and a wake-up,
        // which `send_late_of_slot_us` reports.
        let slot_ns = if busy { pacer.spin() } else { pacer.sleep() }.slot_ns;
        let send_at = match args.phase {
            Phase::Random => {
                let at = slot_ns + (period_ns as f64 * rng.random_range(0.0..0.5)) as u64;
                if busy {
                    cik_rt::spin_until_ns(at);
                } else {
                    cik_rt::sleep_until_ns(at);
                }
                at
            }
            Phase::Fixed => slot_ns,
        };
        let x = 0.03 * (k as f64 * 0.005).sin();
        let t0 = Instant::now();
        let sent_ns = monotonic_ns();
        if k >= warmup {
            send_late_us.push(sent_ns.saturating_sub(send_at) as f64 * 1e-3);
        }
        let seq = client.set_goal(ChainTarget::relative([x, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]))?;
        match client.wait_for_goal(seq, Duration::from_millis(100)) {
            Ok(s) => {
                let got_ns = monotonic_ns();
                if k >= warmup {
                    e2e_us.push(t0.elapsed().as_secs_f64() * 1e6);
                    solve_us.push(s.solve_time_ns as f64 * 1e-3);
                    let us = |a: u64, b: u64| b.saturating_sub(a) as f64 * 1e-3;
                    to_service_us.push(us(sent_ns, s.goal_read_ns));
                    in_service_us.push(us(s.goal_read_ns, s.published_ns));
                    to_client_us.push(us(s.published_ns, got_ns));
                    if let Some(f) = samples.as_mut() {
                        writeln!(
                            f,
                            "{sent_ns},{},{},{got_ns},{}",
                            s.goal_read_ns, s.published_ns, s.solve_time_ns
                        )?;
                    }
                }
            }
            Err(_) => timeouts += 1,
        }
    }
    if let Some(mut f) = samples {
        f.flush()?;
    }
    std::thread::sleep(Duration::from_millis(1100));
    let status = client.stats().context("no status")?.stats;
    let sent = total as u64;
    if let Some(dir) = &args.plots {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        crate::chart::latency_histogram(
            &dir.join(format!(
                "ipc-{}{}-latency-histogram.svg",
                if args.tunnel { "tunnel-" } else { "" },
                args.wait
            )),
            &format!(
                "cik-bench ipc{}, {} mode: latency",
                if args.tunnel { " --tunnel" } else { "" },
                args.wait
            ),
            &[
                ("goal to solution".to_string(), e2e_us.clone()),
                ("solve".to_string(), solve_us.clone()),
            ],
            80,
        )?;
    }
    e2e_us.sort_by(f64::total_cmp);
    solve_us.sort_by(f64::total_cmp);
    let parts = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        json!({"p50": pct(v, 0.5), "p99": pct(v, 0.99), "p999": pct(v, 0.999)})
    };
    let e2e = Summary::of(&mut e2e_us.clone());
    Ok(json!({
        "robot": args.robot,
        "wait": args.wait,
        "rate_hz": args.rate_hz,
        "phase": format!("{:?}", args.phase).to_lowercase(),
        "seconds": args.seconds,
        "goals_sent": sent,
        "round_trips_measured": e2e_us.len(),
        "end_to_end_us": {"p50": e2e.median, "p99": pct(&e2e_us, 0.99), "p999": pct(&e2e_us, 0.999), "max": e2e.max, "mean": e2e.mean},
        "breakdown_us": {
            "client_publish_to_service_read": parts(&mut to_service_us),
            "service_read_to_publish": parts(&mut in_service_us),
            "service_publish_to_client_receive": parts(&mut to_client_us),
        },
        "solve_us": {"p50": pct(&solve_us, 0.5), "p99": pct(&solve_us, 0.99), "p999": pct(&solve_us, 0.999), "max": solve_us.last().copied().unwrap_or(0.0)},
        "send_late_of_slot_us": parts(&mut send_late_us),
        "client_slots_skipped": pacer.skipped_total(),
        "timeouts": timeouts,
        "service": {
            "goals_received": status.goals_received,
            "goals_answered": status.goals_answered,
            "goals_superseded": status.goals_superseded,
            "lost_goals": sent.saturating_sub(status.goals_answered + status.goals_superseded),
            "overruns": status.overruns,
            "realtime": status.realtime != 0,
            "solve_ns_p50_p90_p99_p999_max": status.solve_ns,
        },
        "cpu": cpu_model(),
    }))
}
