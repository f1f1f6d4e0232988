//! The robot model: a kinematic tree of the links on the chains, built from any URDF.

use std::collections::HashMap;
use std::path::Path;

use glam::DVec3;

use super::error::UrdfLoadError;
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

/// Collision geometry of a link as the URDF gives it, in the link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

/// One collision element of a link: a shape and where it sits in the link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkCollision {
    /// Shape.
    pub geometry: LinkGeometry,
    /// Pose of the shape in the link frame.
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
    /// Collision elements from the URDF (meshes are skipped).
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

/// A kinematic tree: every link on the robot's chains, topologically ordered, plus its
/// movable joints in the configured joint order.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    name: String,
    links: Vec<Link>,
    joints: Vec<Joint>,
    chains: Vec<Chain>,
}

impl RobotModel {
    /// Loads a URDF file and builds the tree of the given chains.
    ///
    /// `joint_order` lists the movable joints in the order of the configuration vector; `None`
    /// takes them in the order they appear from base to tip, chain after chain.
    ///
    /// # Errors
    /// [`UrdfLoadError`] naming the file, link or joint at fault.
    pub fn from_urdf_file(
        path: &Path,
        chains: &[ChainSpec],
        joint_order: Option<&[String]>,
    ) -> Result<Self, UrdfLoadError> {
        let text = std::fs::read_to_string(path).map_err(|e| UrdfLoadError::FileNotFound {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        Self::from_urdf_str(&text, chains, joint_order)
    }

    /// Builds the tree of the given chains from URDF text. See [`RobotModel::from_urdf_file`].
    ///
    /// # Errors
    /// [`UrdfLoadError`] naming the link or joint at fault.
    pub fn from_urdf_str(
        urdf: &str,
        chains: &[ChainSpec],
        joint_order: Option<&[String]>,
    ) -> Result<Self, UrdfLoadError> {
        let robot = urdf_rs::read_from_string(urdf).map_err(classify_parse_error)?;
        Self::from_urdf(&robot, chains, joint_order)
    }

    /// Builds the tree of the given chains from a parsed URDF.
    ///
    /// # Errors
    /// [`UrdfLoadError`] naming the link or joint at fault.
    pub fn from_urdf(
        robot: &urdf_rs::Robot,
        chains: &[ChainSpec],
        joint_order: Option<&[String]>,
    ) -> Result<Self, UrdfLoadError> {
        let first = chains.first().ok_or(UrdfLoadError::NoChain)?;
        if let Some(other) = chains.iter().find(|c| c.base != first.base) {
            return Err(UrdfLoadError::ChainBaseMismatch {
                first: first.base.clone(),
                other: other.base.clone(),
            });
        }
        let urdf_links: HashMap<&str, &urdf_rs::Link> =
            robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let parent_joint: HashMap<&str, &urdf_rs::Joint> = robot
            .joints
            .iter()
            .map(|j| (j.child.link.as_str(), j))
            .collect();
        let base = first.base.as_str();
        if !urdf_links.contains_key(base) {
            return Err(UrdfLoadError::LinkNotFound { link: base.into() });
        }

        let mut model = Self {
            name: robot.name.clone(),
            links: vec![Link {
                name: base.into(),
                parent: None,
                joint_name: None,
                collision: link_collision(urdf_links[base])?,
                origin: Pose::IDENTITY,
                origin_is_translation: true,
                motion: Motion::Fixed,
                dof_path: Vec::new(),
            }],
            joints: Vec::new(),
            chains: Vec::new(),
        };
        let mut index: HashMap<String, LinkId> = HashMap::from([(base.to_string(), 0)]);

        for spec in chains {
            if !urdf_links.contains_key(spec.tip.as_str()) {
                return Err(UrdfLoadError::LinkNotFound {
                    link: spec.tip.clone(),
                });
            }
            // Walk up from the tip to the base.
            let mut path: Vec<&urdf_rs::Joint> = Vec::new();
            let mut cursor = spec.tip.as_str();
            while cursor != base {
                let Some(joint) = parent_joint.get(cursor) else {
                    return Err(UrdfLoadError::NoPath {
                        base: base.into(),
                        tip: spec.tip.clone(),
                    });
                };
                path.push(joint);
                cursor = joint.parent.link.as_str();
                if path.len() > robot.joints.len() {
                    // A cycle: not a tree.
                    return Err(UrdfLoadError::NoPath {
                        base: base.into(),
                        tip: spec.tip.clone(),
                    });
                }
            }
            path.reverse();
            let mut links = vec![0];
            for joint in path {
                let child = joint.child.link.as_str();
                let id = match index.get(child) {
                    Some(&id) => id,
                    None => {
                        let id = model.add_link(joint, urdf_links.get(child).copied())?;
                        index.insert(child.to_string(), id);
                        id
                    }
                };
                links.push(id);
            }
            let tip = *links.last().unwrap_or(&0);
            model.chains.push(Chain {
                base: 0,
                tip,
                dofs: model.links[tip].dof_path.clone(),
                links,
            });
        }

        if let Some(order) = joint_order {
            model.reorder_joints(order)?;
        }
        Ok(model)
    }

    fn add_link(
        &mut self,
        joint: &urdf_rs::Joint,
        urdf_link: Option<&urdf_rs::Link>,
    ) -> Result<LinkId, UrdfLoadError> {
        let parent = *self
            .links
            .iter()
            .position(|l| l.name == joint.parent.link)
            .as_ref()
            .ok_or_else(|| UrdfLoadError::LinkNotFound {
                link: joint.parent.link.clone(),
            })?;
        let xyz = *joint.origin.xyz;
        let rpy = *joint.origin.rpy;
        if xyz.iter().chain(rpy.iter()).any(|v| !v.is_finite()) {
            return Err(UrdfLoadError::MalformedNumber {
                element: format!("joint `{}` origin", joint.name),
                message: format!("xyz {xyz:?} rpy {rpy:?} is not finite"),
            });
        }
        let origin = Pose::from_xyz_rpy(xyz, rpy);
        let id = self.links.len();
        let mut dof_path = self.links[parent].dof_path.clone();
        let motion = match &joint.joint_type {
            urdf_rs::JointType::Fixed => Motion::Fixed,
            kind @ (urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic) => {
                let axis = DVec3::from_array(*joint.axis.xyz);
                let norm = axis.length();
                if !norm.is_finite() || norm < 1e-12 {
                    return Err(UrdfLoadError::DegenerateAxis {
                        joint: joint.name.clone(),
                    });
                }
                let axis = axis / norm;
                let limit = &joint.limit;
                let (jkind, lower, upper) = match kind {
                    urdf_rs::JointType::Continuous => {
                        (JointKind::Continuous, f64::NEG_INFINITY, f64::INFINITY)
                    }
                    urdf_rs::JointType::Prismatic => {
                        (JointKind::Prismatic, limit.lower, limit.upper)
                    }
                    _ => (JointKind::Revolute, limit.lower, limit.upper),
                };
                if jkind != JointKind::Continuous {
                    if !lower.is_finite() || !upper.is_finite() {
                        return Err(UrdfLoadError::MalformedNumber {
                            element: format!("joint `{}` limit", joint.name),
                            message: format!("lower {lower} upper {upper} is not finite"),
                        });
                    }
                    if lower > upper {
                        return Err(UrdfLoadError::InvalidLimits {
                            joint: joint.name.clone(),
                            lower,
                            upper,
                        });
                    }
                }
                let velocity_limit = if limit.velocity.is_finite() && limit.velocity > 0.0 {
                    limit.velocity
                } else {
                    f64::INFINITY
                };
                let dof = self.joints.len();
                self.joints.push(Joint {
                    name: joint.name.clone(),
                    kind: jkind,
                    axis,
                    lower,
                    upper,
                    velocity_limit,
                    child: id,
                });
                dof_path.push(dof);
                if jkind == JointKind::Prismatic {
                    Motion::Prismatic { axis, dof }
                } else {
                    Motion::Revolute { axis, dof }
                }
            }
            other => {
                return Err(UrdfLoadError::UnsupportedJointType {
                    joint: joint.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        };
        self.links.push(Link {
            name: joint.child.link.clone(),
            parent: Some(parent),
            joint_name: Some(joint.name.clone()),
            collision: urdf_link
                .map(link_collision)
                .transpose()?
                .unwrap_or_default(),
            origin,
            origin_is_translation: rpy == [0.0; 3],
            motion,
            dof_path,
        });
        Ok(id)
    }

    /// Permutes the degrees of freedom into the given joint order.
    fn reorder_joints(&mut self, order: &[String]) -> Result<(), UrdfLoadError> {
        let mut new_of_old = vec![usize::MAX; self.joints.len()];
        for (new, name) in order.iter().enumerate() {
            let old = self
                .joints
                .iter()
                .position(|j| &j.name == name)
                .ok_or_else(|| UrdfLoadError::UnknownJoint {
                    joint: name.clone(),
                })?;
            if new_of_old[old] != usize::MAX {
                return Err(UrdfLoadError::JointCountMismatch {
                    expected: self.joints.len(),
                    found: order.len(),
                });
            }
            new_of_old[old] = new;
        }
        if order.len() != self.joints.len() {
            return Err(UrdfLoadError::JointCountMismatch {
                expected: self.joints.len(),
                found: order.len(),
            });
        }
        let mut joints = self.joints.clone();
        for (old, joint) in self.joints.drain(..).enumerate() {
            joints[new_of_old[old]] = joint;
        }
        self.joints = joints;
        for link in &mut self.links {
            for dof in &mut link.dof_path {
                *dof = new_of_old[*dof];
            }
            match &mut link.motion {
                Motion::Revolute { dof, .. } | Motion::Prismatic { dof, .. } => {
                    *dof = new_of_old[*dof];
                }
                Motion::Fixed => {}
            }
        }
        for chain in &mut self.chains {
            for dof in &mut chain.dofs {
                *dof = new_of_old[*dof];
            }
        }
        Ok(())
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

    /// Links in topological order; link 0 is the base.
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

fn link_collision(link: &urdf_rs::Link) -> Result<Vec<LinkCollision>, UrdfLoadError> {
    let mut out = Vec::new();
    for c in &link.collision {
        let bad = |what: &str| UrdfLoadError::MalformedNumber {
            element: format!("link `{}` collision", link.name),
            message: format!("{what} is not a finite positive number"),
        };
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        let geometry = match &c.geometry {
            urdf_rs::Geometry::Sphere { radius } if ok(*radius) => {
                LinkGeometry::Sphere { radius_m: *radius }
            }
            urdf_rs::Geometry::Cylinder { radius, length } if ok(*radius) && ok(*length) => {
                LinkGeometry::Cylinder {
                    radius_m: *radius,
                    length_m: *length,
                }
            }
            urdf_rs::Geometry::Capsule { radius, length } if ok(*radius) && ok(*length) => {
                LinkGeometry::Capsule {
                    radius_m: *radius,
                    length_m: *length,
                }
            }
            urdf_rs::Geometry::Box { size } if size.iter().all(|v| ok(*v)) => LinkGeometry::Box {
                half_extents_m: DVec3::from_array(**size) * 0.5,
            },
            urdf_rs::Geometry::Mesh { .. } => continue,
            _ => return Err(bad("a size")),
        };
        let xyz = *c.origin.xyz;
        let rpy = *c.origin.rpy;
        if xyz.iter().chain(rpy.iter()).any(|v| !v.is_finite()) {
            return Err(bad("the origin"));
        }
        out.push(LinkCollision {
            geometry,
            origin: Pose::from_xyz_rpy(xyz, rpy),
        });
    }
    Ok(out)
}

/// Sorts urdf-rs's parse errors into a malformed number or a plain parse error.
fn classify_parse_error(e: urdf_rs::UrdfError) -> UrdfLoadError {
    let message = e.to_string();
    let lower = message.to_lowercase();
    if lower.contains("float") || lower.contains("element count") || lower.contains("number") {
        UrdfLoadError::MalformedNumber {
            element: "<unknown>".into(),
            message,
        }
    } else {
        UrdfLoadError::Parse { message }
    }
}
