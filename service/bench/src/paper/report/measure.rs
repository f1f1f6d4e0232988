//! The measures the report's tables and charts show, and the selections and statistics of
//! runs they are computed from.

use crate::paper::run::{Condition, Measures, RunResult};

/// One measure of the tables and charts.
pub struct Measure {
    /// Name in chart file names.
    pub key: &'static str,
    /// Title of its chart.
    pub title: &'static str,
    /// Heading of its table column.
    pub column: &'static str,
    /// Unit of its values.
    pub unit: &'static str,
    /// Whether its chart has a logarithmic axis.
    pub log: bool,
    /// Its value in a run's measures.
    pub get: fn(&Measures) -> f64,
}

// The measures, one record each, named so that a table can list the ones it shows.

pub const POSITION_ERROR: Measure = Measure {
    key: "position-error",
    title: "Mean position error",
    column: "pos. err (m)",
    unit: "m",
    log: true,
    get: |m| m.pos_err_m,
};

pub const ROTATION_ERROR: Measure = Measure {
    key: "rotation-error",
    title: "Mean rotation error",
    column: "rot. err (rad)",
    unit: "rad",
    log: true,
    get: |m| m.rot_err_rad,
};

pub const JOINT_VELOCITY: Measure = Measure {
    key: "joint-velocity",
    title: "Mean joint velocity",
    column: "velocity (rad/s)",
    unit: "rad/s",
    log: true,
    get: |m| m.joint_vel_rad_s,
};

pub const JOINT_ACCELERATION: Measure = Measure {
    key: "joint-acceleration",
    title: "Mean joint acceleration",
    column: "accel. (rad/s^2)",
    unit: "rad/s^2",
    log: true,
    get: |m| m.joint_acc_rad_s2,
};

pub const JOINT_JERK: Measure = Measure {
    key: "joint-jerk",
    title: "Mean joint jerk",
    column: "jerk (rad/s^3)",
    unit: "rad/s^3",
    log: true,
    get: |m| m.joint_jerk_rad_s3,
};

pub const SINGULARITIES: Measure = Measure {
    key: "singularities",
    title: "Singular instants per run",
    column: "singular",
    unit: "instants",
    log: false,
    get: |m| m.singularities as f64,
};

pub const SELF_COLLISIONS: Measure = Measure {
    key: "self-collisions",
    title: "Self-collision instants per run",
    column: "self-coll.",
    unit: "instants",
    log: false,
    get: |m| m.self_collisions as f64,
};

pub const ENV_COLLISIONS: Measure = Measure {
    key: "env-collisions",
    title: "Environment-collision instants per run",
    column: "env-coll.",
    unit: "instants",
    log: false,
    get: |m| m.env_collisions as f64,
};

/// Every measure, in the order of the Experiment 1 charts and table columns.
pub const MEASURES: [Measure; 8] = [
    POSITION_ERROR,
    ROTATION_ERROR,
    JOINT_VELOCITY,
    JOINT_ACCELERATION,
    JOINT_JERK,
    SINGULARITIES,
    SELF_COLLISIONS,
    ENV_COLLISIONS,
];

/// The measures of the smaller tables (Experiment 2, the replays): the errors and the jerk.
pub const ERRORS_AND_JERK: [Measure; 3] = [POSITION_ERROR, ROTATION_ERROR, JOINT_JERK];

/// Table columns: `lead`, a column per measure of `measures`, then `tail`.
pub fn columns(
    lead: &[&'static str],
    measures: &[Measure],
    tail: &[&'static str],
) -> Vec<&'static str> {
    let mut columns = lead.to_vec();
    columns.extend(measures.iter().map(|m| m.column));
    columns.extend_from_slice(tail);
    columns
}

/// Mean and sample standard deviation; NaN for no values, a deviation of 0 for one.
pub fn mean_sd(values: &[f64]) -> (f64, f64) {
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

/// The runs of one robot, task and condition.
pub fn select<'a>(
    runs: &'a [RunResult],
    robot: &str,
    task: &str,
    condition: Condition,
) -> Vec<&'a RunResult> {
    runs.iter()
        .filter(|r| r.robot == robot && r.task == task && r.condition == condition)
        .collect()
}

/// The runs of one condition, every robot and task.
pub fn of_condition(runs: &[RunResult], condition: Condition) -> Vec<&RunResult> {
    runs.iter().filter(|r| r.condition == condition).collect()
}

/// One measure of every run.
pub fn values(runs: &[&RunResult], get: fn(&Measures) -> f64) -> Vec<f64> {
    runs.iter().map(|r| get(&r.measures)).collect()
}

/// The mean of one measure over the runs (NaN for none).
pub fn mean(runs: &[&RunResult], get: fn(&Measures) -> f64) -> f64 {
    mean_sd(&values(runs, get)).0
}

/// The sum of a count over the runs.
pub fn total(runs: &[&RunResult], get: fn(&Measures) -> usize) -> usize {
    runs.iter().map(|r| get(&r.measures)).sum()
}

/// The tasks of `runs`, in the order they first appear.
pub fn tasks_of(runs: &[RunResult]) -> Vec<String> {
    let mut t: Vec<String> = Vec::new();
    for r in runs {
        if !t.contains(&r.task) {
            t.push(r.task.clone());
        }
    }
    t
}
