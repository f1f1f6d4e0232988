//! Objective terms: the one table that declares them, one file per term.
//!
//! Every term reads an `EvalContext` (the configuration, its forward kinematics and tip
//! Jacobians, the motion history and the goals) and adds its weighted gradient into a slice,
//! without allocating. Each is built from a `TermBuild` and implements `ObjectiveTerm`.
//!
//! # Adding a term
//!
//! Write its file (a type implementing `ObjectiveTerm`, its formula in the doc), declare the
//! file's `mod` below (rustfmt does not follow modules declared inside a macro, so the `mod`
//! lines stay outside the table) and add its row to the table in `term.rs`. Everything that
//! lists the terms derives from that row: [`Term`] and its names, the `cik.toml` `[weights]`
//! keys, the default [`Weights`], the storage in [`Objective`], the dispatch, the wire's term
//! names and count (the wire has room for `MAX_TERMS`; a compile-time check in the daemon
//! says when a new term needs more).

mod context;
mod declare;
mod hessian_estimate;
mod null_projector;
mod term;
mod total;

mod ee_orientation;
mod ee_position;
mod env_collision;
mod joint_attraction;
mod joint_limits;
mod min_acceleration;
mod min_jerk;
mod min_velocity;
mod null_velocity;
mod self_collision;
mod singularity;

// `Term`, `Terms`, `Weights`, `TermValues` and every term's type.
pub use term::*;
pub use total::Objective;
