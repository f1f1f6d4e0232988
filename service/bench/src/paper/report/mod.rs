//! `REPORT.md`: the experiments' tables (mean and standard deviation per robot, task and
//! condition), the charts, and what agrees or disagrees with the paper, written from the
//! results alone.

mod experiment;
mod headline;
mod markdown;
mod measure;

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;

use self::markdown::section;
use super::run::{RunResult, SINGULAR_RATIO};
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

/// Writes `REPORT.md` and the charts into `out`.
pub fn write(out: &Path, i: &Inputs<'_>) -> anyhow::Result<()> {
    let charts = out.join("charts");
    std::fs::create_dir_all(&charts).with_context(|| format!("creating {}", charts.display()))?;
    let mut md = String::new();
    let mut notes: Vec<String> = Vec::new();
    let tasks = measure::tasks_of(i.exp1);
    preamble(&mut md, i);
    headline::write(&mut md, &mut notes, i.robots, &tasks, i.exp1);
    method(&mut md);
    experiment::experiment_1(&mut md, &charts, i.robots, &tasks, i.exp1)?;
    experiment::experiment_2(&mut md, &mut notes, &charts, i.robots, i.exp2)?;
    experiment::replays(&mut md, i.replays);
    experiment::experiment_4(&mut md, i.exp4);
    agreement(&mut md, &notes);
    std::fs::write(out.join("REPORT.md"), md).context("writing REPORT.md")
}

/// The title and how, where and from what the report was written.
fn preamble(md: &mut String, i: &Inputs<'_>) {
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
}

/// The tasks, conditions and measures.
fn method(md: &mut String) {
    section(
        md,
        "Method",
        &format!("Tasks (`service/bench/src/paper/task.rs`):\n\n{PARAMETERS}"),
    );
    let _ = writeln!(
        md,
        "Conditions: **CIK** (every term), **CIK+E** (CIK with the escape from dead ends: a planned way out followed through the per-instant solver; planned inline, in no simulated time), **RIK** (the same solver with the environment-collision term off), **CIK-3** (position only), **CIK-A** (orientation weight lowered near obstacles), **MCC** (MoveIt-style Cartesian control built here: damped-least-squares IK with up to 40 random restarts, RRT-Connect in joint space with shortcutting, edges checked every 0.02 rad against the link capsules, the path followed at the joint velocity limits; it replans when the path ends and the goal has moved, or when the next step would collide; planning takes no simulated time). Every condition runs at 100 Hz (dt = {DT_S} s), its joint steps bounded by the velocity limits.\n"
    );
    let _ = writeln!(
        md,
        "Measures per run: mean position error (m) and rotation error (rad, the angle between goal and achieved orientation) over instants; mean norms of the joint velocity, acceleration and jerk by finite differences; **singular instants**: Yoshikawa manipulability sqrt(det(J J^T)) of the tip's 6 x n Jacobian below {SINGULAR_RATIO} of its value at the starting configuration; **collision instants**: an exact check with parry distance queries between the URDF collision geometry of every link (cylinders, boxes, spheres; capsules only for the few links without geometry) and every obstacle, and between the link pairs the self-collision term checks (instants at which some distance is 0: touching or overlapping). The check is independent of the solver's capsule model.\n"
    );
}

/// What agrees or disagrees with the paper: the caveats, then the notes of the sections.
fn agreement(md: &mut String, notes: &[String]) {
    section(
        md,
        "Agreement with the paper",
        "Caveats that hold for every table: the tasks are our parametrisation of the paper's descriptions (written above), not its files; MCC is our build of a MoveIt-style controller, not MoveIt; collision instants count touching as well as overlapping; and a run is deterministic for its seed (no wall-clock cap in the solver), so the standard deviations come only from the seeded obstacle offsets and timing.",
    );
    if notes.is_empty() {
        let _ = writeln!(md, "Nothing measured here contradicts the paper's claims.");
    }
    for n in notes {
        let _ = writeln!(md, "- {n}");
    }
}
