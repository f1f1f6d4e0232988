//! Python bindings of the CollisionIK client: converts types and errors, nothing else.
//!
//! Exports, all in one place (the module function below; see `_native.pyi`): `Client`,
//! `Solution`, `RobotInfo`, `Pacer`, `Tick`, `ServiceProcess`, `ViewStream`, `SCHEMA_VERSION`, `MAX_CHAINS`,
//! `MAX_TERMS`, `topic`, and the exceptions declared in `error.rs` (`CikError`,
//! `ConnectError`, `ServiceAbsentError`, `SchemaMismatchError`, `GoalError`, `ObstacleError`,
//! `WaitTimeoutError`, `DisconnectedError`, `ServiceStartError`).

mod client;
mod convert;
mod error;
mod pacer;
mod robot;
mod service_process;
mod solution;
mod topic;
mod view;

use pyo3::prelude::*;

/// The private native module of the `collisionik` package.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SCHEMA_VERSION", cik_client::SCHEMA_VERSION)?;
    m.add("MAX_CHAINS", cik_client::MAX_CHAINS)?;
    m.add("MAX_TERMS", cik_client::MAX_TERMS)?;
    m.add_function(wrap_pyfunction!(topic::topic, m)?)?;
    m.add_class::<client::Client>()?;
    m.add_class::<solution::Solution>()?;
    m.add_class::<robot::RobotInfo>()?;
    m.add_class::<pacer::Pacer>()?;
    m.add_class::<pacer::Tick>()?;
    m.add_class::<service_process::ServiceProcess>()?;
    m.add_class::<view::ViewStream>()?;
    error::add_exceptions(m)
}
