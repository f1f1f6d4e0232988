//! `cik-bench escape`: the pick problems of `pick.rs` solved with and without the escape from
//! dead ends (the engine's `InlineEscape`, planning in no simulated time, so the motion is the
//! same on every machine), and with `--load`, the solve time beside a planning thread against
//! the solve time without one.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use anyhow::Context;
use cik_engine::glam::{DMat3, DQuat};
use cik_engine::{
    EeGoal, EscapeCounts, EscapeSettings, InlineEscape, Mode, Planner, PlanningWorld, Robot,
    Solver, SolverSettings,
};
use serde::Serialize;
use serde_json::json;

use crate::paper::check::{Checker, obstacle_shapes};
use crate::pick::{PickCell, PickProblem, Regenerated, generate};
use crate::stats::{Summary, cpu_model};

/// Time step of a run (s).
const DT_S: f64 = 0.01;
/// A pick is reached when the tip is this close to it (m, rad).
const REACHED_M: f64 = 0.01;
const REACHED_RAD: f64 = 0.05;

/// Arguments of `cik-bench escape`.
#[derive(Debug, clap::Args)]
pub struct EscapeArgs {
    /// Robots (ur5, sawyer).
    #[arg(long, value_delimiter = ',', default_value = "ur5")]
    robot: Vec<String>,
    /// Cells (default: shelf, box and cage).
    #[arg(long, value_enum, value_delimiter = ',')]
    cell: Vec<PickCell>,
    /// Problems per cell.
    #[arg(long, default_value_t = 20)]
    problems: u64,
    /// Seed of the problems (and of the planner).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How long the goal rests at the pick pose after its line (s).
    #[arg(long, default_value_t = 6.0)]
    hold_s: f64,
    /// The escape's `limit_hold_fraction` (0: dead ends held by a collision term only).
    #[arg(long, default_value_t = EscapeSettings::default().limit_hold_fraction)]
    limit_hold_fraction: f64,
    /// Instead of the cells: the solve time of a loop pinned to a core, in blocks of
    /// `--block-s` alternating between a planning thread computing plans beside it (off
    /// that core, as the service's `cik-escape` thread) and no planning; for this long (s).
    #[arg(long)]
    load_s: Option<f64>,
    /// Length of one block of `--load-s` (s; with `--service` at least 1, 4 lets an escape
    /// cycle finish in a block).
    #[arg(long, default_value_t = 1.0)]
    block_s: f64,
    /// With `--load-s`: through the real service instead of the engine's planner on a thread
    /// of the bench's own: `cik-service` at a fixed 1 kHz on the last core, its solve times
    /// read from its solutions, while its `cik-escape` thread plans a way out to the pick of
    /// the first `--cell`'s problem 0 (default shelf; blocks with the goal's escape on) and
    /// while no plan is computed (the same goal, escape off: the arm at the same dead end).
    #[arg(long, requires = "load_s")]
    service: bool,
    /// With `--service`: the cik-service binary (default: `$CIK_SERVICE_BIN`, else next to
    /// this one, else on PATH).
    #[arg(long, requires = "service")]
    service_bin: Option<std::path::PathBuf>,
    /// Print JSON (the only output format; accepted for symmetry with other commands).
    #[arg(long)]
    json: bool,
}

/// One run of one problem.
#[derive(Debug, Clone, Serialize)]
struct Outcome {
    reached: bool,
    final_pos_err_m: f64,
    final_rot_err_rad: f64,
    /// First time (s from the run's start) the tip was within the tolerance of the pick.
    reach_s: Option<f64>,
    /// Instants with a link in contact with the cell (exact geometry), and with itself.
    env_collisions: usize,
    self_collisions: usize,
    min_clearance_m: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    escape: Option<Counts>,
    /// Wall time (ms) of each solve that answered a plan request (the plan computed inline,
    /// a solve of some microseconds beside it): the planner's latency, which the service's
    /// arm spends at the dead end.
    #[serde(skip)]
    plan_ms: Vec<f64>,
}

/// The escape's counts, named as in the service's status.
#[derive(Debug, Clone, Copy, Default, Serialize)]
struct Counts {
    dead_ends: u64,
    planned: u64,
    succeeded: u64,
    failed: u64,
    replans: u64,
}

impl From<EscapeCounts> for Counts {
    fn from(c: EscapeCounts) -> Self {
        Self {
            dead_ends: c.dead_ends,
            planned: c.plans,
            succeeded: c.completed,
            failed: c.failures,
            replans: c.replans,
        }
    }
}

fn solver_for(robot: &Robot, problem: &PickProblem) -> anyhow::Result<Solver> {
    let mut settings = SolverSettings {
        dt_s: DT_S,
        mode: Mode::Cik,
        // No wall-clock cap: a run gives the same motion on any machine.
        max_time_s: None,
        ..SolverSettings::default()
    };
    settings.scene.capacity = 64;
    let mut solver = Solver::for_robot(robot, settings).context("solver")?;
    for o in &problem.obstacles {
        solver.scene_mut().add(o.clone())?;
    }
    Ok(solver)
}

/// Drives the goal along `problem`'s line and holds it at the pick, with the escape of
/// `escape`'s settings or without.
fn run_problem(
    robot: &Robot,
    problem: &PickProblem,
    escape: Option<EscapeSettings>,
    hold_s: f64,
) -> anyhow::Result<Outcome> {
    let mut solver = solver_for(robot, problem)?;
    let mut inline = escape
        .map(|settings| InlineEscape::new(&solver, settings, problem.seed))
        .transpose()?;
    let mut checker = Checker::new(&robot.model, solver.objective());
    let exact: Vec<_> = problem
        .obstacles
        .iter()
        .map(|o| (obstacle_shapes(&o.shape), o.pose))
        .collect();
    let instants = ((problem.move_s() + hold_s) / DT_S).ceil() as usize;
    let mut q = vec![0.0; robot.model.dof()];
    let mut goals = [EeGoal::HOLD_START];
    let mut out = Outcome {
        reached: false,
        final_pos_err_m: f64::NAN,
        final_rot_err_rad: f64::NAN,
        reach_s: None,
        env_collisions: 0,
        self_collisions: 0,
        min_clearance_m: f64::INFINITY,
        escape: None,
        plan_ms: Vec::new(),
    };
    for k in 1..=instants {
        let t_s = k as f64 * DT_S;
        let (p, r) = problem.goal_at(t_s);
        goals[0] = EeGoal::absolute(p, r);
        match inline.as_mut() {
            Some(e) => {
                let answered = |c: EscapeCounts| c.plans + c.failures;
                let before = answered(e.counts());
                let started = Instant::now();
                e.solve(&mut solver, &goals, &mut q)?;
                if answered(e.counts()) != before {
                    out.plan_ms.push(started.elapsed().as_secs_f64() * 1e3);
                }
            }
            None => {
                solver.solve(&goals, &mut q)?;
            }
        }
        checker.set(&robot.model, &q);
        let tip = checker.tip_pose();
        let pe = (tip.translation - problem.pick.0).length();
        let re = DQuat::from_mat3(&tip.rotation)
            .normalize()
            .angle_between(problem.pick.1);
        if out.reach_s.is_none() && pe < REACHED_M && re < REACHED_RAD {
            out.reach_s = Some(t_s);
        }
        (out.final_pos_err_m, out.final_rot_err_rad) = (pe, re);
        let (clear, hit) = checker.env(&exact);
        out.min_clearance_m = out.min_clearance_m.min(clear);
        out.env_collisions += usize::from(hit);
        out.self_collisions += usize::from(checker.self_collision().1);
    }
    out.reached = out.final_pos_err_m < REACHED_M && out.final_rot_err_rad < REACHED_RAD;
    out.escape = inline.map(|e| e.counts().into());
    Ok(out)
}

/// The figures of one condition over a cell's problems.
fn summary(outcomes: &[&Outcome]) -> serde_json::Value {
    let n = outcomes.len();
    let reached = outcomes.iter().filter(|o| o.reached).count();
    let mut reach_s: Vec<f64> = outcomes
        .iter()
        .filter(|o| o.reached)
        .filter_map(|o| o.reach_s)
        .collect();
    let mut escape = Counts::default();
    for c in outcomes.iter().filter_map(|o| o.escape) {
        escape.dead_ends += c.dead_ends;
        escape.planned += c.planned;
        escape.succeeded += c.succeeded;
        escape.failed += c.failed;
        escape.replans += c.replans;
    }
    let mut final_err: Vec<f64> = outcomes.iter().map(|o| o.final_pos_err_m).collect();
    let mut plan_ms: Vec<f64> = outcomes
        .iter()
        .flat_map(|o| o.plan_ms.iter().copied())
        .collect();
    json!({
        "problems": n,
        "reached": reached,
        "success_rate": reached as f64 / n.max(1) as f64,
        "env_collisions": outcomes.iter().map(|o| o.env_collisions).sum::<usize>(),
        "self_collisions": outcomes.iter().map(|o| o.self_collisions).sum::<usize>(),
        "runs_with_collisions": outcomes.iter().filter(|o| o.env_collisions + o.self_collisions > 0).count(),
        "min_clearance_m": outcomes.iter().map(|o| o.min_clearance_m).fold(f64::INFINITY, f64::min),
        "final_pos_err_m": Summary::of(&mut final_err),
        "reach_s": (!reach_s.is_empty()).then(|| Summary::of(&mut reach_s)),
        "escape": outcomes.iter().any(|o| o.escape.is_some()).then_some(escape),
        "plan_ms": (!plan_ms.is_empty()).then(|| Summary::of(&mut plan_ms)),
    })
}

fn problem_json(p: &PickProblem, plain: &Outcome, with: &Outcome) -> serde_json::Value {
    json!({
        "cell": p.cell.name(),
        "seed": p.seed,
        "start_m": p.start.0.to_array(),
        "pick_m": p.pick.0.to_array(),
        "pick_quat_xyzw": p.pick.1.to_array(),
        "pick_q_rad": p.pick_q,
        "line_m": (p.pick.0 - p.start.0).length(),
        "move_s": p.move_s(),
        "obstacles": p.obstacles.len(),
        "regenerated": p.regenerated,
        "cell_origin_m": p.frame.translation.to_array(),
        "cell_yaw_rad": p.frame.rotation.x_axis.y.atan2(p.frame.rotation.x_axis.x),
        "cell_bounds_m": [p.bounds_m.0.to_array(), p.bounds_m.1.to_array()],
        "pick_inside_cell": p.inside_cell(p.pick.0),
        "start_inside_cell": p.inside_cell(p.start.0),
        "CIK": plain,
        "CIK+E": with,
    })
}

fn run_cells(args: &EscapeArgs) -> anyhow::Result<serde_json::Value> {
    let cells = if args.cell.is_empty() {
        PickCell::ALL.to_vec()
    } else {
        args.cell.clone()
    };
    let mut robots = Vec::new();
    for name in &args.robot {
        let robot = Robot::load(name, &crate::robot_search_path())
            .with_context(|| format!("robot {name}"))?;
        let mut per_cell = Vec::new();
        for &cell in &cells {
            let mut problems = Vec::new();
            let mut runs = Vec::new();
            let mut regenerated = Regenerated::default();
            for i in 0..args.problems {
                let p = generate(&robot, cell, args.seed, i)?;
                regenerated.start_inside += p.regenerated.start_inside;
                regenerated.start_in_collision += p.regenerated.start_in_collision;
                regenerated.no_collision_free_ik += p.regenerated.no_collision_free_ik;
                let plain = run_problem(&robot, &p, None, args.hold_s)
                    .with_context(|| format!("{name} {} problem {i}", cell.name()))?;
                let settings = EscapeSettings {
                    limit_hold_fraction: args.limit_hold_fraction,
                    ..EscapeSettings::default()
                };
                let with = run_problem(&robot, &p, Some(settings), args.hold_s)
                    .with_context(|| format!("{name} {} problem {i} with escape", cell.name()))?;
                eprintln!(
                    "{name} {} {i}: CIK {} ({:.3} m), CIK+E {} ({:.3} m) {:?}",
                    cell.name(),
                    plain.reached,
                    plain.final_pos_err_m,
                    with.reached,
                    with.final_pos_err_m,
                    with.escape
                );
                problems.push(problem_json(&p, &plain, &with));
                runs.push((plain, with));
            }
            let plain: Vec<&Outcome> = runs.iter().map(|r| &r.0).collect();
            let with: Vec<&Outcome> = runs.iter().map(|r| &r.1).collect();
            per_cell.push(json!({
                "cell": cell.name(),
                "regenerated": regenerated,
                "CIK": summary(&plain),
                "CIK+E": summary(&with),
                "problems": problems,
            }));
        }
        robots.push(json!({"robot": name, "cells": per_cell}));
    }
    Ok(json!({
        "benchmark": "escape-cells",
        "cpu": cpu_model(),
        "seed": args.seed,
        "problems_per_cell": args.problems,
        "dt_s": DT_S,
        "hold_s": args.hold_s,
        "limit_hold_fraction": args.limit_hold_fraction,
        "reached_within_m": REACHED_M,
        "reached_within_rad": REACHED_RAD,
        "conditions": {
            "CIK": "the per-instant solver alone",
            "CIK+E": "with the engine's InlineEscape (plans answered at once, in no simulated time)",
        },
        "regenerated": "a candidate whose start touches the cell, whose start tip is inside it, or whose pick has no collision-free IK (the planner's own) is drawn again; counts per cell",
        "robots": robots,
    }))
}

/// The solver loop beside a planning thread: blocks of `block_s` alternate between planning
/// (the thread computes plans one after another) and idle (the thread sleeps); the loop is
/// pinned to the last core and paced at 1 kHz, the planner kept off that core.
fn run_load(args: &EscapeArgs, seconds: f64) -> anyhow::Result<serde_json::Value> {
    let name = args.robot.first().map_or("ur5", String::as_str);
    let robot = Robot::load(name, &crate::robot_search_path())?;
    let problem = generate(&robot, PickCell::Shelf, args.seed, 0)?;
    let mut solver = solver_for(&robot, &problem)?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let loop_cpu = cores - 1;
    let planning = Arc::new(AtomicBool::new(false));
    let stop = Arc::new(AtomicBool::new(false));
    let plans = Arc::new(AtomicU64::new(0));
    let settings = EscapeSettings::default();
    let mut planner = Planner::new(
        PlanningWorld::from_solver(&solver, 0.0),
        settings,
        args.seed,
    );
    let start = robot.config.start.clone();
    let goals = [(problem.pick.0, DMat3::from_quat(problem.pick.1))];
    let thread = {
        let (planning, stop, plans) = (planning.clone(), stop.clone(), plans.clone());
        std::thread::Builder::new()
            .name("cik-escape".into())
            .spawn(move || {
                if cores > 1 {
                    let _ = cik_rt::avoid_cpu(loop_cpu);
                }
                while !stop.load(Ordering::Relaxed) {
                    if planning.load(Ordering::Relaxed) {
                        let _ = planner.plan(&start, &goals);
                        plans.fetch_add(1, Ordering::Relaxed);
                    } else {
                        std::thread::sleep(Duration::from_millis(2));
                    }
                }
            })?
    };
    let pinned = cores > 1 && cik_rt::pin_to_cpu(loop_cpu).is_ok();
    let mut pacer = cik_rt::Pacer::starting_now(1000.0)?;
    let per_block = (args.block_s * 1000.0).round().max(1.0) as usize;
    let blocks = ((seconds / args.block_s).round() as usize).max(2);
    let (mut with, mut without) = (Vec::new(), Vec::new());
    let (mut block_p99_with, mut block_p99_without) = (Vec::new(), Vec::new());
    let mut q = vec![0.0; robot.model.dof()];
    let mut goal = [EeGoal::HOLD_START];
    let period_s = 2.0 * problem.move_s();
    let mut k = 0usize;
    for b in 0..blocks {
        let on = b % 2 == 0;
        planning.store(on, Ordering::Relaxed);
        let mut block = Vec::with_capacity(per_block);
        for _ in 0..per_block {
            pacer.sleep();
            // Back and forth along the pick line, the arm working against the shelf.
            let t = (k as f64 * DT_S) % period_s;
            let (p, r) = problem.goal_at(t.min(period_s - t));
            goal[0] = EeGoal::absolute(p, r);
            let t0 = cik_rt::monotonic_ns();
            solver.solve(&goal, &mut q)?;
            block.push((cik_rt::monotonic_ns() - t0) as f64 * 1e-3);
            k += 1;
        }
        let mut sorted = block.clone();
        let s = Summary::of(&mut sorted);
        if on {
            block_p99_with.push(s.p99);
            with.extend(block);
        } else {
            block_p99_without.push(s.p99);
            without.extend(block);
        }
    }
    stop.store(true, Ordering::Relaxed);
    planning.store(false, Ordering::Relaxed);
    let _ = thread.join();
    let (sw, so) = (Summary::of(&mut with), Summary::of(&mut without));
    let median = |v: &mut Vec<f64>| Summary::of(v).median;
    Ok(json!({
        "benchmark": "escape-load",
        "cpu": cpu_model(),
        "cores": cores,
        "robot": name,
        "loop_pinned_to_cpu": pinned.then_some(loop_cpu),
        "rate_hz": 1000.0,
        "block_s": args.block_s,
        "blocks": blocks,
        "plans_computed": plans.load(Ordering::Relaxed),
        "solve_us_planning": sw,
        "solve_us_idle": so,
        "p99_ratio": sw.p99 / so.p99,
        "block_p99_us_planning_median": median(&mut block_p99_with),
        "block_p99_us_idle_median": median(&mut block_p99_without),
        "note": "the planner is the engine's (the service's cik-escape thread runs the same), planning the shelf problem 0 over and over while its blocks last",
    }))
}

pub fn run(args: &EscapeArgs) -> anyhow::Result<()> {
    let value = match args.load_s {
        Some(seconds) if args.service => {
            crate::escape_service::run(&crate::escape_service::ServiceLoad {
                robot: args.robot.first().map_or("ur5", String::as_str),
                cell: args.cell.first().copied().unwrap_or(PickCell::Shelf),
                seed: args.seed,
                service_exe: args.service_bin.as_deref(),
                seconds,
                block_s: args.block_s,
            })?
        }
        Some(s) => run_load(args, s)?,
        None => run_cells(args)?,
    };
    println!("{}", serde_json::to_string_pretty(&value)?);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The JSON of one box problem carries every figure the benchmark reports, per cell and
    /// per problem, and neither condition touches the cell or itself.
    #[test]
    fn the_cells_json_reports_success_collisions_reach_time_and_escape_counts() {
        let args = EscapeArgs {
            robot: vec!["ur5".into()],
            cell: vec![PickCell::Box],
            problems: 1,
            seed: 3,
            hold_s: 2.0,
            limit_hold_fraction: EscapeSettings::default().limit_hold_fraction,
            load_s: None,
            block_s: 1.0,
            service: false,
            service_bin: None,
            json: true,
        };
        let v = run_cells(&args).unwrap();
        assert_eq!(v["problems_per_cell"], 1);
        let cell = &v["robots"][0]["cells"][0];
        assert_eq!(cell["cell"], "box");
        for key in ["start_inside", "start_in_collision", "no_collision_free_ik"] {
            assert!(cell["regenerated"][key].is_u64(), "regenerated.{key}");
        }
        for condition in ["CIK", "CIK+E"] {
            let s = &cell[condition];
            assert_eq!(s["problems"], 1);
            let rate = s["success_rate"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&rate));
            assert_eq!(s["env_collisions"], 0, "{condition} touched the box");
            assert_eq!(s["self_collisions"], 0, "{condition} touched itself");
            assert!(s["min_clearance_m"].as_f64().unwrap() > 0.0);
            assert!(s["final_pos_err_m"]["median"].is_f64());
            assert!(s["reach_s"].is_null() || s["reach_s"]["median"].is_f64());
        }
        assert!(cell["CIK"]["escape"].is_null() && cell["CIK"]["plan_ms"].is_null());
        for key in ["dead_ends", "planned", "succeeded", "failed", "replans"] {
            assert!(cell["CIK+E"]["escape"][key].is_u64(), "escape.{key}");
        }
        // A plan answered (or failed) means planning times: positive, the p99 below the max.
        let answered = cell["CIK+E"]["escape"]["planned"].as_u64().unwrap()
            + cell["CIK+E"]["escape"]["failed"].as_u64().unwrap();
        if answered > 0 {
            let plan = &cell["CIK+E"]["plan_ms"];
            let max = plan["max"].as_f64().unwrap();
            assert!(plan["median"].as_f64().unwrap() > 0.0 && max >= plan["p99"].as_f64().unwrap());
        }
        let p = &cell["problems"][0];
        for key in [
            "pick_m",
            "pick_quat_xyzw",
            "pick_q_rad",
            "move_s",
            "CIK",
            "CIK+E",
        ] {
            assert!(!p[key].is_null(), "problems[0].{key}");
        }
        assert!(p["CIK+E"]["reached"].is_boolean());
        assert_eq!(p["pick_inside_cell"], true);
        assert_eq!(p["start_inside_cell"], false);
    }

    /// The ur5's box problem 13 of seed 2: the way out swings the tool flange past the
    /// forearm, its path 0.4 mm from contact. With the sub-goal paced only by its look-ahead,
    /// the solver ran some joints at their velocity limit, bent the others off the path toward the sub-goal's tip pose and touched itself
    /// for 11 instants in `cik-bench escape --seed 2` (the URDF's cylinders by parry; 2 in
    /// this shorter run), before the fix.
    #[test]
    fn an_escape_past_the_arm_s_own_links_does_not_touch_them() {
        let robot = Robot::load("ur5", &crate::robot_search_path()).unwrap();
        let problem = generate(&robot, PickCell::Box, 2, 13).unwrap();
        // Time enough for the plan in a debug build on a loaded host: the planner's wall-clock
        // bound would otherwise decide whether there is an escape to test.
        let settings = EscapeSettings {
            max_plan_time_s: 120.0,
            ..EscapeSettings::default()
        };
        let out = run_problem(&robot, &problem, Some(settings), 2.0).unwrap();
        let escape = out.escape.unwrap();
        assert!(escape.planned >= 1, "the escape planned: {escape:?}");
        assert_eq!(out.self_collisions, 0, "instants touching itself");
        assert_eq!(out.env_collisions, 0, "instants touching the box");
    }
}
