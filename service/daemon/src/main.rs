//! `cik-service`: the CollisionIK real-time solver process. Loads a robot, builds the solver,
//! pins and prioritises its thread, and serves goals from iceoryx2 shared memory.

mod alloc_count;
mod convert;
mod daemon;
mod describe;
mod escape;
#[cfg(test)]
mod fuzz;
mod histogram;
mod hold;
mod ports;
mod stats;
mod view;
mod worker;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, bail};
use cik_engine::{Robot, Solver, SolverSettings};
use cik_rt::Pacer;
use cik_schemas::ServiceName;
use clap::{Parser, ValueEnum};
use iceoryx2::node::NodeWaitFailure;
use iceoryx2::prelude::*;

#[global_allocator]
static ALLOCATOR: alloc_count::Counting = alloc_count::Counting;

/// How the solver thread waits for work.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum WaitKind {
    /// Sleep on iceoryx2 events (or the period's deadline); no CPU while idle.
    Event,
    /// Spin on the goal queue: lowest latency, one core at 100 %. SCHED_OTHER only.
    BusyPoll,
}

/// The `--cpu-latency-us` request: a bound in microseconds, or none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct CpuLatency(Option<u32>);

fn parse_cpu_latency(s: &str) -> Result<CpuLatency, String> {
    if s == "off" {
        return Ok(CpuLatency(None));
    }
    match s.parse::<u32>() {
        Ok(us) if us <= 1_000_000 => Ok(CpuLatency(Some(us))),
        _ => Err(format!(
            "expected microseconds from 0 to 1000000, or `off`, not `{s}`"
        )),
    }
}

/// On or off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Switch {
    On,
    Off,
}

/// The CollisionIK real-time solver process.
#[derive(Debug, Parser)]
#[command(
    name = "cik-service",
    version,
    after_help = "Environment: CIK_DOMAIN names the iceoryx2 domain the services are created \
                  in (unset: the default one; clients must run in the same domain, or reach \
                  it through cik-tunnel)."
)]
struct Args {
    /// Robot name (searched in ./robots and the source tree), a robot folder, or a URDF file.
    #[arg(long, default_value = "ur5")]
    robot: String,
    /// With a URDF file: base link of the chain (default: the URDF's root).
    #[arg(long)]
    base: Option<String>,
    /// With a URDF file: tip link of the chain (default: the SRDF's end effector's parent
    /// link, else the arm's last moving link, gripper branches not counted).
    #[arg(long)]
    tip: Option<String>,
    /// With a URDF file: its SRDF, whose `<disable_collisions>` pairs are never checked and
    /// whose `home`/`ready`/`default` group state is the start.
    #[arg(long)]
    srdf: Option<std::path::PathBuf>,
    /// Instance name: services are `cik/<instance>/...` (default: the robot name).
    #[arg(long)]
    instance: Option<String>,
    /// Solve at this fixed rate with the latest goal, on a grid of CLOCK_MONOTONIC: after an
    /// overrun the slots that passed are skipped and counted (`cycles_skipped`), never served
    /// late, and the grid is kept.
    #[arg(long, conflicts_with = "on_goal")]
    rate_hz: Option<f64>,
    /// Solve on events (the default): for every new goal and every change of the scene, and
    /// while the arm has not reached the held goal, again at up to `--max-rate-hz`.
    #[arg(long)]
    on_goal: bool,
    /// Without `--rate-hz`: the rate of the solves that pursue a held goal the last solve did
    /// not reach (its step cut by the velocity bound, or the arm still moving).
    #[arg(long, default_value_t = 1000.0, conflicts_with = "rate_hz")]
    max_rate_hz: f64,
    /// Pin the solver thread to this CPU.
    #[arg(long)]
    cpu: Option<usize>,
    /// Run the solver thread SCHED_FIFO at this priority (1-99).
    #[arg(long)]
    rt_priority: Option<i32>,
    /// How to wait for work.
    #[arg(long, value_enum, default_value_t = WaitKind::Event)]
    wait: WaitKind,
    /// Do not lock the process's memory.
    #[arg(long)]
    no_mlock: bool,
    /// CPU wake-up latency to ask the kernel for while the service runs (us, PM QoS through
    /// /dev/cpu_dma_latency; needs root), or `off`. At 0 idle cores poll instead of sleeping:
    /// on a VM an event then wakes the service without a round trip through the host.
    #[arg(long, default_value = "0", value_parser = parse_cpu_latency)]
    cpu_latency_us: CpuLatency,
    /// Iteration cap per solve.
    #[arg(long)]
    max_iterations: Option<usize>,
    /// Starting configuration, comma-separated in the robot's joint order (rad or m), e.g.
    /// `--start 0,-1.2,2.4,0,1.57,0`: for a bare URDF, whose zero configuration is often
    /// singular, or to override `cik.toml`'s `start`. Checked like a configuration a client
    /// sets: one finite value per joint, inside its limits.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "Q1,Q2,..."
    )]
    start: Option<Vec<f64>>,
    /// Print the robot model (joints, forward kinematics of its start, every link's collision
    /// capsules and the self-collision pairs the solver checks), then exit.
    #[arg(long)]
    describe: bool,
    /// Escape from dead ends (a goal held out of reach by an obstacle): plan a way out on a
    /// thread of its own and follow it through the solver. A goal may switch it for itself.
    #[arg(long, value_enum, default_value_t = Switch::On)]
    escape: Switch,
    /// With `--describe`: print it as one JSON object.
    #[arg(long, requires = "describe")]
    json: bool,
}

/// Checks a `--start` configuration as the solver will: one finite value per joint, inside
/// its limits; the error names the flag and the joint.
fn check_start(robot: &Robot, start: &[f64]) -> anyhow::Result<()> {
    let joints = robot.model.joints();
    if start.len() != joints.len() {
        bail!(
            "--start has {} values; robot {} has {} joints ({})",
            start.len(),
            robot.config.name,
            joints.len(),
            joints
                .iter()
                .map(|j| j.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    for (j, &v) in joints.iter().zip(start) {
        if !v.is_finite() || v < j.lower || v > j.upper {
            bail!(
                "--start: joint {} is {v}, outside its limits [{}, {}]",
                j.name,
                j.lower,
                j.upper
            );
        }
    }
    Ok(())
}

/// What the OS granted of a request, or `None` after logging its refusal as
/// `cik-service: <what> (<error>); <fallback>`.
fn granted<T>(
    result: std::io::Result<T>,
    what: impl std::fmt::Display,
    fallback: &str,
) -> Option<T> {
    result
        .map_err(|e| eprintln!("cik-service: {what} ({e}); {fallback}"))
        .ok()
}

/// Where a robot given by name is looked for: `$CIK_ROBOTS_DIR`, `./robots`, then the
/// `robots/` folder of the source tree this binary was built from.
pub(crate) fn robot_search_path() -> cik_engine::RobotSearchPath {
    cik_engine::RobotSearchPath::from_env([
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots").into()
    ])
}

fn main() -> anyhow::Result<()> {
    let args = Args::try_parse().unwrap_or_else(|e| {
        // `cik-service demo` was the live demo until it moved out of the real-time binary.
        if std::env::args().skip(1).any(|a| a == "demo") {
            eprintln!(
                "cik-service: the live demo is no longer part of cik-service: run \
                 `cargo run --release -p cik-client --example live_demo` (same options)"
            );
        }
        e.exit()
    });
    set_log_level(LogLevel::Error);
    let mut robot = if args.robot.ends_with(".urdf") {
        Robot::from_urdf_with_srdf(
            std::path::Path::new(&args.robot),
            args.base.as_deref(),
            args.tip.as_deref(),
            args.srdf.as_deref(),
        )?
    } else {
        if args.srdf.is_some() {
            bail!(
                "--srdf is for a bare URDF; a robot folder names its SRDF in cik.toml (`srdf = \"...\"`)"
            );
        }
        Robot::load(&args.robot, &robot_search_path())?
    };
    if let Some(start) = &args.start {
        check_start(&robot, start)?;
        robot.config.start.clone_from(start);
    }
    if args.wait == WaitKind::BusyPoll && args.rt_priority.is_some() {
        bail!(
            "--wait busy-poll with --rt-priority is refused: on this kernel a SCHED_FIFO thread that \
             spins is throttled by the RT scheduler and loses samples; busy-poll at SCHED_OTHER, or \
             use --wait event with SCHED_FIFO"
        );
    }
    if let Some(hz) = args.rate_hz
        && !(hz.is_finite() && (1.0..=20_000.0).contains(&hz))
    {
        bail!("--rate-hz must be between 1 and 20000, got {hz}");
    }
    if !(args.max_rate_hz.is_finite() && (1.0..=20_000.0).contains(&args.max_rate_hz)) {
        bail!(
            "--max-rate-hz must be between 1 and 20000, got {}",
            args.max_rate_hz
        );
    }
    let pursuit_period = Pacer::period_for(args.max_rate_hz)?;
    let instance = args
        .instance
        .clone()
        .unwrap_or_else(|| robot.config.name.clone());
    let name = ServiceName::new(&instance).context("invalid --instance")?;

    // The fixed-rate loop's period, as its pacer runs it.
    let period = args.rate_hz.map(Pacer::period_for).transpose()?;
    let period_s = period.map(|p| p.as_secs_f64());
    let mut settings = SolverSettings {
        dt_s: period_s.unwrap_or(0.001),
        ..SolverSettings::default()
    };
    if let Some(m) = args.max_iterations {
        settings.max_iterations = m;
    }
    // The time cap leaves a fixed-rate cycle room to publish.
    settings.max_time_s = Some(period_s.map_or(0.002, |p| 0.8 * p));
    let solver = Solver::for_robot(&robot, settings).context("building the solver")?;
    // Pairs that overlap at the start (coarse capsules, a folded arm): floored, not pushed.
    for pair in solver.floored_self_pairs() {
        eprintln!(
            "cik-service: links {} and {} overlap by {:.1} mm at the start configuration; the \
             pair may not get closer",
            pair.link_a,
            pair.link_b,
            -pair.distance_m * 1e3
        );
    }
    if args.describe {
        return describe::print(&robot, &solver, args.json);
    }

    // The domain ($CIK_DOMAIN) this service's iceoryx2 files and segments live in.
    let config = cik_schemas::process_config()?;
    let cleaned = worker::clean_stale_resources();
    let node = NodeBuilder::new()
        .name(&format!("cik-service-{instance}").as_str().try_into()?)
        .config(config)
        .create::<ipc::Service>()
        .context("creating the iceoryx2 node")?;
    let ports = ports::SolverPorts::create(&node, &name).with_context(|| {
        format!("creating the services of instance `{instance}` (is another cik-service running with it?)")
    })?;

    let view_ports =
        ports::ViewPorts::create(&node, &name).context("creating the view services")?;
    let (results_tx, results_rx) = std::sync::mpsc::sync_channel(256);
    let (garbage_tx, garbage_rx) = std::sync::mpsc::sync_channel(256);
    let stop = Arc::new(AtomicBool::new(false));
    let worker = {
        let (name, stop, cpu) = (name.clone(), stop.clone(), args.cpu);
        let link_count = robot.model.links().len();
        std::thread::Builder::new()
            .name("cik-shapes".into())
            .spawn(move || worker::run(name, results_tx, garbage_rx, stop, cpu, link_count))?
    };

    // The solver thread (this one) as asked, running on without what the OS refuses.
    let pinned = args.cpu.is_some_and(|cpu| {
        let what = format!("cannot pin the solver thread to CPU {cpu}");
        granted(cik_rt::pin_to_cpu(cpu), what, "running unpinned").is_some()
    });
    let fifo = args.rt_priority.is_some_and(|p| {
        let what = format!("SCHED_FIFO priority {p} refused");
        granted(cik_rt::set_fifo(p), what, "running SCHED_OTHER").is_some()
    });
    // Held (the file open) until the process ends.
    let cpu_latency = args.cpu_latency_us.0.and_then(|us| {
        let what = format!("CPU wake-up latency request of {us} us refused");
        let fallback = "idle cores may sleep, adding their wake-up to every event";
        granted(cik_rt::hold_cpu_latency(us), what, fallback)
    });
    let (escape, planner) =
        escape::EscapeLink::start(&solver, args.escape == Switch::On, stop.clone(), args.cpu)?;
    let mut daemon = daemon::Daemon::new(
        &robot,
        solver,
        ports,
        view_ports,
        results_rx,
        garbage_tx,
        period,
        pursuit_period,
        fifo,
        escape,
    )?;
    // Locked once everything the loop uses exists (see `cik_rt::lock_memory`).
    let locked = !args.no_mlock
        && granted(
            cik_rt::lock_memory(),
            "mlockall refused",
            "memory may be paged",
        )
        .is_some();
    // Installs iceoryx2's SIGINT/SIGTERM handlers (they are installed on the first wait).
    let _ = node.wait(Duration::ZERO);
    daemon.maybe_publish_status(true);
    println!(
        "cik-service: ready: robot {} ({} dof), instance {instance}, {}, wait {:?}, pinned {}, SCHED_FIFO {}, mlock {}, CPU latency {}, stale nodes cleaned {cleaned}",
        robot.config.name,
        robot.model.dof(),
        args.rate_hz.map_or(
            format!("on events, pursuing at up to {} Hz", args.max_rate_hz),
            |hz| format!("{hz} Hz")
        ),
        args.wait,
        pinned,
        fifo,
        locked,
        match (args.cpu_latency_us.0, &cpu_latency) {
            (Some(us), Some(_)) => format!("{us} us"),
            (Some(_), None) => "refused".to_string(),
            (None, _) => "off".to_string(),
        },
    );
    use std::io::Write;
    let _ = std::io::stdout().flush();

    // From here on every allocation of this (the solver) thread is counted and published.
    alloc_count::set_counting(true);
    let terminate = |node: &Node<ipc::Service>| {
        matches!(
            node.wait(Duration::ZERO),
            Err(NodeWaitFailure::TerminationRequest)
        )
    };
    match (args.rate_hz, args.wait) {
        (Some(hz), wait) => {
            // A grid anchored now: a cycle that overruns, or a stall of the whole process,
            // skips the slots that passed meanwhile (counted), and the next cycle starts on
            // the grid again, so the rate over any stretch stays the one asked for.
            let mut pacer = Pacer::starting_now(hz)?;
            loop {
                let tick = match wait {
                    WaitKind::BusyPoll => Some(pacer.spin()),
                    WaitKind::Event => pacer.sleep_or_signal(),
                };
                if terminate(&node) {
                    break;
                }
                // Cut short by a signal that asks for no termination: sleep on.
                let Some(tick) = tick else { continue };
                daemon.stats.record_tick(&tick);
                daemon.drain_wake();
                daemon.refresh_connections();
                daemon.cycle(true);
                daemon.maybe_publish_status(false);
                daemon.maybe_publish_view();
            }
        }
        (None, WaitKind::Event) => loop {
            // Idle: asleep on the wake event. Pursuing a held goal: asleep on the wake event
            // until the next pursuit step is due, whichever comes first.
            let woke = match daemon.pursuit_deadline_ns() {
                Some(deadline_ns) => {
                    daemon.wait_for_wake_until_ns(deadline_ns);
                    true
                }
                None => daemon.wait_for_wake(Duration::from_millis(20)),
            };
            if terminate(&node) || (!woke && terminate(&node)) {
                break;
            }
            daemon.refresh_connections();
            // Solve for the newest goal, a scene change or a due pursuit step; run again while
            // goals keep coming.
            while daemon.cycle(false) {}
            daemon.maybe_publish_status(false);
            daemon.maybe_publish_view();
        },
        (None, WaitKind::BusyPoll) => {
            // `node.wait` sleeps (even for zero time), which gives the core away whenever
            // another task is runnable: a spinning loop must not call it. Our own handler
            // turns SIGINT/SIGTERM into a flag read with one atomic load instead.
            cik_rt::on_interrupt();
            let mut spins = 0u32;
            while !cik_rt::interrupted() {
                if daemon.has_work() {
                    daemon.cycle(false);
                }
                spins = spins.wrapping_add(1);
                if spins.is_multiple_of(4096) {
                    // Takes in the shape worker's finished changes (and solves if one came).
                    daemon.cycle(false);
                    daemon.drain_wake();
                    daemon.refresh_connections();
                    daemon.maybe_publish_status(false);
                    daemon.maybe_publish_view();
                }
                std::hint::spin_loop();
            }
        }
    }
    alloc_count::set_counting(false);
    daemon.maybe_publish_status(true);
    stop.store(true, Ordering::Relaxed);
    let _ = worker.join();
    let _ = planner.join();
    println!(
        "cik-service: stopped after {} cycles",
        daemon.stats.wire.cycles
    );
    Ok(())
}
