//! The robot model: a kinematic tree of the links on the chains and beyond them (tools,
//! grippers, brackets), its joints, held joints and chains, and queries on them. Building one
//! from a URDF is the business of `urdf.rs`.

use std::path::PathBuf;
use std::sync::Arc;

use glam::DVec3;

use super::pose::Pose;

/// Index of a link in a [`RobotModel`]; link 0 is the base.
pub type LinkId = usize;

/// A chain of the robot: from the shared base link to a tip (end-effector) link.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChainSpec {
    /// Name of the base link.
    pub base: String,
    /// Name of the tip link.
    pub tip: String,
}

impl ChainSpec {
    /// A chain from `base` to `tip`.
    #[must_use]
    pub fn new(base: impl Into<String>, tip: impl Into<String>) -> Self {
        Self {
            base: base.into(),
            tip: tip.into(),
        }
    }
}

/// The kind of motion a joint allows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about an axis, within limits.
    Revolute,
    /// Rotation about an axis, unlimited.
    Continuous,
    /// Translation along an axis, within limits.
    Prismatic,
}

/// A movable joint, one degree of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Kind of motion.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: DVec3,
    /// Lower position limit (rad or m); `-inf` for continuous joints.
    pub lower: f64,
    /// Upper position limit (rad or m); `+inf` for continuous joints.
    pub upper: f64,
    /// Velocity limit (rad/s or m/s); `+inf` if the URDF gives none.
    pub velocity_limit: f64,
    /// The link this joint moves.
    pub child: LinkId,
}

impl Joint {
    /// How far `q` has entered the band of `fraction` of the joint's range next to either
    /// limit: `(u, du/dq)`, `u` from 0 at the band's inner edge to 1 at the limit (and on
    /// beyond it), `du/dq = +-1 / width`. `None` in the interior, and for a joint with no
    /// finite, positive range (a continuous joint).
    #[inline]
    #[must_use]
    pub fn limit_band(&self, q: f64, fraction: f64) -> Option<(f64, f64)> {
        let range = self.upper - self.lower;
        if !range.is_finite() || range <= 0.0 {
            return None;
        }
        let width = fraction * range;
        if q > self.upper - width {
            Some(((q - (self.upper - width)) / width, 1.0 / width))
        } else if q < self.lower + width {
            Some((((self.lower + width) - q) / width, -1.0 / width))
        } else {
            None
        }
    }
}

/// A movable URDF joint off the chains (a gripper finger, a mimic joint), held at one value
/// as a fixed transform: it is no degree of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldJoint {
    /// URDF joint name.
    pub name: String,
    /// The position it is held at (rad or m).
    pub value: f64,
    /// The link it carries.
    pub child: LinkId,
}

/// Collision geometry of a link as the URDF gives it, in the link frame. Cheap to clone (a
/// mesh's vertices are shared).
#[derive(Debug, Clone, PartialEq)]
pub enum LinkGeometry {
    /// A sphere of this radius (m).
    Sphere {
        /// Radius (m).
        radius_m: f64,
    },
    /// A cylinder along local z, centred on the origin.
    Cylinder {
        /// Radius (m).
        radius_m: f64,
        /// Length (m).
        length_m: f64,
    },
    /// A capsule along local z, centred on the origin; `length_m` excludes the caps.
    Capsule {
        /// Radius (m).
        radius_m: f64,
        /// Length of the segment (m).
        length_m: f64,
    },
    /// A box centred on the origin.
    Box {
        /// Half extents (m).
        half_extents_m: DVec3,
    },
    /// A triangle mesh (STL, COLLADA or OBJ): its vertices already in the link frame, the
    /// URDF's `scale` and the collision element's origin applied.
    Mesh {
        /// Every vertex of the file, in the link frame (m).
        vertices_m: Arc<[DVec3]>,
        /// The file it was read from, resolved.
        path: PathBuf,
    },
}

/// One collision element of a link: a shape and where it sits in the link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkCollision {
    /// Shape.
    pub geometry: LinkGeometry,
    /// Pose of the shape in the link frame (a [`LinkGeometry::Mesh`]'s vertices already carry
    /// it).
    pub origin: Pose,
}

/// How a link moves relative to its parent link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Motion {
    /// Rigidly attached.
    Fixed,
    /// Rotation about `axis` by `q[dof]`.
    Revolute { axis: DVec3, dof: usize },
    /// Translation along `axis` by `q[dof]`.
    Prismatic { axis: DVec3, dof: usize },
}

/// A link of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// URDF link name.
    pub name: String,
    /// Parent link, `None` for the base.
    pub parent: Option<LinkId>,
    /// Name of the joint from the parent, `None` for the base.
    pub joint_name: Option<String>,
    /// Collision elements from the URDF.
    pub collision: Vec<LinkCollision>,
    pub(crate) origin: Pose,
    /// Whether `origin` has no rotation (FK then skips a matrix product).
    pub(crate) origin_is_translation: bool,
    pub(crate) motion: Motion,
    /// Degrees of freedom on the path from the base to this link, base first.
    pub(crate) dof_path: Vec<usize>,
}

/// A chain resolved against the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Base link (always link 0).
    pub base: LinkId,
    /// Tip link.
    pub tip: LinkId,
    /// Links from base to tip, both included.
    pub links: Vec<LinkId>,
    /// Degrees of freedom moving the tip, base first.
    pub dofs: Vec<usize>,
}

/// A kinematic tree: every link on the robot's chains and the links carried beyond them,
/// topologically ordered, plus the chains' movable joints in the configured joint order and
/// the joints off the chains, held.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    name: String,
    links: Vec<Link>,
    joints: Vec<Joint>,
    chains: Vec<Chain>,
    held: Vec<HeldJoint>,
}

impl RobotModel {
    /// A model of these parts: `links` topologically ordered with the base at 0, `joints` in
    /// configuration order, and every degree-of-freedom index in `links` and `chains`
    /// pointing into `joints`.
    pub(super) fn from_parts(
        name: String,
        links: Vec<Link>,
        joints: Vec<Joint>,
        chains: Vec<Chain>,
        held: Vec<HeldJoint>,
    ) -> Self {
        Self {
            name,
            links,
            joints,
            chains,
            held,
        }
    }

    /// The URDF robot name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of degrees of freedom (movable joints).
    #[must_use]
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Movable joints in configuration order.
    #[must_use]
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The movable joints off the chains, held as fixed transforms, in tree order.
    #[must_use]
    pub fn held_joints(&self) -> &[HeldJoint] {
        &self.held
    }

    /// Links in topological order; link 0 is the base. The chains' links come first, then
    /// the links beyond them (see [`RobotModel::from_urdf_holding`]).
    #[must_use]
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// The chains, in the order given.
    #[must_use]
    pub fn chains(&self) -> &[Chain] {
        &self.chains
    }

    /// Finds a link by name.
    #[must_use]
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Finds a joint's degree-of-freedom index by name.
    #[must_use]
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Degrees of freedom that move `link`, base first.
    #[must_use]
    pub fn dof_path(&self, link: LinkId) -> &[usize] {
        &self.links[link].dof_path
    }

    /// Overrides the position limits of one joint (e.g. from cik.toml).
    pub fn set_joint_limits(&mut self, dof: usize, lower: f64, upper: f64) {
        self.joints[dof].lower = lower;
        self.joints[dof].upper = upper;
    }

    /// Overrides the velocity limit of one joint (e.g. from cik.toml).
    pub fn set_velocity_limit(&mut self, dof: usize, velocity_limit: f64) {
        self.joints[dof].velocity_limit = velocity_limit;
    }
}
