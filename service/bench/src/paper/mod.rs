//! `cik-bench paper`: the paper's experiments (tasks, robots, conditions, baselines), their
//! JSON results under `--out`, and a report with tables and charts.

pub(crate) mod check;
mod mcc;
mod report;
mod run;
mod task;

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::Context;
use cik_engine::Robot;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;

use crate::solve::{SceneKind, SolveArgs};
use run::{Condition, RunResult};
use task::{Anchor, Task, TaskKind};

/// Arguments of `cik-bench paper`.
#[derive(Debug, clap::Args)]
pub struct PaperArgs {
    /// Folder for `results/<experiment>/*.json` and `REPORT.md`.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// One robot (ur5), one run per task and condition, short scalability runs: for CI.
    #[arg(long)]
    quick: bool,
    /// Robots (default: ur5, sawyer, jaco7, iiwa7, hubo8).
    #[arg(long, value_delimiter = ',')]
    robots: Vec<String>,
    /// Runs per task and condition, seeds 0..runs.
    #[arg(long, default_value_t = 10)]
    runs: u64,
    /// Replay a goal file in the reference format (repeatable), every robot and condition.
    #[arg(long)]
    animation: Vec<PathBuf>,
    /// Point cloud for the 100-bunny scalability scene (default: the reference bunny if
    /// present, else a synthetic 30,000-point cloud of the same size).
    #[arg(long)]
    cloud: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Run only these experiments (exp1, exp2, animation, exp4; default: all); the report
    /// shows what ran.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Experiment 1's tasks to run (around-table, square-tracing, isolated-rotations;
    /// default: all).
    #[arg(long, value_delimiter = ',')]
    tasks: Vec<String>,
    /// Conditions to run (CIK, CIK+E, RIK, CIK-3, CIK-A, MCC; default: all).
    #[arg(long, value_delimiter = ',')]
    conditions: Vec<String>,
}

impl PaperArgs {
    fn wants(&self, experiment: &str) -> bool {
        self.only.is_empty() || self.only.iter().any(|e| e == experiment)
    }

    fn wants_task(&self, kind: &TaskKind) -> bool {
        self.tasks.is_empty() || self.tasks.contains(&kind.name())
    }

    fn wants_condition(&self, condition: Condition) -> bool {
        self.conditions.is_empty()
            || self
                .conditions
                .iter()
                .any(|c| c.eq_ignore_ascii_case(condition.name()))
    }
}

const ROBOTS: [&str; 5] = ["ur5", "sawyer", "jaco7", "iiwa7", "hubo8"];
const REFERENCE_BUNNY: &str = "../shared/reference/collisionik/geometry_files/bunny";

/// A run to do.
#[derive(Debug, Clone)]
struct Job {
    robot: usize,
    kind: TaskKind,
    condition: Condition,
    seed: u64,
    keep_series: bool,
}

/// Runs `jobs` on `threads` workers with a progress bar; results in job order.
fn run_all(
    robots: &[Robot],
    anchors: &[Anchor],
    jobs: &[Job],
    threads: usize,
    label: &str,
) -> anyhow::Result<Vec<RunResult>> {
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>12} [{bar:40}] {pos}/{len} runs, {elapsed} ({eta} left)",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(label.to_string());
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<anyhow::Result<RunResult>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    let robot = &robots[job.robot];
                    let r = Task::build(&job.kind, &anchors[job.robot], job.seed)
                        .and_then(|t| run::run(robot, &t, job.condition, job.keep_series))
                        .with_context(|| {
                            format!(
                                "{} {} {} seed {}",
                                robot.config.name,
                                job.kind.name(),
                                job.condition.name(),
                                job.seed
                            )
                        });
                    results.lock().expect("no worker panicked")[i] = Some(r);
                    bar.inc(1);
                }
            });
        }
    });
    bar.finish();
    results
        .into_inner()
        .expect("no worker panicked")
        .into_iter()
        .map(|r| r.expect("every job ran"))
        .collect()
}

fn write_json(path: &Path, value: &serde_json::Value) -> anyhow::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(path, serde_json::to_string_pretty(value)?)
        .with_context(|| format!("writing {}", path.display()))
}

/// A synthetic bunny-sized cloud (30,000 points on a lumpy ellipsoid), for machines without
/// the reference files; written next to the results so the run can be repeated.
fn synthetic_cloud(path: &Path) -> anyhow::Result<()> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(30_000);
    let mut text = String::with_capacity(30_000 * 40);
    for _ in 0..30_000 {
        let (a, b): (f64, f64) = (
            rng.random_range(0.0..std::f64::consts::TAU),
            rng.random_range(-1.0..1.0),
        );
        let r = 1.0 + 0.15 * (3.0 * a).sin() * b;
        let s = (1.0 - b * b).sqrt();
        text.push_str(&format!(
            "{},{},{}\n",
            0.08 * r * s * a.cos(),
            0.06 * r * s * a.sin(),
            0.075 * r * b
        ));
    }
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

pub fn run(args: &PaperArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let names: Vec<String> = if args.quick {
        vec!["ur5".into()]
    } else if args.robots.is_empty() {
        ROBOTS.iter().map(|s| (*s).into()).collect()
    } else {
        args.robots.clone()
    };
    let runs = if args.quick { 1 } else { args.runs.max(1) };
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let robots: Vec<Robot> = names
        .iter()
        .map(|n| Robot::load(n, &crate::robot_search_path()).with_context(|| format!("robot {n}")))
        .collect::<anyhow::Result<_>>()?;
    // Where every task of a robot is placed: its start pose and arm, computed once.
    let anchors: Vec<Anchor> = robots
        .iter()
        .map(run::anchor)
        .collect::<anyhow::Result<_>>()?;

    // Experiment 1: three tasks, every condition.
    let mut jobs = Vec::new();
    for r in (0..robots.len()).filter(|_| args.wants("exp1")) {
        for kind in run::EXPERIMENT_1.iter().filter(|k| args.wants_task(k)) {
            for condition in Condition::ALL
                .into_iter()
                .filter(|&c| args.wants_condition(c))
            {
                for seed in 0..runs {
                    jobs.push(Job {
                        robot: r,
                        kind: kind.clone(),
                        condition,
                        seed,
                        keep_series: false,
                    });
                }
            }
        }
    }
    let exp1 = run_all(&robots, &anchors, &jobs, threads, "experiment 1")?;
    for (robot, anchor) in robots.iter().zip(&anchors).filter(|_| args.wants("exp1")) {
        for kind in run::EXPERIMENT_1.iter().filter(|k| args.wants_task(k)) {
            let runs: Vec<&RunResult> = exp1
                .iter()
                .filter(|r| r.robot == robot.config.name && r.task == kind.name())
                .collect();
            let clearance = run::start_clearance_m(robot, &Task::build(kind, anchor, 0)?)?;
            write_json(
                &args
                    .out
                    .join("exp1")
                    .join(format!("{}-{}.json", robot.config.name, kind.name())),
                &json!({"robot": robot.config.name, "task": kind.name(), "start_clearance_m": clearance, "runs": runs}),
            )?;
        }
    }

    // Experiment 2: the table through the path's centre, CIK against MCC.
    let exp2_conditions: Vec<Condition> = run::EXPERIMENT_2
        .into_iter()
        .filter(|&c| args.wants("exp2") && args.wants_condition(c))
        .collect();
    let jobs: Vec<Job> = (0..robots.len())
        .flat_map(|r| {
            exp2_conditions.iter().flat_map(move |&condition| {
                (0..runs).map(move |seed| Job {
                    robot: r,
                    kind: TaskKind::TableCentre,
                    condition,
                    seed,
                    keep_series: seed == 0,
                })
            })
        })
        .collect();
    let exp2 = run_all(&robots, &anchors, &jobs, threads, "experiment 2")?;
    for robot in robots.iter().filter(|_| args.wants("exp2")) {
        let runs: Vec<&RunResult> = exp2
            .iter()
            .filter(|r| r.robot == robot.config.name)
            .collect();
        write_json(
            &args
                .out
                .join("exp2")
                .join(format!("{}.json", robot.config.name)),
            &json!({"robot": robot.config.name, "task": TaskKind::TableCentre.name(), "runs": runs}),
        )?;
    }

    // Animation replays.
    let mut replays = Vec::new();
    for file in &args.animation {
        let kind = TaskKind::Animation(file.clone());
        let jobs: Vec<Job> = (0..robots.len())
            .flat_map(|r| {
                let kind = kind.clone();
                Condition::ALL.into_iter().map(move |condition| Job {
                    robot: r,
                    kind: kind.clone(),
                    condition,
                    seed: 0,
                    keep_series: false,
                })
            })
            .collect();
        let results = run_all(&robots, &anchors, &jobs, threads, "animation")?;
        write_json(
            &args
                .out
                .join("animation")
                .join(format!("{}.json", kind.name())),
            &json!({"file": file, "runs": results}),
        )?;
        replays.extend(results);
    }

    // Experiment 4: scalability (one thread, nothing else running).
    let instants = if args.quick { 400 } else { 2000 };
    let cloud = match &args.cloud {
        Some(c) => c.clone(),
        None if Path::new(REFERENCE_BUNNY).is_file() => PathBuf::from(REFERENCE_BUNNY),
        None => {
            let p = args.out.join("exp4").join("synthetic-cloud.xyz");
            std::fs::create_dir_all(args.out.join("exp4"))?;
            synthetic_cloud(&p)?;
            p
        }
    };
    let mut exp4 = Vec::new();
    for (robot, scene) in [
        ("ur5", SceneKind::Spheres4),
        ("sawyer", SceneKind::Spheres4),
        ("ur5", SceneKind::Bunnies100),
        ("sawyer", SceneKind::Bunnies100),
    ] {
        if (args.quick && robot != "ur5") || !args.wants("exp4") {
            continue;
        }
        let solve = SolveArgs::scalability(robot, scene, Some(cloud.clone()), instants);
        let mut value = crate::solve::measure(&solve)?;
        value["cloud"] = json!(cloud);
        write_json(
            &args.out.join("exp4").join(format!(
                "{robot}-{}.json",
                value["scene"].as_str().unwrap_or("scene")
            )),
            &value,
        )?;
        exp4.push(value);
    }

    let elapsed = started.elapsed().as_secs_f64();
    let report = report::Inputs {
        robots: &names,
        runs,
        quick: args.quick,
        exp1: &exp1,
        exp2: &exp2,
        replays: &replays,
        exp4: &exp4,
        elapsed_s: elapsed,
        threads,
    };
    report::write(&args.out, &report)?;
    eprintln!(
        "cik-bench paper: {} runs in {elapsed:.0} s; report {}",
        exp1.len() + exp2.len() + replays.len(),
        args.out.join("REPORT.md").display()
    );
    Ok(())
}
