//! Errors of loading a robot model: one enum per operation, each naming its culprit.

use std::path::PathBuf;

use super::mesh::MeshLoadError;

/// Why a URDF could not be turned into a [`RobotModel`](crate::RobotModel).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UrdfLoadError {
    /// The URDF file does not exist or cannot be read.
    #[error("cannot read URDF file {path}: {reason}")]
    FileNotFound {
        /// The path that was tried.
        path: PathBuf,
        /// What the OS said.
        reason: String,
    },
    /// The file is not well-formed URDF XML.
    #[error("URDF is not valid: {message}")]
    Parse {
        /// The parser's message.
        message: String,
    },
    /// A number in the URDF is not a finite number (or a vector has the wrong count).
    #[error("malformed number in URDF {element}: {message}")]
    MalformedNumber {
        /// The joint or link holding the bad number, or `"<unknown>"` if the parser did not say.
        element: String,
        /// What is wrong with it.
        message: String,
    },
    /// A link named by a chain is not in the URDF.
    #[error("link `{link}` is not in the URDF")]
    LinkNotFound {
        /// The missing link.
        link: String,
    },
    /// The tip link is not below the base link in the URDF tree.
    #[error("no kinematic path from base link `{base}` to tip link `{tip}`")]
    NoPath {
        /// Chain base.
        base: String,
        /// Chain tip.
        tip: String,
    },
    /// A joint on a chain has a type the solver cannot drive.
    #[error(
        "joint `{joint}` has type `{kind}`, which is not supported (revolute, continuous, prismatic, fixed are)"
    )]
    UnsupportedJointType {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint axis is zero or not finite.
    #[error("joint `{joint}` has a degenerate axis")]
    DegenerateAxis {
        /// The joint.
        joint: String,
    },
    /// A joint has lower limit above its upper limit.
    #[error("joint `{joint}` has lower limit {lower} above upper limit {upper}")]
    InvalidLimits {
        /// The joint.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// No chain was given.
    #[error("at least one chain (base link, tip link) is needed")]
    NoChain,
    /// Two chains start at different base links.
    #[error("all chains must share one base link: `{first}` and `{other}` differ")]
    ChainBaseMismatch {
        /// Base of the first chain.
        first: String,
        /// The differing base.
        other: String,
    },
    /// The joint order names a joint that is not a movable joint on any chain.
    #[error("joint `{joint}` in the joint order is not a movable joint on the chains")]
    UnknownJoint {
        /// The joint.
        joint: String,
    },
    /// The joint order lists a joint twice or leaves a movable joint out.
    #[error("joint order has {found} joints but the chains have {expected} movable joints")]
    JointCountMismatch {
        /// Movable joints on the chains.
        expected: usize,
        /// Joints in the given order.
        found: usize,
    },
    /// A collision mesh could not be loaded.
    #[error(transparent)]
    Mesh(#[from] MeshLoadError),
    /// `held-joints` names a joint that is not in the URDF.
    #[error("held joint `{joint}` is not a joint of the URDF")]
    HeldJointUnknown {
        /// The joint.
        joint: String,
    },
    /// `held-joints` names a joint on a chain (a degree of freedom, not held).
    #[error("held joint `{joint}` is on a chain: it is a degree of freedom, not held")]
    HeldJointOnChain {
        /// The joint.
        joint: String,
    },
    /// `held-joints` names a joint outside the modelled links (another limb).
    #[error(
        "held joint `{joint}` is not below the chains' tips nor on a fixed branch of them, so it is not in the model"
    )]
    HeldJointNotModelled {
        /// The joint.
        joint: String,
    },
    /// A held joint's value is not finite or outside its limits.
    #[error(
        "held joint `{joint}` value {value} is not finite or outside its limits [{lower}, {upper}]"
    )]
    HeldJointValue {
        /// The joint.
        joint: String,
        /// The value given (rad or m).
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
}
