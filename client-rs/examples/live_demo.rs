//! The live demo: starts the real service on a robot at 1 kHz (through `ServiceProcess`),
//! then drives its end effector along a figure-eight while a sphere sweeps through the path,
//! printing a live line of figures until Ctrl-C (or `--seconds`).
//!
//! `cargo run --release -p cik-client --example live_demo [-- --seconds 10]`: run by cargo
//! and without `$CIK_SERVICE_BIN`, it first builds `cik-service` (release) beside itself, so
//! that this one command works on a fresh clone and always runs a current service.

use std::cell::Cell;
use std::error::Error;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Pacer, PoseMsg, SERVICE_BIN_ENV, ServiceProcess};
use clap::Parser;
use iceoryx2::node::NodeWaitFailure;
use iceoryx2::prelude::*;

/// Live demo: the service on a robot at 1 kHz and a client driving it past a moving sphere,
/// with a line of figures until Ctrl-C.
#[derive(Debug, Parser)]
#[command(name = "live_demo")]
struct Args {
    /// Robot to drive.
    #[arg(long, default_value = "ur5")]
    robot: String,
    /// Stop after this many seconds (default: run until Ctrl-C).
    #[arg(long)]
    seconds: Option<f64>,
    /// Solver rate of the service (Hz).
    #[arg(long, default_value_t = 1000.0)]
    rate_hz: f64,
}

fn pose(p: [f64; 3]) -> PoseMsg {
    PoseMsg {
        position_m: p,
        quaternion_xyzw: [0.0, 0.0, 0.0, 1.0],
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let args = Args::parse();
    let mut service = ServiceProcess::builder().args([
        "--robot",
        &args.robot,
        "--rate-hz",
        &args.rate_hz.to_string(),
        "--cpu",
        "1",
        "--rt-priority",
        "20",
    ]);
    if let Some(exe) = build_service()? {
        service = service.exe(exe);
    }
    let service = service.start()?;
    drive(&args, &service, &Interrupt::install()?)
}

/// Ctrl-C or SIGTERM, as iceoryx2's handlers (installed on a node's first wait) report it;
/// latched, since iceoryx2 reports each signal once. The service, in the same process group,
/// gets the Ctrl-C too and stops by itself.
struct Interrupt {
    node: Node<ipc::Service>,
    seen: Cell<bool>,
}

impl Interrupt {
    fn install() -> Result<Self, Box<dyn Error>> {
        let interrupt = Self {
            node: NodeBuilder::new().create::<ipc::Service>()?,
            seen: Cell::new(false),
        };
        interrupt.requested();
        Ok(interrupt)
    }

    fn requested(&self) -> bool {
        if matches!(
            self.node.wait(Duration::ZERO),
            Err(NodeWaitFailure::TerminationRequest)
        ) {
            self.seen.set(true);
        }
        self.seen.get()
    }
}

/// Run by cargo (`$CARGO` set) and without `$CIK_SERVICE_BIN`: builds `cik-service` (release,
/// quietly) into the target folder of this example and returns its path.
fn build_service() -> Result<Option<PathBuf>, Box<dyn Error>> {
    let Some(cargo) = std::env::var_os("CARGO") else {
        return Ok(None);
    };
    if std::env::var_os(SERVICE_BIN_ENV).is_some_and(|v| !v.is_empty()) {
        return Ok(None);
    }
    // This example is <target>/<profile>/examples/live_demo.
    let exe = std::env::current_exe()?;
    let target = exe
        .ancestors()
        .nth(3)
        .ok_or("cannot tell the target folder of this example")?;
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml");
    eprintln!("live demo: building cik-service (release) if it is not current");
    let status = Command::new(cargo)
        .args(["build", "--release", "--quiet", "-p", "cik-service"])
        .arg("--manifest-path")
        .arg(&manifest)
        .arg("--target-dir")
        .arg(target)
        .status()?;
    if !status.success() {
        return Err(format!("`cargo build --release -p cik-service` failed ({status})").into());
    }
    Ok(Some(target.join("release").join("cik-service")))
}

fn drive(
    args: &Args,
    service: &ServiceProcess,
    interrupt: &Interrupt,
) -> Result<(), Box<dyn Error>> {
    let mut client = service.connect()?;
    let robot = client.robot_info().clone();
    println!(
        "cik-service demo: {} ({} joints) at {} Hz; the end effector follows a figure-eight while a sphere sweeps through its path. Ctrl-C stops.",
        robot.name,
        robot.dof(),
        args.rate_hz
    );
    println!(
        "Watch it in a browser: `pip install ./client-py[view]` once, then `cik-view --instance {}` and open http://127.0.0.1:8080/ (the README's \"Live view\").",
        service.instance()
    );
    // The sphere crosses the path in the base frame, near the start pose of the tip.
    let tip0 = robot.start_tip_poses[0].position_m;
    let seq = client.set_goal(ChainTarget::relative([0.0; 3], [0.0, 0.0, 0.0, 1.0]))?;
    let _ = client.wait_for_goal(seq, Duration::from_secs(1))?;
    client.add_sphere(1, 0.05, pose([tip0[0] + 0.1, tip0[1] - 0.3, tip0[2]]))?;
    let t0 = Instant::now();
    let mut last_print = Instant::now();
    let (mut err_sum, mut err_n, mut clearance) = (0.0, 0u64, f64::INFINITY);
    // Goals at 100 Hz on a grid of CLOCK_MONOTONIC; a missed slot is skipped, not caught up.
    let mut pacer = Pacer::starting_now(100.0)?;
    loop {
        if interrupt.requested()
            || args
                .seconds
                .is_some_and(|s| t0.elapsed().as_secs_f64() >= s)
        {
            break;
        }
        let t = t0.elapsed().as_secs_f64();
        let w = std::f64::consts::TAU / 8.0;
        let offset = [
            0.10 * (w * t).sin(),
            0.20 * (1.0 - (w * t).cos()),
            0.10 * (2.0 * w * t).sin(),
        ];
        let yaw = 0.3 * (w * t).sin();
        let q = [0.0, 0.0, (yaw / 2.0).sin(), (yaw / 2.0).cos()];
        // The sphere sweeps back and forth across the path every 6 s.
        let s = (std::f64::consts::TAU * t / 6.0).sin();
        let sphere = pose([tip0[0] + 0.1, tip0[1] + 0.2 + 0.35 * s, tip0[2]]);
        let sent = client
            .set_goal(ChainTarget::relative(offset, q))
            .map_err(Box::<dyn Error>::from)
            .and_then(|_| Ok(client.move_obstacle(1, sphere)?));
        if let Err(e) = sent {
            // After a Ctrl-C the service may be gone before this loop has seen the signal.
            if interrupt.requested() {
                break;
            }
            return Err(e);
        }
        if let Some(sol) = client.latest_solution() {
            err_sum += sol.position_error_m;
            err_n += 1;
            clearance = clearance.min(sol.min_distance_m);
        }
        if last_print.elapsed() >= Duration::from_millis(500) {
            if let Some(st) = client.stats() {
                let s = st.stats;
                print!(
                    "\r{:6.1} s | rate {:7.1} Hz | solve p50 {:5.1} us p99 {:6.1} us | min clearance {:6.3} m | mean position error {:5.2} mm | goals {} answered {} superseded {}   ",
                    t,
                    s.rate_hz,
                    s.solve_ns[0] as f64 / 1e3,
                    s.solve_ns[2] as f64 / 1e3,
                    clearance,
                    1e3 * err_sum / err_n.max(1) as f64,
                    s.goals_received,
                    s.goals_answered,
                    s.goals_superseded,
                );
                let _ = std::io::stdout().flush();
            }
            last_print = Instant::now();
            err_sum = 0.0;
            err_n = 0;
            clearance = f64::INFINITY;
        }
        pacer.sleep();
    }
    println!();
    Ok(())
}
