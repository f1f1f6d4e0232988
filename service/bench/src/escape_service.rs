//! `cik-bench escape --service`: the solve time of the real service's loop while its
//! `cik-escape` thread computes a plan, against the same loop at the same dead end while no
//! plan is computed (the goal's escape switched off), read from the solutions the service
//! publishes. The dead end is a pick problem of `pick.rs` (a cell sent as boxes and
//! cylinders through the client, the goal held at the pick pose).

use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use cik_client::{ChainTarget, Client, GoalOptions, ServiceProcess, Solution, SolutionFlags};
use cik_engine::glam::DQuat;
use cik_engine::{ObstacleShape, Robot};
use serde_json::json;

use crate::pick::{PickCell, generate};
use crate::stats::{Summary, cpu_model};

/// The rate the service solves at (Hz): a fixed-rate loop, so both conditions solve alike.
const RATE_HZ: f64 = 1000.0;

/// Solutions this soon after a goal are left out of the comparison: the arm still moving to
/// its dead end from the start (s).
const SETTLE_S: f64 = 0.5;

/// Longest an escape cycle may take before the next one starts anyway (s).
const CYCLE_LIMIT_S: f64 = 20.0;

/// Which of the two conditions a block runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Block {
    /// The goal with the escape on: the arm reaches its dead end, the service plans; once
    /// the plan is answered the arm is set back at that dead end and the same goal sent
    /// again.
    Escape,
    /// The same goal with the escape off: the arm stays at its dead end.
    Held,
}

/// Counts of what the recorder read.
#[derive(Debug, Default)]
struct Reading {
    solutions: u64,
    missed_cycles: u64,
    last_cycle: Option<u64>,
}

impl Reading {
    fn count(&mut self, s: &Solution) {
        self.solutions += 1;
        if let Some(last) = self.last_cycle {
            self.missed_cycles += s.cycle.saturating_sub(last + 1);
        }
        self.last_cycle = Some(s.cycle);
    }
}

/// Sets the arm at `q` and then sends `goal` with the escape `on`; returns when the goal was
/// sent.
fn restart(c: &mut Client, q: &[f64], goal: ChainTarget, on: bool) -> anyhow::Result<Instant> {
    c.set_configuration(q)
        .context("setting the configuration")?;
    c.set_goals(&[goal], GoalOptions::default().with_escape(on))
        .context("sending the goal")?;
    Ok(Instant::now())
}

/// The engine's pose as the client sends it.
fn pose_msg(p: &cik_engine::Pose) -> cik_client::PoseMsg {
    let q = DQuat::from_mat3(&p.rotation).normalize();
    cik_client::PoseMsg {
        position_m: p.translation.to_array(),
        quaternion_xyzw: q.to_array(),
    }
}

/// Sends the problem's cell to the service and waits until it is applied.
fn send_cell(c: &mut Client, obstacles: &[cik_engine::Obstacle]) -> anyhow::Result<()> {
    for (id, o) in (1u32..).zip(obstacles) {
        let pose = pose_msg(&o.pose);
        match &o.shape {
            ObstacleShape::Box { half_extents_m } => {
                c.add_box(id, half_extents_m.to_array(), pose)?;
            }
            ObstacleShape::Cylinder {
                half_height_m,
                radius_m,
            } => {
                c.add_cylinder(id, *half_height_m, *radius_m, pose)?;
            }
            other => bail!("a pick cell of boxes and cylinders only, found {other:?}"),
        }
    }
    let deadline = Instant::now() + Duration::from_secs(20);
    let want = obstacles.len() as u64;
    while c.stats().is_none_or(|s| s.stats.shapes_applied < want) {
        if Instant::now() > deadline {
            bail!("the service did not apply the cell's {want} obstacles within 20 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(())
}

/// The service's arguments and how it is run.
#[derive(Debug)]
pub struct ServiceLoad<'a> {
    pub robot: &'a str,
    pub cell: PickCell,
    pub seed: u64,
    pub service_exe: Option<&'a std::path::Path>,
    pub seconds: f64,
    pub block_s: f64,
}

/// Runs the blocks for `seconds` and compares the solve times.
pub fn run(load: &ServiceLoad<'_>) -> anyhow::Result<serde_json::Value> {
    let (robot, block_s, seconds) = (load.robot, load.block_s, load.seconds);
    if !(block_s.is_finite() && block_s >= 1.0) {
        bail!("--block-s must be at least 1 s with --service, got {block_s}");
    }
    let model = Robot::load(robot, &crate::robot_search_path())?;
    let problem = generate(&model, load.cell, load.seed, 0)?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let loop_cpu = cores - 1;
    let cpu = loop_cpu.to_string();
    let rate = RATE_HZ.to_string();
    let mut args = vec!["--robot", robot, "--rate-hz", &rate];
    if cores > 1 {
        // The loop on the last core at SCHED_FIFO, as a deployment runs it; the service keeps
        // its escape thread off that core.
        args.extend(["--cpu", &cpu, "--rt-priority", "20"]);
    }
    let mut builder = ServiceProcess::builder().args(&args);
    if let Some(exe) = load.service_exe {
        builder = builder.exe(exe);
    }
    let service = builder.start()?;
    let mut c = service.connect()?;
    if cores > 1 {
        let _ = cik_rt::pin_to_cpu(0);
    }
    let start = c.robot_info().start.clone();
    send_cell(&mut c, &problem.obstacles)?;
    let goal = ChainTarget::absolute(problem.pick.0.to_array(), problem.pick.1.to_array());

    let blocks = ((seconds / block_s).round() as usize).max(2);
    let (mut planning, mut held) = (Vec::new(), Vec::new());
    let mut plan_ms = Vec::new();
    let mut reading = Reading::default();
    let mut cycles = 0u64;
    // Where the arm stopped when the first plan was asked for: every later cycle (and every
    // held block) starts there, so a cycle is the detector's window and a plan.
    let mut dead_end: Option<Vec<f64>> = None;
    for b in 0..blocks {
        let kind = if b % 2 == 0 {
            Block::Escape
        } else {
            Block::Held
        };
        let on = kind == Block::Escape;
        let block_end = Instant::now() + Duration::from_secs_f64(block_s);
        let mut sent = restart(&mut c, dead_end.as_deref().unwrap_or(&start), goal, on)?;
        cycles += u64::from(on);
        // The publish times of this cycle's first and last solution flagged planning.
        let mut plan_span: Option<(u64, u64)> = None;
        let mut block = Vec::new();
        while Instant::now() < block_end {
            std::thread::sleep(Duration::from_millis(2));
            let settled = sent.elapsed().as_secs_f64() >= SETTLE_S;
            let mut answered = false;
            c.drain_solutions(|s| {
                reading.count(s);
                let flagged = s.flags.contains(SolutionFlags::ESCAPE_PLANNING);
                let solve_us = s.solve_time_ns as f64 * 1e-3;
                match kind {
                    Block::Escape if flagged => {
                        block.push(solve_us);
                        if dead_end.is_none() {
                            dead_end = Some(s.q().to_vec());
                        }
                        let first = plan_span.map_or(s.published_ns, |(f, _)| f);
                        plan_span = Some((first, s.published_ns));
                    }
                    Block::Escape => answered |= plan_span.is_some(),
                    Block::Held if settled => block.push(solve_us),
                    Block::Held => {}
                }
            });
            // A plan was answered (or none came): the arm back at the dead end for the next.
            let timed_out = sent.elapsed().as_secs_f64() > CYCLE_LIMIT_S;
            if on && (answered || timed_out) {
                if let Some((first, last)) = plan_span.take() {
                    plan_ms.push((last - first) as f64 * 1e-6 + 1e3 / RATE_HZ);
                }
                if Instant::now() + Duration::from_secs_f64(SETTLE_S) >= block_end {
                    break;
                }
                sent = restart(&mut c, dead_end.as_deref().unwrap_or(&start), goal, on)?;
                cycles += 1;
            }
        }
        match kind {
            Block::Escape => planning.extend(block),
            Block::Held => held.extend(block),
        }
    }
    std::thread::sleep(Duration::from_millis(1100));
    let status = c.stats().context("no status from the service")?.stats;
    drop(c);
    drop(service);
    if planning.is_empty() {
        bail!("no solution was published while a plan was computed: the scene is no dead end");
    }
    let (sp, sh) = (Summary::of(&mut planning), Summary::of(&mut held));
    Ok(json!({
        "benchmark": "escape-load-service",
        "cpu": cpu_model(),
        "cores": cores,
        "robot": robot,
        "cell": format!("{:?}", load.cell).to_lowercase(),
        "seed": load.seed,
        "service_loop_cpu": (cores > 1).then_some(loop_cpu),
        "rate_hz": RATE_HZ,
        "block_s": block_s,
        "blocks": blocks,
        "escape_cycles": cycles,
        "plan_ms": Summary::of(&mut plan_ms),
        "plans_computed": status.escape_planned,
        "plans_failed": status.escape_failed,
        "solutions_read": reading.solutions,
        "cycles_missed_by_the_reader": reading.missed_cycles,
        "solves_planning": planning.len(),
        "solves_held": held.len(),
        "solve_us_planning": sp,
        "solve_us_held": sh,
        "p99_ratio": sp.p99 / sh.p99,
        "service_overruns": status.overruns,
        "note": "the real cik-service at a fixed 1 kHz: `planning` are the solutions it flagged ESCAPE_PLANNING (its cik-escape thread computing a way out to the pick pose of the cell's problem 0), `held` those of the same goal with the escape switched off, the arm set at the same dead end (where the first plan was asked for; every escape cycle starts there too), from 0.5 s after the goal on; the solve time is the service's own (solve_time_ns)",
    }))
}
