//! Escape from the per-instant dead ends: a detector on the solver's status, a planner
//! (collision-free IK of the goal, then RRT-Connect with shortcutting and smoothing) that runs
//! off the solver thread against the solver's own collision model, and a follower that turns
//! the planned joint path into moving sub-goals of the per-instant solver (the
//! `joint-attraction` term plus tip sub-goals), so that every instant still honours the
//! velocity limits, the smoothness terms, self-collision and the live obstacles.
//!
//! The pieces meet in [`Escape`] (solver side, allocation-free) and [`Planner`] (planning
//! side, allocates freely): whoever runs the solver calls [`Escape::prepare`] before each
//! solve and [`Escape::observe`] after it, hands a request to a [`Planner`] when asked, and
//! gives the answer back with [`Escape::accept_path`] or [`Escape::plan_failed`];
//! [`InlineEscape`] does all of it on the caller's thread, for simulations.

mod dead_end;
mod driver;
mod ik;
mod inline;
mod plan;
mod rrt_connect;
mod settings;
mod world;

pub use dead_end::DeadEndDetector;
pub use driver::{Escape, EscapeCounts, EscapePhase, EscapeRequest};
pub use ik::collision_free_ik;
pub use inline::InlineEscape;
pub use plan::{EscapePlanError, JointPath, PathCheck, Planner};
pub use rrt_connect::{RrtSettings, rrt_connect, shortcut_and_smooth};
pub use settings::{EscapeSettings, EscapeSettingsError};
pub use world::PlanningWorld;
