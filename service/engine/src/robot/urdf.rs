//! URDF import: parsing a URDF (urdf-rs) and building the [`RobotModel`] of the given chains
//! from it, with every malformed file, link or joint reported as a [`UrdfLoadError`].

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use glam::DVec3;

use super::error::UrdfLoadError;
use super::mesh::{MeshResolver, load_mesh_vertices};
use super::model::{
    Chain, ChainSpec, HeldJoint, Joint, JointKind, Link, LinkCollision, LinkGeometry, LinkId,
    Motion, RobotModel,
};
use super::pose::Pose;

impl RobotModel {
    /// Loads a URDF file and builds the tree of the given chains. Collision meshes are
    /// resolved from the file's folder and the package paths (see [`MeshResolver`]).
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
        let robot = urdf_rs::read_from_string(&text).map_err(classify_parse_error)?;
        let resolver = MeshResolver::from_env(path.parent());
        Self::from_urdf_with_meshes(&robot, &resolver, chains, joint_order)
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

    /// Builds the tree of the given chains from a parsed URDF, every joint outside the chains
    /// held at its default (see [`RobotModel::from_urdf_holding`]). Relative mesh paths are
    /// taken from the current directory (a URDF held in memory has no folder of its own); see
    /// [`RobotModel::from_urdf_with_meshes`] to give one.
    ///
    /// # Errors
    /// [`UrdfLoadError`] naming the link or joint at fault.
    pub fn from_urdf(
        robot: &urdf_rs::Robot,
        chains: &[ChainSpec],
        joint_order: Option<&[String]>,
    ) -> Result<Self, UrdfLoadError> {
        Self::from_urdf_with_meshes(robot, &MeshResolver::from_env(None), chains, joint_order)
    }

    /// Builds the tree of the given chains from a parsed URDF, its collision meshes found by
    /// `meshes`, every joint outside the chains held at its default.
    ///
    /// # Errors
    /// [`UrdfLoadError`] naming the link or joint at fault, or the mesh that cannot be loaded.
    pub fn from_urdf_with_meshes(
        robot: &urdf_rs::Robot,
        meshes: &MeshResolver,
        chains: &[ChainSpec],
        joint_order: Option<&[String]>,
    ) -> Result<Self, UrdfLoadError> {
        Self::from_urdf_holding(robot, meshes, chains, joint_order, &BTreeMap::new())
    }

    /// Builds the tree of the given chains from a parsed URDF, with the links beyond them, its
    /// collision meshes found by `meshes`.
    ///
    /// The model holds the links on the base-to-tip paths and, below them (see
    /// `robot/beyond.rs`): everything under a link that moves rigidly with a chain's tip
    /// (flange, tool, gripper body, fingers), and the side branches of the other chain links
    /// that hold no movable joint (a camera bracket). A movable joint off the chains is held
    /// at `held[name]` (rad or m), else at its mimicked joint's value times the multiplier plus
    /// the offset when it mimics a held joint, else at zero, clamped into its limits; it
    /// becomes a fixed transform, so the configuration vector is that of the chains alone.
    ///
    /// # Errors
    /// [`UrdfLoadError`] naming the link or joint at fault; for `held`, a joint that is not in
    /// the URDF, is on a chain, is outside the modelled links, or whose value is not finite or
    /// outside its limits; a mesh that cannot be loaded.
    pub fn from_urdf_holding(
        robot: &urdf_rs::Robot,
        meshes: &MeshResolver,
        chains: &[ChainSpec],
        joint_order: Option<&[String]>,
        held: &BTreeMap<String, f64>,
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

        let mut tree = Tree {
            links: vec![Link {
                name: base.into(),
                parent: None,
                joint_name: None,
                collision: link_collision(urdf_links[base], meshes)?,
                origin: Pose::IDENTITY,
                origin_is_translation: true,
                motion: Motion::Fixed,
                dof_path: Vec::new(),
            }],
            joints: Vec::new(),
            chains: Vec::new(),
            held: Vec::new(),
            meshes,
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
                        let id = tree.add_link(joint, urdf_links.get(child).copied())?;
                        index.insert(child.to_string(), id);
                        id
                    }
                };
                links.push(id);
            }
            let tip = *links.last().unwrap_or(&0);
            tree.chains.push(Chain {
                base: 0,
                tip,
                dofs: tree.links[tip].dof_path.clone(),
                links,
            });
        }

        super::beyond::add_links_beyond(&mut tree, robot, &mut index, held)?;
        if let Some(order) = joint_order {
            tree.reorder_joints(order)?;
        }
        Ok(RobotModel::from_parts(
            robot.name.clone(),
            tree.links,
            tree.joints,
            tree.chains,
            tree.held,
        ))
    }
}

/// The links, joints and chains of a model being built, in the model's own layout.
pub(super) struct Tree<'m> {
    pub(super) links: Vec<Link>,
    pub(super) joints: Vec<Joint>,
    pub(super) chains: Vec<Chain>,
    pub(super) held: Vec<HeldJoint>,
    /// Where the links' collision meshes are found.
    pub(super) meshes: &'m MeshResolver,
}

impl Tree<'_> {
    pub(super) fn add_link(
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
                let axis = unit_axis(joint)?;
                let limit = &joint.limit;
                let jkind = match kind {
                    urdf_rs::JointType::Continuous => JointKind::Continuous,
                    urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                    _ => JointKind::Revolute,
                };
                let (lower, upper) = position_limits(joint)?;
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
                .map(|l| link_collision(l, self.meshes))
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
}

/// The collision elements of `link`, its meshes loaded through `meshes`.
pub(super) fn link_collision(
    link: &urdf_rs::Link,
    meshes: &MeshResolver,
) -> Result<Vec<LinkCollision>, UrdfLoadError> {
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
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let path = meshes.resolve(&link.name, filename)?;
                let scale = scale.map_or([1.0; 3], |s| *s);
                let origin = Pose::from_xyz_rpy(*c.origin.xyz, *c.origin.rpy);
                if !origin.translation.is_finite() || !origin.rotation.is_finite() {
                    return Err(bad("the origin"));
                }
                let vertices_m = load_mesh_vertices(&link.name, &path, scale, &origin)?;
                LinkGeometry::Mesh { vertices_m, path }
            }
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

/// The unit axis of a movable joint.
pub(super) fn unit_axis(joint: &urdf_rs::Joint) -> Result<DVec3, UrdfLoadError> {
    let axis = DVec3::from_array(*joint.axis.xyz);
    let norm = axis.length();
    if !norm.is_finite() || norm < 1e-12 {
        return Err(UrdfLoadError::DegenerateAxis {
            joint: joint.name.clone(),
        });
    }
    Ok(axis / norm)
}

/// The position limits of a movable joint; a continuous joint has none (`-inf`, `+inf`).
pub(super) fn position_limits(joint: &urdf_rs::Joint) -> Result<(f64, f64), UrdfLoadError> {
    if matches!(joint.joint_type, urdf_rs::JointType::Continuous) {
        return Ok((f64::NEG_INFINITY, f64::INFINITY));
    }
    let (lower, upper) = (joint.limit.lower, joint.limit.upper);
    if !(lower.is_finite() && upper.is_finite()) {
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
    Ok((lower, upper))
}

/// Parses URDF text (urdf-rs), its errors sorted as [`UrdfLoadError`].
///
/// # Errors
/// [`UrdfLoadError::Parse`] or [`UrdfLoadError::MalformedNumber`].
pub(crate) fn parse_urdf(text: &str) -> Result<urdf_rs::Robot, UrdfLoadError> {
    urdf_rs::read_from_string(text).map_err(classify_parse_error)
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
