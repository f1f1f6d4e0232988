//! `topic`: the iceoryx2 service name of one topic of an instance, for Python code that talks
//! iceoryx2 directly; the kinds are those of `cik_client::ServiceKind::ALL`.

use cik_client::{ServiceKind, ServiceName};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Full iceoryx2 service name of one topic of a service instance, e.g. ``cik/ur5/goal``;
/// ``kind`` is the name's last part (``goal``, ``solution``, ``status``, ``wake``, ...).
#[pyfunction]
pub(crate) fn topic(instance: &str, kind: &str) -> PyResult<String> {
    let name = ServiceName::new(instance).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let kind = ServiceKind::ALL
        .into_iter()
        .find(|k| k.suffix() == kind)
        .ok_or_else(|| {
            let known: Vec<&str> = ServiceKind::ALL.iter().map(|k| k.suffix()).collect();
            PyValueError::new_err(format!(
                "unknown topic kind {kind:?} ({})",
                known.join(", ")
            ))
        })?;
    Ok(name.topic(kind))
}
