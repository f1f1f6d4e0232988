//! Client library of the CollisionIK service: builds and checks goal messages and names the
//! service's topics. (The connection itself arrives with the service's iceoryx2 ports.)
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod goal;

pub use cik_schemas::{MAX_CHAINS, SCHEMA_VERSION, ServiceKind, ServiceName, ServiceNameError};
pub use goal::{GoalBuildError, GoalBuilder};
