//! The report's sections of results: Experiment 1's charts and tables, Experiment 2's table,
//! notes and error plots, the animation replays, and Experiment 4's scalability table.

use std::fmt::Write as _;
use std::path::Path;

use super::markdown::{fmt, fmt_mean_sd, row, section, table_header};
use super::measure::{
    ENV_COLLISIONS, ERRORS_AND_JERK, MEASURES, SELF_COLLISIONS, SINGULARITIES, columns, mean,
    mean_sd, select, total, values,
};
use crate::chart;
use crate::paper::run::{Condition, EXPERIMENT_2, RunResult};
use crate::paper::task::{DT_S, TaskKind};

/// One of a run's error series, an entry per instant.
type ErrorSeries = fn(&RunResult) -> &[f64];

/// Experiment 2's error plots: what is plotted, its unit, and its series in a run.
const EXPERIMENT_2_PLOTS: [(&str, &str, ErrorSeries); 2] = [
    ("position", "m", |r| &r.pos_err_series_m),
    ("rotation", "rad", |r| &r.rot_err_series_rad),
];

/// Writes Experiment 1: a chart per measure over every robot-task pair, then a table per task.
///
/// # Errors
/// A chart that cannot be written.
pub fn experiment_1(
    md: &mut String,
    charts: &Path,
    robots: &[String],
    tasks: &[String],
    exp1: &[RunResult],
) -> anyhow::Result<()> {
    let _ = writeln!(md, "## Experiment 1: three tasks, six conditions\n");
    let clusters: Vec<(String, Vec<String>)> =
        robots.iter().map(|r| (r.clone(), tasks.to_vec())).collect();
    for m in &MEASURES {
        let series: Vec<(String, Vec<f64>)> = Condition::ALL
            .iter()
            .map(|c| {
                let v = robots
                    .iter()
                    .flat_map(|r| tasks.iter().map(move |t| (r, t)))
                    .map(|(r, t)| mean(&select(exp1, r, t, *c), m.get))
                    .collect();
                (c.name().to_string(), v)
            })
            .collect();
        let file = format!("exp1-{}.svg", m.key);
        chart::grouped_bars(
            &charts.join(&file),
            &format!("{} ({})", m.title, m.unit),
            m.unit,
            &clusters,
            &series,
            m.log,
        )?;
        let _ = writeln!(md, "![{}](charts/{file})\n", m.title);
    }
    for task in tasks {
        let _ = writeln!(md, "### {task}\n");
        table_header(
            md,
            &columns(&["robot", "condition"], &MEASURES, &["min clearance (m)"]),
        );
        for robot in robots {
            for c in Condition::ALL {
                let runs = select(exp1, robot, task, c);
                if runs.is_empty() {
                    continue;
                }
                let mut cells = vec![robot.clone(), c.name().to_string()];
                cells.extend(
                    MEASURES
                        .iter()
                        .map(|m| fmt_mean_sd(mean_sd(&values(&runs, m.get)))),
                );
                let clear = runs
                    .iter()
                    .map(|r| r.measures.min_clearance_m)
                    .fold(f64::INFINITY, f64::min);
                cells.push(fmt(clear));
                row(md, &cells);
            }
        }
        let _ = writeln!(md);
    }
    Ok(())
}

/// Writes Experiment 2: CIK against MCC with the table centred on the path, and the error
/// plots of the runs that kept their series; its notes go to `notes`.
///
/// # Errors
/// A chart that cannot be written.
pub fn experiment_2(
    md: &mut String,
    notes: &mut Vec<String>,
    charts: &Path,
    robots: &[String],
    exp2: &[RunResult],
) -> anyhow::Result<()> {
    section(
        md,
        "Experiment 2: the table through the path's centre",
        "The Around Table path with the table centred on it: going around now means leaving the goal by at least the table's half-width (0.15 m along u, 0.20 m along v) first, and the goal never leaves the area below the table again (its last leg moves 0.15 m along v, still under it). A restart in the null space cannot help (the tip itself is blocked, not the elbow), and a look-ahead over the goal's future sees it below the table to the end of the run; escaping needs a detour no per-instant objective rewards, i.e. a planner. MCC plans every move; **CIK+E** is CIK with the escape from dead ends (issue 18): when the tip's error stops falling near an obstacle, a collision-free IK of the goal and an RRT-Connect path to it (planned here inline, in no simulated time; the service plans on a thread of its own while the solver keeps running) are followed through the per-instant solver as moving sub-goals. \"reached\" counts the runs whose final position error is below 1 cm. **RIK** (no environment term) passes through the table: its final error is how near the arm comes to the goal's last pose with no table at all, the floor under every other row's.",
    );
    table_header(
        md,
        &columns(
            &["robot", "condition"],
            &ERRORS_AND_JERK,
            &[
                ENV_COLLISIONS.column,
                SELF_COLLISIONS.column,
                "mean pos. err after 4.5 s (m)",
                "final pos. err (m)",
                "reached (runs)",
            ],
        ),
    );
    let task = TaskKind::TableCentre.name();
    for robot in robots {
        let by_condition: Vec<(Condition, Vec<&RunResult>)> = EXPERIMENT_2
            .iter()
            .map(|&c| (c, select(exp2, robot, &task, c)))
            .collect();
        for (c, runs) in &by_condition {
            if !runs.is_empty() {
                experiment_2_row(md, notes, robot, *c, runs);
            }
        }
        experiment_2_reach_note(notes, robot, &by_condition);
        experiment_2_plots(md, charts, robot, &by_condition)?;
    }
    let _ = writeln!(md);
    Ok(())
}

/// The row of one robot and condition of Experiment 2, and CIK's note.
fn experiment_2_row(
    md: &mut String,
    notes: &mut Vec<String>,
    robot: &str,
    c: Condition,
    runs: &[&RunResult],
) {
    let late: Vec<f64> = runs
        .iter()
        .filter(|r| !r.pos_err_series_m.is_empty())
        .map(|r| {
            let tail = &r.pos_err_series_m[(4.5 / DT_S) as usize..];
            tail.iter().sum::<f64>() / tail.len().max(1) as f64
        })
        .collect();
    let env = total(runs, |m| m.env_collisions);
    let late_mean = mean_sd(&late).0;
    let mut cells = vec![robot.to_string(), c.name().to_string()];
    cells.extend(
        ERRORS_AND_JERK
            .iter()
            .map(|m| fmt_mean_sd(mean_sd(&values(runs, m.get)))),
    );
    let self_hits = total(runs, |m| m.self_collisions);
    let reached = runs
        .iter()
        .filter(|r| r.measures.final_pos_err_m < 0.01)
        .count();
    let final_m = mean(runs, |m| m.final_pos_err_m);
    cells.extend([
        env.to_string(),
        self_hits.to_string(),
        fmt(late_mean),
        fmt(final_m),
        format!("{reached}/{}", runs.len()),
    ]);
    row(md, &cells);
    if c == Condition::CikEscape {
        notes.push(format!(
            "Experiment 2, {robot}: CIK+E reached the goal under the table (final error < 1 cm) in {reached} of {} runs, with {env} environment and {self_hits} self-collision instants.",
            runs.len()
        ));
    }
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

/// `v` with its sign always written.
fn fmt_signed(v: f64) -> String {
    if v >= 0.0 {
        format!("+{}", fmt(v))
    } else {
        fmt(v)
    }
}

/// A note for a robot whose goal's last pose is out of its reach with no table at all
/// (RIK's mean final error 1 cm or more): there "reached" cannot be met by any condition,
/// and CIK+E's final error is measured against RIK's.
fn experiment_2_reach_note(
    notes: &mut Vec<String>,
    robot: &str,
    by_condition: &[(Condition, Vec<&RunResult>)],
) {
    let final_m = |want: Condition| {
        by_condition
            .iter()
            .find(|(c, runs)| *c == want && !runs.is_empty())
            .map(|(_, runs)| mean(runs, |m| m.final_pos_err_m))
    };
    if let (Some(rik), Some(escape)) = (final_m(Condition::Rik), final_m(Condition::CikEscape))
        && rik >= 0.01
    {
        notes.push(format!(
            "Experiment 2, {robot}: the goal's last pose is out of the arm's reach with its orientation held: RIK, with CIK's position and orientation weights and no table, ends {} m off it on average, so ending within 1 cm means giving up orientation, which those weights do not; CIK+E ends {} m off ({} m against RIK's), without touching the table.",
            fmt(rik),
            fmt(escape),
            fmt_signed(escape - rik)
        ));
    }
}

/// The position and rotation error plots of `robot`'s runs (`by_condition`) that kept their
/// error series (seed 0), one line per condition.
fn experiment_2_plots(
    md: &mut String,
    charts: &Path,
    robot: &str,
    by_condition: &[(Condition, Vec<&RunResult>)],
) -> anyhow::Result<()> {
    let kept: Vec<(String, &RunResult)> = by_condition
        .iter()
        .filter_map(|(c, runs)| {
            runs.iter()
                .find(|r| !r.pos_err_series_m.is_empty())
                .map(|r| (c.name().to_string(), *r))
        })
        .collect();
    if kept.is_empty() {
        return Ok(());
    }
    let mut images = Vec::new();
    for (what, unit, series_of) in EXPERIMENT_2_PLOTS {
        let series: Vec<(String, Vec<f64>)> = kept
            .iter()
            .map(|(name, r)| (name.clone(), series_of(r).to_vec()))
            .collect();
        let file = format!("exp2-{robot}-{what}.svg");
        chart::lines(
            &charts.join(&file),
            &format!("{robot}: {what} error, seed 0"),
            unit,
            DT_S,
            &series,
        )?;
        images.push(format!("![{robot} {what} error](charts/{file})"));
    }
    let _ = writeln!(md, "\n{}\n", images.join(" "));
    Ok(())
}

/// Writes the animation replays' table, if there are any.
pub fn replays(md: &mut String, replays: &[RunResult]) {
    if replays.is_empty() {
        return;
    }
    let _ = writeln!(md, "## Animation replays (no obstacles)\n");
    table_header(
        md,
        &columns(
            &["file", "robot", "condition"],
            &ERRORS_AND_JERK,
            &[SINGULARITIES.column, SELF_COLLISIONS.column],
        ),
    );
    for r in replays {
        let m = &r.measures;
        let mut cells = vec![
            r.task.clone(),
            r.robot.clone(),
            r.condition.name().to_string(),
        ];
        cells.extend(ERRORS_AND_JERK.iter().map(|e| fmt((e.get)(m))));
        // Counts print as integers, not as the charts' means.
        cells.extend([m.singularities.to_string(), m.self_collisions.to_string()]);
        row(md, &cells);
    }
    let _ = writeln!(md);
}

/// Writes Experiment 4's scalability table from the `cik-bench solve` records `exp4`.
pub fn experiment_4(md: &mut String, exp4: &[serde_json::Value]) {
    section(
        md,
        "Experiment 4: scalability",
        "One thread, the fast lissajous path (period 400 solves), CIK. The paper reports about 500 us per solve with 4 spheres and 16 ms with 100 bunnies (Ryzen 7 2700X); the original code measured on this machine class: 1020 us median on UR5 spheres4 (BENCH.md).",
    );
    table_header(
        md,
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
    // A summary statistic of a record, as the table prints it.
    let stat = |v: &serde_json::Value, summary: &str, statistic: &str| {
        fmt(v[summary][statistic].as_f64().unwrap_or(f64::NAN))
    };
    for v in exp4 {
        row(
            md,
            &[
                v["robot"].as_str().unwrap_or("?").to_string(),
                v["scene"].as_str().unwrap_or("?").to_string(),
                v["obstacles"].to_string(),
                stat(v, "solve_us", "median"),
                stat(v, "solve_us", "p99"),
                v["env_collision_instants"].to_string(),
                stat(v, "hull_build_ms", "median"),
                stat(v, "pos_err_m", "mean"),
            ],
        );
    }
    if let Some(c) = exp4.iter().find_map(|v| v["cloud"].as_str()) {
        let _ = writeln!(md, "\nPoint cloud: `{c}`.");
    }
    let _ = writeln!(md);
}
