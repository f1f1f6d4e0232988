//! Robot model layer: URDF loading, link tree, forward kinematics and Jacobians.

mod beyond;
mod error;
mod kinematics;
mod mesh;
mod model;
mod pose;
mod urdf;

pub use error::UrdfLoadError;
pub use kinematics::{DofMismatchError, Kinematics};
pub use mesh::{MeshLoadError, MeshResolver};
pub use model::{
    Chain, ChainSpec, HeldJoint, Joint, JointKind, Link, LinkCollision, LinkGeometry, LinkId,
    RobotModel,
};
pub use pose::Pose;
pub(crate) use urdf::parse_urdf;
