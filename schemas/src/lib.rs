//! CollisionIK wire types: the `#[repr(C)]` zero-copy messages that the service and its
//! clients exchange over iceoryx2, their fixed capacities, service names and schema version.
//!
//! Every message is `Copy`, has no pointers and no logic, carries a versioned
//! `#[type_name]` so that independently built binaries agree on it, and has its size and
//! alignment pinned at compile time. Every count read from shared memory must be clamped with
//! the type's accessor before indexing (see [`Goal::chains`]).
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod capacity;
mod goal;
mod pose;
mod service;
mod solution;

pub use capacity::{MAX_CHAINS, MAX_DOF, SCHEMA_VERSION};
pub use goal::{ChainGoal, Goal, GoalFrame};
pub use pose::PoseMsg;
pub use service::{ServiceKind, ServiceName, ServiceNameError};
pub use solution::{Solution, SolutionFlags};
