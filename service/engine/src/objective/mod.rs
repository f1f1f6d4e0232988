//! Objective terms: each scores one goal of the per-instant problem, with an analytic gradient.
//!
//! One file per term. Every term reads an [`EvalContext`] (the configuration, its forward
//! kinematics and tip Jacobians, the motion history and the goals) and adds its weighted
//! gradient into a slice, without allocating.

mod context;
mod ee_orientation;
mod ee_position;
mod env_collision;
mod joint_limits;
mod min_acceleration;
mod min_jerk;
mod min_velocity;
mod self_collision;
mod singularity;
mod term;
mod total;

pub(crate) use context::{ChainState, EvalContext, History};
pub use term::{Term, TermValues, Weights};
pub use total::Objective;

pub use ee_orientation::EeOrientation;
pub use ee_position::EePosition;
pub use env_collision::EnvCollision;
pub use joint_limits::JointLimits;
pub use min_acceleration::MinAcceleration;
pub use min_jerk::MinJerk;
pub use min_velocity::MinVelocity;
pub use self_collision::SelfCollision;
pub use singularity::Singularity;
