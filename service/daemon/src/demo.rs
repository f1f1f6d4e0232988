//! `cik-service demo`: starts the service on a robot at 1 kHz in a child process, then drives
//! its end effector along a path while a sphere sweeps through it, printing a live line of
//! figures until Ctrl-C (or `--seconds`).

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use cik_client::{ChainTarget, Client, PoseMsg};
use cik_rt::{Pacer, interrupted, on_interrupt};

/// Arguments of the demo.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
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

/// Runs the demo.
pub fn run(args: &DemoArgs) -> anyhow::Result<()> {
    on_interrupt();
    let instance = format!("demo-{}", std::process::id());
    let exe = std::env::current_exe().context("locating cik-service")?;
    let mut child = Command::new(exe)
        .args([
            "--robot",
            &args.robot,
            "--instance",
            &instance,
            "--rate-hz",
            &args.rate_hz.to_string(),
            "--cpu",
            "1",
            "--rt-priority",
            "20",
        ])
        .stdout(Stdio::null())
        .spawn()
        .context("starting the service")?;
    let result = drive(args, &instance);
    cik_rt::terminate(&child);
    let deadline = Instant::now() + Duration::from_secs(2);
    while Instant::now() < deadline {
        if let Ok(Some(_)) = child.try_wait() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let _ = child.kill();
    let _ = child.wait();
    result
}

fn drive(args: &DemoArgs, instance: &str) -> anyhow::Result<()> {
    let started = Instant::now();
    let mut client = loop {
        match Client::connect(instance) {
            Ok(c) => break c,
            Err(_) if started.elapsed() < Duration::from_secs(20) && !interrupted() => {
                std::thread::sleep(Duration::from_millis(50));
            }
            Err(e) => bail!("the service did not come up: {e}"),
        }
    };
    let robot = client.robot_info().clone();
    println!(
        "cik-service demo: {} ({} joints) at {} Hz; the end effector follows a figure-eight while a sphere sweeps through its path. Ctrl-C stops.",
        robot.name,
        robot.dof(),
        args.rate_hz
    );
    // The sphere crosses the path in the base frame, near the start pose of the tip.
    let tip0 = start_tip(&args.robot)?;
    let seq = client.set_goal(ChainTarget::relative([0.0; 3], [0.0, 0.0, 0.0, 1.0]))?;
    let _ = client.wait_for_goal(seq, Duration::from_secs(1))?;
    client.add_sphere(1, 0.05, pose([tip0[0] + 0.1, tip0[1] - 0.3, tip0[2]]))?;
    let t0 = Instant::now();
    let mut last_print = Instant::now();
    let (mut err_sum, mut err_n, mut clearance) = (0.0, 0u64, f64::INFINITY);
    // One goal every 10 ms.
    let mut pacer = Pacer::starting_now(100.0)?;
    loop {
        if interrupted()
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
        client.set_goal(ChainTarget::relative(offset, q))?;
        // The sphere sweeps back and forth across the path every 6 s.
        let s = (std::f64::consts::TAU * t / 6.0).sin();
        client.move_obstacle(1, pose([tip0[0] + 0.1, tip0[1] + 0.2 + 0.35 * s, tip0[2]]))?;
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

/// Tip position of the robot's starting configuration (base frame), to place the sphere.
fn start_tip(robot: &str) -> anyhow::Result<[f64; 3]> {
    let robot = cik_engine::Robot::load(robot, &crate::robot_search_path())?;
    let mut kin = cik_engine::Kinematics::new(&robot.model);
    kin.update(&robot.model, &robot.config.start)?;
    Ok(kin
        .link_pose(robot.model.chains()[0].tip)
        .translation
        .to_array())
}
