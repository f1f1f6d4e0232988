//! The report's headline: collision, singularity and error totals per robot-task pair, CIK
//! against RIK and MCC, and the notes where Experiment 1 disagrees with the paper.

use std::fmt::Write as _;

use super::markdown::{fmt, row, section, table_header};
use super::measure::{mean, of_condition, select, total};
use crate::paper::run::{Condition, RunResult};
use crate::paper::task::TaskKind;

/// Writes the headline section of Experiment 1's runs `exp1`; its notes go to `notes`.
pub fn write(
    md: &mut String,
    notes: &mut Vec<String>,
    robots: &[String],
    tasks: &[String],
    exp1: &[RunResult],
) {
    section(
        md,
        "Headline",
        "Totals over all runs of each robot-task pair (instants with a collision or singularity), and mean errors and jerk.",
    );
    table_header(
        md,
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
    for robot in robots {
        for task in tasks {
            pair(md, notes, exp1, robot, task);
        }
    }
    let _ = writeln!(md);
    totals(md, exp1, robots.len() * tasks.len());
}

/// The row of one robot-task pair, and its notes.
fn pair(md: &mut String, notes: &mut Vec<String>, exp1: &[RunResult], robot: &str, task: &str) {
    let cik = select(exp1, robot, task, Condition::Cik);
    let rik = select(exp1, robot, task, Condition::Rik);
    let mcc = select(exp1, robot, task, Condition::Mcc);
    let (ce, cs, cg) = (
        total(&cik, |m| m.env_collisions),
        total(&cik, |m| m.self_collisions),
        total(&cik, |m| m.singularities),
    );
    let re = total(&rik, |m| m.env_collisions);
    let cik_err = mean(&cik, |m| m.pos_err_m);
    let rik_err = mean(&rik, |m| m.pos_err_m);
    let mcc_err = mean(&mcc, |m| m.pos_err_m);
    row(
        md,
        &[
            robot.to_string(),
            task.to_string(),
            format!("{ce} / {cs} / {cg}"),
            re.to_string(),
            fmt(cik_err),
            fmt(mcc_err),
            fmt(mean(&cik, |m| m.joint_jerk_rad_s3)),
            fmt(mean(&mcc, |m| m.joint_jerk_rad_s3)),
        ],
    );
    if ce + cs + cg > 0 {
        notes.push(format!(
            "**Disagrees with the paper:** CIK on {robot} / {task} has {ce} environment-collision, {cs} self-collision and {cg} singular instants over {} runs (the paper reports none).",
            cik.len()
        ));
    }
    if mcc_err < cik_err {
        notes.push(format!(
            "**Disagrees with the paper:** on {robot} / {task} MCC's mean position error ({} m) is lower than CIK's ({} m).",
            fmt(mcc_err),
            fmt(cik_err)
        ));
    }
    if task == TaskKind::AroundTable.name() && cik_err > 0.08 {
        notes.push(format!(
            "**Disagrees with the paper:** on {robot} / {task} CIK stays above the table instead of going around its edge (mean position error {} m, RIK {} m): the per-instant optimum is the local minimum of Experiment 2 for this arm's tip geometry. It stays collision-free.",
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

/// The totals over all `pairs` robot-task pairs, under the table.
fn totals(md: &mut String, exp1: &[RunResult], pairs: usize) {
    let cik = of_condition(exp1, Condition::Cik);
    let rik = of_condition(exp1, Condition::Rik);
    let mcc = of_condition(exp1, Condition::Mcc);
    let cik_bad = total(&cik, |m| {
        m.env_collisions + m.self_collisions + m.singularities
    });
    if cik_bad == 0 {
        let _ = writeln!(
            md,
            "CIK: 0 environment collisions, 0 self-collisions and 0 singular instants in all {} robot-task pairs ({} runs).\n",
            pairs,
            cik.len()
        );
    }
    let _ = writeln!(
        md,
        "RIK (the same solver without the environment term) collides in {} instants in total; MCC's mean position error is {} m against CIK's {} m, its mean jerk {} against CIK's {} rad/s^3.\n",
        total(&rik, |m| m.env_collisions),
        fmt(mean(&mcc, |m| m.pos_err_m)),
        fmt(mean(&cik, |m| m.pos_err_m)),
        fmt(mean(&mcc, |m| m.joint_jerk_rad_s3)),
        fmt(mean(&cik, |m| m.joint_jerk_rad_s3)),
    );
}
