//! `RobotInfo`: the robot a service solves for, as Python sees it (arrays as numpy float64).

use cik_client::RobotDescription;
use pyo3::prelude::*;

use crate::convert::F64Array;

/// The robot a service solves for.
#[pyclass(frozen, module = "collisionik._native")]
#[derive(Debug, Clone)]
pub(crate) struct RobotInfo {
    /// Robot name.
    #[pyo3(get)]
    name: String,
    /// Joint names in configuration order.
    #[pyo3(get)]
    joint_names: Vec<String>,
    /// Chains as (base link, tip link).
    #[pyo3(get)]
    chains: Vec<(String, String)>,
    /// Pose of each chain's tip at the starting configuration (base frame), as (position
    /// [x, y, z] in m, quaternion [x, y, z, w]): what relative goals are offsets from.
    #[pyo3(get)]
    start_tip_poses: Vec<([f64; 3], [f64; 4])>,
    /// Lower joint limits (rad or m).
    #[pyo3(get)]
    lower: F64Array,
    /// Upper joint limits (rad or m).
    #[pyo3(get)]
    upper: F64Array,
    /// Velocity limits (rad/s or m/s).
    #[pyo3(get)]
    velocity: F64Array,
    /// Starting configuration.
    #[pyo3(get)]
    start: F64Array,
    /// Names of the objective terms, in the order of a goal's ``weights``.
    #[pyo3(get)]
    term_names: Vec<String>,
    /// The weights the service started with, in the order of ``term_names``.
    #[pyo3(get)]
    default_weights: F64Array,
    /// The robot's links (its first 64), the names ``Client.allow_touch`` takes.
    #[pyo3(get)]
    link_names: Vec<String>,
}

impl From<RobotDescription> for RobotInfo {
    fn from(r: RobotDescription) -> Self {
        Self {
            name: r.name,
            joint_names: r.joint_names,
            chains: r.chains,
            start_tip_poses: r
                .start_tip_poses
                .iter()
                .map(|p| (p.position_m, p.quaternion_xyzw))
                .collect(),
            lower: F64Array(r.lower),
            upper: F64Array(r.upper),
            velocity: F64Array(r.velocity),
            start: F64Array(r.start),
            term_names: r.term_names,
            default_weights: F64Array(r.default_weights),
            link_names: r.link_names,
        }
    }
}

#[pymethods]
impl RobotInfo {
    /// Degrees of freedom.
    #[getter]
    fn dof(&self) -> usize {
        self.joint_names.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "RobotInfo(name={:?}, dof={}, chains={:?})",
            self.name,
            self.joint_names.len(),
            self.chains
        )
    }
}
