//! Arguments from Python into the client's types: vectors, quaternions, poses, durations,
//! modes and weights, each refused with a message that names the argument.

use std::time::Duration;

use cik_client::{MAX_TERMS, ModeMsg, PoseMsg, RobotDescription};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyMapping;

use crate::error::{GoalError, py_err};

/// Floats that Python reads as a float64 numpy array: a fresh copy on every read, as a
/// `#[pyo3(get)]` field.
#[derive(Debug, Clone)]
pub(crate) struct F64Array(pub(crate) Vec<f64>);

impl<'py> IntoPyObject<'py> for &F64Array {
    type Target = PyArray1<f64>;
    type Output = Bound<'py, PyArray1<f64>>;
    type Error = std::convert::Infallible;

    fn into_pyobject(self, py: Python<'py>) -> Result<Self::Output, Self::Error> {
        Ok(PyArray1::from_slice(py, &self.0))
    }
}

/// A 3-vector, or a message naming `what`.
pub(crate) fn vec3(v: &[f64], what: &str) -> Result<[f64; 3], String> {
    <[f64; 3]>::try_from(v).map_err(|_| format!("{what} must have 3 values, got {}", v.len()))
}

/// A quaternion `(x, y, z, w)`, or a message.
pub(crate) fn quat(v: &[f64]) -> Result<[f64; 4], String> {
    <[f64; 4]>::try_from(v).map_err(|_| {
        format!(
            "quaternion must have 4 values (x, y, z, w), got {}",
            v.len()
        )
    })
}

/// A pose from a position and a quaternion, or a message.
pub(crate) fn pose(position: &[f64], quaternion: &[f64]) -> Result<PoseMsg, String> {
    Ok(PoseMsg {
        position_m: vec3(position, "position")?,
        quaternion_xyzw: quat(quaternion)?,
    })
}

/// The `timeout` argument as a duration.
pub(crate) fn timeout(seconds: f64) -> PyResult<Duration> {
    duration("timeout", seconds)
}

/// The argument `name` of `seconds` as a duration; ValueError unless finite and non-negative.
pub(crate) fn duration(name: &str, seconds: f64) -> PyResult<Duration> {
    Duration::try_from_secs_f64(seconds).map_err(|_| {
        PyValueError::new_err(format!(
            "{name} must be a non-negative number of seconds, got {seconds}"
        ))
    })
}

/// The `mode` argument: a mode name, or None to keep the service's.
pub(crate) fn mode(mode: Option<&str>) -> PyResult<ModeMsg> {
    mode.map_or(Ok(ModeMsg::Keep), |m| {
        m.parse::<ModeMsg>()
            .map_err(|e| GoalError::new_err(e.to_string()))
    })
}

/// The `weights` argument: None (keep the service's), a sequence of one weight per term of
/// `RobotInfo.term_names`, in that order, or a mapping {term name: weight} laid over the
/// service's default weights.
pub(crate) fn weights(
    robot: &RobotDescription,
    weights: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<[f64; MAX_TERMS]>> {
    let Some(weights) = weights else {
        return Ok(None);
    };
    if let Ok(named) = weights.cast::<PyMapping>() {
        let named: Vec<(String, f64)> = named.items()?.extract().map_err(|_| {
            GoalError::new_err("weights given by name must map term names to numbers")
        })?;
        return robot
            .weights_with(named.iter().map(|(n, w)| (n.as_str(), *w)))
            .map(Some)
            .map_err(py_err);
    }
    let terms = robot.term_names.len();
    let w: Vec<f64> = weights.extract().map_err(|_| {
        GoalError::new_err(format!(
            "weights must be {terms} numbers or a dict {{term name: weight}}"
        ))
    })?;
    if w.len() != terms {
        return Err(GoalError::new_err(format!(
            "weights must have {terms} values (one per term of RobotInfo.term_names), got {}",
            w.len()
        )));
    }
    let mut all = [0.0; MAX_TERMS];
    all[..terms].copy_from_slice(&w);
    Ok(Some(all))
}
