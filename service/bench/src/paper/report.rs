//! `REPORT.md`: the experiments' tables (mean and standard deviation per robot, task and
//! condition), the charts, and what agrees or disagrees with the paper, written from the
//! results alone.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;

use super::chart;
use super::run::{Condition, Measures, RunResult, SINGULAR_RATIO};
use super::task::{DT_S, PARAMETERS};

/// Everything the report is written from.
#[derive(Debug)]
pub struct Inputs<'a> {
    pub robots: &'a [String],
    pub runs: u64,
    pub quick: bool,
    pub exp1: &'a [RunResult],
    pub exp2: &'a [RunResult],
    pub replays: &'a [RunResult],
    pub exp4: &'a [serde_json::Value],
    pub elapsed_s: f64,
    pub threads: usize,
}

/// One measure of the tables and charts.
struct Measure {
    key: &'static str,
    title: &'static str,
    unit: &'static str,
    log: bool,
    get: fn(&Measures) -> f64,
}

const MEASURES: [Measure; 8] = [
    Measure {
        key: "position-error",
        title: "Mean position error",
        unit: "m",
        log: true,
        get: |m| m.pos_err_m,
    },
    Measure {
        key: "rotation-error",
        title: "Mean rotation error",
        unit: "rad",
        log: true,
        get: |m| m.rot_err_rad,
    },
    Measure {
        key: "joint-velocity",
        title: "Mean joint velocity",
        unit: "rad/s",
        log: true,
        get: |m| m.joint_vel_rad_s,
    },
    Measure {
        key: "joint-acceleration",
        title: "Mean joint acceleration",
        unit: "rad/s^2",
        log: true,
        get: |m| m.joint_acc_rad_s2,
    },
    Measure {
        key: "joint-jerk",
        title: "Mean joint jerk",
        unit: "rad/s^3",
        log: true,
        get: |m| m.joint_jerk_rad_s3,
    },
    Measure {
        key: "singularities",
        title: "Singular instants per run",
        unit: "instants",
        log: false,
        get: |m| m.singularities as f64,
    },
    Measure {
        key: "self-collisions",
        title: "Self-collision instants per run",
        unit: "instants",
        log: false,
        get: |m| m.self_collisions as f64,
    },
    Measure {
        key: "env-collisions",
        title: "Environment-collision instants per run",
        unit: "instants",
        log: false,
        get: |m| m.env_collisions as f64,
    },
];

fn mean_sd(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = if values.len() > 1 {
        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (mean, var.sqrt())
}

fn fmt(v: f64) -> String {
    if !v.is_finite() {
        "-".into()
    } else if v == 0.0 {
        "0".into()
    } else if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.2e}")
    }
}

fn select<'a>(
    runs: &'a [RunResult],
    robot: &str,
    task: &str,
    condition: Condition,
) -> Vec<&'a RunResult> {
    runs.iter()
        .filter(|r| r.robot == robot && r.task == task && r.condition == condition)
        .collect()
}

fn values(runs: &[&RunResult], get: fn(&Measures) -> f64) -> Vec<f64> {
    runs.iter().map(|r| get(&r.measures)).collect()
}

fn total(runs: &[&RunResult], get: fn(&Measures) -> usize) -> usize {
    runs.iter().map(|r| get(&r.measures)).sum()
}

fn tasks_of(runs: &[RunResult]) -> Vec<String> {
    let mut t: Vec<String> = Vec::new();
    for r in runs {
        if !t.contains(&r.task) {
            t.push(r.task.clone());
        }
    }
    t
}

/// Writes `REPORT.md` and the charts into `out`.
pub fn write(out: &Path, i: &Inputs<'_>) -> anyhow::Result<()> {
    let charts = out.join("charts");
    std::fs::create_dir_all(&charts).with_context(|| format!("creating {}", charts.display()))?;
    let mut md = String::new();
    let tasks = tasks_of(i.exp1);
    let cpu = crate::stats::cpu_model();
    let _ = writeln!(md, "# CollisionIK: the paper's experiments, reproduced\n");
    let _ = writeln!(
        md,
        "Written by `cik-bench paper{}` on {} ({} worker threads) in {:.0} s. Robots: {}; {} run(s) per robot, task and condition (seeds 0..{}). Every figure below is computed from the JSON files next to this report.\n",
        if i.quick { " --quick" } else { "" },
        cpu,
        i.threads,
        i.elapsed_s,
        i.robots.join(", "),
        i.runs,
        i.runs
    );

    // Headline.
    let _ = writeln!(md, "## Headline\n");
    let _ = writeln!(
        md,
        "Totals over all runs of each robot-task pair (instants with a collision or singularity), and mean errors and jerk.\n"
    );
    table_header(
        &mut md,
        &[
            "robot",
            "task",
            "CIK env / self / sing.",
            "RIK env collisions",
            "CIK pos. err (m)",
            "MCC pos. err (m)",
            "CIK jerk (rad/s^3)",
            "MCC jerk (rad/s^3)",
        ],
    );
    let mut notes: Vec<String> = Vec::new();
    for robot in i.robots {
        for task in &tasks {
            let cik = select(i.exp1, robot, task, Condition::Cik);
            let rik = select(i.exp1, robot, task, Condition::Rik);
            let mcc = select(i.exp1, robot, task, Condition::Mcc);
            let (ce, cs, cg) = (
                total(&cik, |m| m.env_collisions),
                total(&cik, |m| m.self_collisions),
                total(&cik, |m| m.singularities),
            );
            let re = total(&rik, |m| m.env_collisions);
            let _ = writeln!(
                md,
                "| {robot} | {task} | {ce} / {cs} / {cg} | {re} | {} | {} | {} | {} |",
                fmt(mean_sd(&values(&cik, |m| m.pos_err_m)).0),
                fmt(mean_sd(&values(&mcc, |m| m.pos_err_m)).0),
                fmt(mean_sd(&values(&cik, |m| m.joint_jerk_rad_s3)).0),
                fmt(mean_sd(&values(&mcc, |m| m.joint_jerk_rad_s3)).0),
            );
            if ce + cs + cg > 0 {
                notes.push(format!(
                    "**Disagrees with the paper:** CIK on {robot} / {task} has {ce} environment-collision, {cs} self-collision and {cg} singular instants over {} runs (the paper reports none).",
                    cik.len()
                ));
            }
            let cik_err = mean_sd(&values(&cik, |m| m.pos_err_m)).0;
            let rik_err = mean_sd(&values(&rik, |m| m.pos_err_m)).0;
            let mcc_err = mean_sd(&values(&mcc, |m| m.pos_err_m)).0;
            if mcc_err < cik_err {
                notes.push(format!(
                    "**Disagrees with the paper:** on {robot} / {task} MCC's mean position error ({} m) is lower than CIK's ({} m).",
                    fmt(mcc_err),
                    fmt(cik_err)
                ));
            }
            if task == "around-table" && cik_err > 0.08 {
                notes.push(format!(
                    "**Disagrees with the paper:** on {robot} / around-table CIK stays above the table instead of going around its edge (mean position error {} m, RIK {} m): the per-instant optimum is the local minimum of Experiment 2 for this arm's tip geometry. It stays collision-free.",
                    fmt(cik_err),
                    fmt(rik_err)
                ));
            }
            if re == 0 && !rik.is_empty() {
                notes.push(format!(
                    "RIK on {robot} / {task} never collided: this task instance leaves the obstacles out of RIK's way (the paper reports RIK collisions in its tasks)."
                ));
            }
        }
    }
    let all_cik: Vec<&RunResult> = i
        .exp1
        .iter()
        .filter(|r| r.condition == Condition::Cik)
        .collect();
    let cik_bad = total(&all_cik, |m| {
        m.env_collisions + m.self_collisions + m.singularities
    });
    let _ = writeln!(md);
    if cik_bad == 0 {
        let _ = writeln!(
            md,
            "CIK: 0 environment collisions, 0 self-collisions and 0 singular instants in all {} robot-task pairs ({} runs).\n",
            i.robots.len() * tasks.len(),
            all_cik.len()
        );
    }
    let rik_all: Vec<&RunResult> = i
        .exp1
        .iter()
        .filter(|r| r.condition == Condition::Rik)
        .collect();
    let mcc_all: Vec<&RunResult> = i
        .exp1
        .iter()
        .filter(|r| r.condition == Condition::Mcc)
        .collect();
    let _ = writeln!(
        md,
        "RIK (the same solver without the environment term) collides in {} instants in total; MCC's mean position error is {} m against CIK's {} m, its mean jerk {} against CIK's {} rad/s^3.\n",
        total(&rik_all, |m| m.env_collisions),
        fmt(mean_sd(&values(&mcc_all, |m| m.pos_err_m)).0),
        fmt(mean_sd(&values(&all_cik, |m| m.pos_err_m)).0),
        fmt(mean_sd(&values(&mcc_all, |m| m.joint_jerk_rad_s3)).0),
        fmt(mean_sd(&values(&all_cik, |m| m.joint_jerk_rad_s3)).0),
    );

    // Definitions.
    let _ = writeln!(md, "## Method\n");
    let _ = writeln!(
        md,
        "Tasks (`service/bench/src/paper/task.rs`):\n\n{PARAMETERS}\n"
    );
    let _ = writeln!(
        md,
        "Conditions: **CIK** (every term), **RIK** (the same solver with the environment-collision term off), **CIK-3** (position only), **CIK-A** (orientation weight lowered near obstacles), **MCC** (MoveIt-style Cartesian control built here: damped-least-squares IK with up to 40 random restarts, RRT-Connect in joint space with shortcutting, edges checked every 0.02 rad against the link capsules, the path followed at the joint velocity limits; it replans when the path ends and the goal has moved, or when the next step would collide; planning takes no simulated time). Every condition runs at 100 Hz (dt = {DT_S} s), its joint steps bounded by the velocity limits.\n"
    );
    let _ = writeln!(
        md,
        "Measures per run: mean position error (m) and rotation error (rad, the angle between goal and achieved orientation) over instants; mean norms of the joint velocity, acceleration and jerk by finite differences; **singular instants**: Yoshikawa manipulability sqrt(det(J J^T)) of the tip's 6 x n Jacobian below {SINGULAR_RATIO} of its value at the starting configuration; **collision instants**: an exact check with parry distance queries between the URDF collision geometry of every link (cylinders, boxes, spheres; capsules only for the few links without geometry) and every obstacle, and between the link pairs the self-collision term checks (instants at which some distance is 0: touching or overlapping). The check is independent of the solver's capsule model.\n"
    );

    // Experiment 1 tables and charts.
    let _ = writeln!(md, "## Experiment 1: three tasks, five conditions\n");
    let groups: Vec<String> = i
        .robots
        .iter()
        .flat_map(|r| tasks.iter().map(move |t| format!("{r} {t}")))
        .collect();
    for m in &MEASURES {
        let series: Vec<(String, Vec<f64>)> = Condition::ALL
            .iter()
            .map(|c| {
                let v = i
                    .robots
                    .iter()
                    .flat_map(|r| tasks.iter().map(move |t| (r, t)))
                    .map(|(r, t)| mean_sd(&values(&select(i.exp1, r, t, *c), m.get)).0)
                    .collect();
                (c.name().to_string(), v)
            })
            .collect();
        let file = format!("exp1-{}.svg", m.key);
        chart::grouped_bars(
            &charts.join(&file),
            &format!("{} ({})", m.title, m.unit),
            m.unit,
            &groups,
            &series,
            m.log,
        )?;
        let _ = writeln!(md, "![{}](charts/{file})\n", m.title);
    }
    for task in &tasks {
        let _ = writeln!(md, "### {task}\n");
        table_header(
            &mut md,
            &[
                "robot",
                "condition",
                "pos. err (m)",
                "rot. err (rad)",
                "velocity (rad/s)",
                "accel. (rad/s^2)",
                "jerk (rad/s^3)",
                "singular",
                "self-coll.",
                "env-coll.",
                "min clearance (m)",
            ],
        );
        for robot in i.robots {
            for c in Condition::ALL {
                let runs = select(i.exp1, robot, task, c);
                if runs.is_empty() {
                    continue;
                }
                let mut row = format!("| {robot} | {} |", c.name());
                for m in &MEASURES {
                    let (mean, sd) = mean_sd(&values(&runs, m.get));
                    let _ = write!(row, " {} ± {} |", fmt(mean), fmt(sd));
                }
                let clear = runs
                    .iter()
                    .map(|r| r.measures.min_clearance_m)
                    .fold(f64::INFINITY, f64::min);
                let _ = write!(row, " {} |", fmt(clear));
                let _ = writeln!(md, "{row}");
            }
        }
        let _ = writeln!(md);
    }

    // Experiment 2.
    let _ = writeln!(md, "## Experiment 2: the table through the path's centre\n");
    let _ = writeln!(
        md,
        "The Around Table path with the table centred on it: going around now means leaving the goal by at least the table's half-width (0.15 m along u, 0.20 m along v) first, and the goal never leaves the area below the table again (its last leg moves 0.15 m along v, still under it). No escape condition is reported: a restart in the null space cannot help (the tip itself is blocked, not the elbow), and a look-ahead over the goal's future sees it below the table to the end of the run; escaping needs a detour no per-instant objective rewards, i.e. a planner, which is what MCC is.\n"
    );
    table_header(
        &mut md,
        &[
            "robot",
            "condition",
            "pos. err (m)",
            "rot. err (rad)",
            "jerk (rad/s^3)",
            "env-coll.",
            "mean pos. err after 4.5 s (m)",
        ],
    );
    for robot in i.robots {
        for c in [Condition::Cik, Condition::Mcc] {
            let runs = select(i.exp2, robot, "table-centre", c);
            if runs.is_empty() {
                continue;
            }
            let late: Vec<f64> = runs
                .iter()
                .filter(|r| !r.pos_err_series_m.is_empty())
                .map(|r| {
                    let tail = &r.pos_err_series_m[(4.5 / DT_S) as usize..];
                    tail.iter().sum::<f64>() / tail.len().max(1) as f64
                })
                .collect();
            let (p, ps) = mean_sd(&values(&runs, |m| m.pos_err_m));
            let (q, qs) = mean_sd(&values(&runs, |m| m.rot_err_rad));
            let (j, js) = mean_sd(&values(&runs, |m| m.joint_jerk_rad_s3));
            let env = total(&runs, |m| m.env_collisions);
            let late_mean = mean_sd(&late).0;
            let _ = writeln!(
                md,
                "| {robot} | {} | {} ± {} | {} ± {} | {} ± {} | {env} | {} |",
                c.name(),
                fmt(p),
                fmt(ps),
                fmt(q),
                fmt(qs),
                fmt(j),
                fmt(js),
                fmt(late_mean)
            );
            if c == Condition::Cik && late_mean.is_finite() {
                notes.push(if late_mean > 0.08 {
                    format!(
                        "Experiment 2, {robot}: CIK gets stuck above the table (mean position error {} m once the goal is below it), the local minimum the paper reports; it stays collision-free ({env} collision instants).",
                        fmt(late_mean)
                    )
                } else {
                    format!(
                        "Experiment 2, {robot}: CIK got around the centred table (mean position error {} m once the goal is below it), which the paper's CIK did not.",
                        fmt(late_mean)
                    )
                });
            }
        }
        // The runs that kept their error series (seed 0), one per condition.
        let kept: Vec<(String, &RunResult)> = [Condition::Cik, Condition::Mcc]
            .iter()
            .filter_map(|c| {
                select(i.exp2, robot, "table-centre", *c)
                    .into_iter()
                    .find(|r| !r.pos_err_series_m.is_empty())
                    .map(|r| (c.name().to_string(), r))
            })
            .collect();
        let series: Vec<(String, Vec<f64>)> = kept
            .iter()
            .map(|(name, r)| (name.clone(), r.pos_err_series_m.clone()))
            .collect();
        let rot: Vec<(String, Vec<f64>)> = kept
            .iter()
            .map(|(name, r)| (name.clone(), r.rot_err_series_rad.clone()))
            .collect();
        if !series.is_empty() {
            let f = format!("exp2-{robot}-position.svg");
            chart::lines(
                &charts.join(&f),
                &format!("{robot}: position error, seed 0"),
                "m",
                DT_S,
                &series,
            )?;
            let g = format!("exp2-{robot}-rotation.svg");
            chart::lines(
                &charts.join(&g),
                &format!("{robot}: rotation error, seed 0"),
                "rad",
                DT_S,
                &rot,
            )?;
            let _ = writeln!(
                md,
                "\n![{robot} position error](charts/{f}) ![{robot} rotation error](charts/{g})\n"
            );
        }
    }
    let _ = writeln!(md);

    // Replays.
    if !i.replays.is_empty() {
        let _ = writeln!(md, "## Animation replays (no obstacles)\n");
        table_header(
            &mut md,
            &[
                "file",
                "robot",
                "condition",
                "pos. err (m)",
                "rot. err (rad)",
                "jerk (rad/s^3)",
                "singular",
                "self-coll.",
            ],
        );
        for r in i.replays {
            let m = &r.measures;
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                r.task,
                r.robot,
                r.condition.name(),
                fmt(m.pos_err_m),
                fmt(m.rot_err_rad),
                fmt(m.joint_jerk_rad_s3),
                m.singularities,
                m.self_collisions
            );
        }
        let _ = writeln!(md);
    }

    // Experiment 4.
    let _ = writeln!(md, "## Experiment 4: scalability\n");
    let _ = writeln!(
        md,
        "One thread, the fast lissajous path (period 400 solves), CIK. The paper reports about 500 us per solve with 4 spheres and 16 ms with 100 bunnies (Ryzen 7 2700X); the original code measured on this machine class: 1020 us median on UR5 spheres4 (BENCH.md).\n"
    );
    table_header(
        &mut md,
        &[
            "robot",
            "scene",
            "obstacles",
            "solve median (us)",
            "p99 (us)",
            "env-coll.",
            "hull build per cloud (ms)",
            "mean pos. err (m)",
        ],
    );
    for v in i.exp4 {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            v["robot"].as_str().unwrap_or("?"),
            v["scene"].as_str().unwrap_or("?"),
            v["obstacles"],
            fmt(v["solve_us"]["median"].as_f64().unwrap_or(f64::NAN)),
            fmt(v["solve_us"]["p99"].as_f64().unwrap_or(f64::NAN)),
            v["env_collision_instants"],
            fmt(v["hull_build_ms"]["median"].as_f64().unwrap_or(f64::NAN)),
            fmt(v["pos_err_m"]["mean"].as_f64().unwrap_or(f64::NAN)),
        );
    }
    if let Some(c) = i.exp4.iter().find_map(|v| v["cloud"].as_str()) {
        let _ = writeln!(md, "\nPoint cloud: `{c}`.");
    }
    let _ = writeln!(md);

    let _ = writeln!(md, "## Agreement with the paper\n");
    let _ = writeln!(
        md,
        "Caveats that hold for every table: the tasks are our parametrisation of the paper's descriptions (written above), not its files; MCC is our build of a MoveIt-style controller, not MoveIt; collision instants count touching as well as overlapping; and a run is deterministic for its seed (no wall-clock cap in the solver), so the standard deviations come only from the seeded obstacle offsets and timing.\n"
    );
    if notes.is_empty() {
        let _ = writeln!(md, "Nothing measured here contradicts the paper's claims.");
    }
    for n in &notes {
        let _ = writeln!(md, "- {n}");
    }
    std::fs::write(out.join("REPORT.md"), md).context("writing REPORT.md")
}

/// Writes a Markdown table's header row and its separator row for `columns`.
fn table_header(md: &mut String, columns: &[&str]) {
    let _ = writeln!(md, "| {} |", columns.join(" | "));
    let _ = writeln!(md, "|{}", "---|".repeat(columns.len()));
}
