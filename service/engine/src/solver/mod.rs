//! The per-instant solver: goals in, a joint configuration out, inside joint and velocity limits.

mod error;
mod goal;
mod settings;
mod solve;
mod status;

#[allow(deprecated)]
pub use error::ResetError;
pub use error::{SetConfigurationError, SolveError, SolverCreateError};
pub use goal::{EeGoal, GoalFrame};
pub use settings::{Mode, SettingsError, SolverSettings};
pub use solve::{FlooredSelfPair, Solver};
pub use status::SolveStatus;
