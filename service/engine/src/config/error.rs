//! `RobotLoadError`: why a robot package could not be loaded, naming the file and the key.

use std::path::PathBuf;

use super::srdf::SrdfLoadError;
use crate::robot::UrdfLoadError;

/// Why a robot folder could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotLoadError {
    /// No robot of that name in the search path, and no such file or folder.
    #[error("robot `{name}` not found (looked in: {searched})")]
    NotFound {
        /// What was asked for.
        name: String,
        /// Folders searched.
        searched: String,
    },
    /// `cik.toml` cannot be read.
    #[error("cannot read {path}: {reason}")]
    ConfigUnreadable {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        reason: String,
    },
    /// `cik.toml` is not valid TOML or has an unknown or missing key.
    #[error("{path}: {message}")]
    ConfigParse {
        /// The file.
        path: PathBuf,
        /// The parser's message, naming the key.
        message: String,
    },
    /// A key has a value that makes no sense.
    #[error("{path}: `{key}` is invalid: {reason}")]
    InvalidValue {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// Why.
        reason: String,
    },
    /// A per-joint list has the wrong number of entries.
    #[error("{path}: `{key}` has {found} entries, expected {expected} (one per joint)")]
    JointCountMismatch {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// Joints in the robot.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// A key names a link that the URDF chain does not have.
    #[error("{path}: `{key}` names link `{link}`, which is not on the robot's chains")]
    MissingLink {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// The link.
        link: String,
    },
    /// A `[weights]` key names no objective term.
    #[error("{path}: `{key}` names no objective term (the terms: {valid})")]
    UnknownTerm {
        /// The file.
        path: PathBuf,
        /// The key, e.g. `weights.ee-positon`.
        key: String,
        /// The valid term names, comma-separated.
        valid: String,
    },
    /// A key names a joint that is not a movable joint of the robot.
    #[error("{path}: `{key}` names joint `{joint}`, which is not a movable joint of the chains")]
    UnknownJoint {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// The joint.
        joint: String,
    },
    /// A bare URDF names no single chain: give the base or tip link.
    #[error("{path}: cannot tell the chain: {reason}")]
    AmbiguousChain {
        /// The URDF file.
        path: PathBuf,
        /// What is ambiguous (the candidate links).
        reason: String,
    },
    /// The URDF could not be loaded.
    #[error("{path}: {source}")]
    Urdf {
        /// The URDF file.
        path: PathBuf,
        /// What went wrong.
        source: UrdfLoadError,
    },
    /// The SRDF could not be loaded.
    #[error(transparent)]
    Srdf(#[from] SrdfLoadError),
}
