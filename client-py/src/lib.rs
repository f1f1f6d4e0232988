//! Python bindings of the CollisionIK client: converts types and nothing else.
//!
//! Exports, all in one place: `SCHEMA_VERSION`, `MAX_CHAINS`, `topic(instance, kind)`.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use cik_client::{ServiceKind, ServiceName};

/// Full iceoryx2 service name of one topic of a service instance, e.g. `cik/ur5/goal`.
#[pyfunction]
fn topic(instance: &str, kind: &str) -> PyResult<String> {
    let name = ServiceName::new(instance).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let kind = match kind {
        "goal" => ServiceKind::Goal,
        "solution" => ServiceKind::Solution,
        "obstacle-transforms" => ServiceKind::ObstacleTransforms,
        "obstacle-shapes" => ServiceKind::ObstacleShapes,
        "status" => ServiceKind::Status,
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown topic kind {other:?} (goal, solution, obstacle-transforms, obstacle-shapes, status)"
            )));
        }
    };
    Ok(name.topic(kind))
}

/// The private native module of the `collisionik` package.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SCHEMA_VERSION", cik_client::SCHEMA_VERSION)?;
    m.add("MAX_CHAINS", cik_client::MAX_CHAINS)?;
    m.add_function(wrap_pyfunction!(topic, m)?)?;
    Ok(())
}
