//! CollisionIK wire types: the `#[repr(C)]` zero-copy messages that the service and its
//! clients exchange over iceoryx2, their fixed capacities, service names and schema version.
//!
//! Every message is `Copy`, has no pointers and no logic, carries a versioned
//! `#[type_name]` so that independently built binaries agree on it, and has its size and
//! alignment pinned at compile time. Every count read from shared memory must be clamped with
//! the type's accessor before indexing (see [`Goal::chains`]). `README.md` beside this crate
//! documents every field with its units and frames.
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod capacity;
mod domain;
mod goal;
mod name;
mod obstacle;
mod pose;
mod qos;
mod service;
mod solution;
mod status;
mod view;

pub use capacity::{
    HISTOGRAM_BUCKETS, MAX_CHAINS, MAX_CLOUD_POINTS, MAX_COORDINATE_M, MAX_DOF, MAX_LINKS,
    MAX_OBSTACLE_POSES, MAX_TERMS, MAX_VIEW_CAPSULES, MAX_VIEW_LINKS, MAX_VIEW_PARTS,
    MAX_VIEW_VERTICES, MAX_VIEWERS, NAME_LEN, SCHEMA_VERSION, VIEW_FRAME_RATE_HZ,
};
pub use domain::{DOMAIN_ENV, DomainError, domain_config, process_config, process_domain};
pub use goal::{ChainGoal, Goal, GoalEscape, GoalFrame, GoalKind, ModeMsg, ModeNameError};
pub use name::NameMsg;
pub use obstacle::{
    ObstaclePose, ObstacleTransforms, PointMsg, ShapeCommand, ShapeFlags, ShapeKind, ShapeOp,
    ShapeRefusal,
};
pub use pose::{PoseError, PoseMsg};
pub use qos::{EventQos, GOAL_BUFFER, MAX_CLIENTS, MAX_NODES, Qos, TopicQos};
pub use service::{ServiceKind, ServiceName, ServiceNameError, wake};
pub use solution::{Solution, SolutionFlags};
pub use status::{ChainInfo, LoopStats, RobotInfo, SchemaVersionMsg, Status};
pub use view::{CapsuleView, PartView, RobotModelView, SceneView, ViewFrame};
