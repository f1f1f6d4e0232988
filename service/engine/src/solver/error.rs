//! Errors of creating the solver, setting its configuration and running it. Hot-path errors are `Copy`.

use crate::robot::DofMismatchError;

use super::settings::SettingsError;

/// Why a solver could not be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SolverCreateError {
    /// The settings failed validation.
    #[error("invalid solver settings: {0}")]
    Settings(#[from] SettingsError),
    /// The starting configuration is unusable.
    #[error("invalid starting configuration: {0}")]
    Start(#[from] SetConfigurationError),
    /// The robot has no movable joint.
    #[error("the robot has no movable joint")]
    NoJoint,
}

/// Why the solver could not be moved to a configuration (`Solver::set_configuration`, or a
/// solver's start).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SetConfigurationError {
    /// Wrong number of values.
    #[error(transparent)]
    Dof(#[from] DofMismatchError),
    /// A value is NaN or infinite.
    #[error("joint {joint} is not finite")]
    NotFinite {
        /// Joint index.
        joint: usize,
    },
    /// A value is outside its joint's limits.
    #[error("joint {joint} is {value}, outside its limits [{lower}, {upper}]")]
    OutsideLimits {
        /// Joint index.
        joint: usize,
        /// Value given.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
}

/// The former name of [`SetConfigurationError`].
#[deprecated(note = "renamed `SetConfigurationError`")]
pub type ResetError = SetConfigurationError;

/// Why a solve produced no output; the previous solution stays in force.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// Not one goal per chain.
    #[error("got {found} goals for {expected} chains")]
    GoalCount {
        /// Chains of the robot.
        expected: usize,
        /// Goals given.
        found: usize,
    },
    /// The output slice does not have one entry per dof.
    #[error("output has {found} entries for {expected} joints")]
    OutputLength {
        /// Dof of the robot.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// A goal position or quaternion is NaN or infinite.
    #[error("goal of chain {chain} is not finite")]
    GoalNotFinite {
        /// The chain.
        chain: usize,
    },
    /// A goal quaternion is (near) zero and has no orientation.
    #[error("goal of chain {chain} has a zero quaternion")]
    ZeroQuaternion {
        /// The chain.
        chain: usize,
    },
}
