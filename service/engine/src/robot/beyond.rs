//! Links beyond the chains: which subtrees below the chain links the model carries (tools,
//! grippers, brackets), and the joints off the chains held as fixed transforms.
//!
//! The rule: below every link that moves rigidly with a chain's tip (the tip and the links
//! between its last movable joint and it), the whole subtree, fingers and all; below any other
//! chain link (the base included), a side branch only when it holds no movable joint (a camera
//! bracket, a base plate). A side branch with movable joints off the arm is another limb (a
//! humanoid's other arm, its head): its held posture would be a guess, so it is left out. Links
//! that are not below a chain link at all (above the base) are never in the model.

use std::collections::{BTreeMap, HashMap, HashSet};

use glam::{DMat3, DVec3};

use super::error::UrdfLoadError;
use super::model::{HeldJoint, LinkId};
use super::pose::Pose;
use super::urdf::{Tree, position_limits, unit_axis};

/// Mimic chains longer than this are cut (a cycle of mimics is malformed).
const MAX_MIMIC_DEPTH: usize = 16;

/// Adds the links beyond the chains to `tree` (see the module doc) and checks `held` against
/// the joints that ended up held.
pub(super) fn add_links_beyond(
    tree: &mut Tree,
    robot: &urdf_rs::Robot,
    index: &mut HashMap<String, LinkId>,
    held: &BTreeMap<String, f64>,
) -> Result<(), UrdfLoadError> {
    let joints: HashMap<&str, &urdf_rs::Joint> =
        robot.joints.iter().map(|j| (j.name.as_str(), j)).collect();
    let chain_joints: Vec<String> = tree.joints.iter().map(|j| j.name.clone()).collect();
    let on_chain: HashSet<&str> = chain_joints.iter().map(String::as_str).collect();
    for name in held.keys() {
        if !joints.contains_key(name.as_str()) {
            return Err(UrdfLoadError::HeldJointUnknown {
                joint: name.clone(),
            });
        }
        if on_chain.contains(name.as_str()) {
            return Err(UrdfLoadError::HeldJointOnChain {
                joint: name.clone(),
            });
        }
    }
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    let urdf_links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let rigid_with_tip: HashSet<LinkId> = tree
        .chains
        .iter()
        .flat_map(|c| {
            let tip_dofs = &tree.links[c.tip].dof_path;
            c.links
                .iter()
                .copied()
                .filter(|&l| tree.links[l].dof_path == *tip_dofs)
                .collect::<Vec<_>>()
        })
        .collect();

    let chain_link_count = tree.links.len();
    let mut stack: Vec<&urdf_rs::Joint> = Vec::new();
    for id in 0..chain_link_count {
        let name = tree.links[id].name.clone();
        for &j in children.get(name.as_str()).map_or(&[][..], Vec::as_slice) {
            if index.contains_key(&j.child.link) {
                continue;
            }
            if rigid_with_tip.contains(&id) || !has_movable(j, &children) {
                stack.push(j);
            }
        }
        // Depth first, each subtree in URDF order, parents before children.
        stack.reverse();
        while let Some(j) = stack.pop() {
            if index.contains_key(&j.child.link) {
                continue;
            }
            let id = add_held(tree, j, &joints, &on_chain, held, &urdf_links)?;
            index.insert(j.child.link.clone(), id);
            let below = children
                .get(j.child.link.as_str())
                .map_or(&[][..], Vec::as_slice);
            stack.extend(below.iter().rev().copied());
        }
    }
    if let Some(name) = held
        .keys()
        .find(|n| !tree.held.iter().any(|h| &h.name == *n))
    {
        return Err(UrdfLoadError::HeldJointNotModelled {
            joint: name.clone(),
        });
    }
    Ok(())
}

/// Whether `joint` or any joint below it moves.
fn has_movable(joint: &urdf_rs::Joint, children: &HashMap<&str, Vec<&urdf_rs::Joint>>) -> bool {
    let mut stack = vec![joint];
    let mut seen = 0usize;
    while let Some(j) = stack.pop() {
        seen += 1;
        if !matches!(j.joint_type, urdf_rs::JointType::Fixed) || seen > 100_000 {
            return true;
        }
        if let Some(c) = children.get(j.child.link.as_str()) {
            stack.extend(c.iter().copied());
        }
    }
    false
}

/// Adds the child link of `joint` (off the chains) as rigidly attached to its parent: a
/// movable joint at its held value, any other kind at its origin.
fn add_held(
    tree: &mut Tree,
    joint: &urdf_rs::Joint,
    joints: &HashMap<&str, &urdf_rs::Joint>,
    on_chain: &HashSet<&str>,
    held: &BTreeMap<String, f64>,
    urdf_links: &HashMap<&str, &urdf_rs::Link>,
) -> Result<LinkId, UrdfLoadError> {
    let mut fixed = joint.clone();
    fixed.joint_type = urdf_rs::JointType::Fixed;
    let id = tree.add_link(&fixed, urdf_links.get(joint.child.link.as_str()).copied())?;
    let motion = match joint.joint_type {
        urdf_rs::JointType::Revolute
        | urdf_rs::JointType::Continuous
        | urdf_rs::JointType::Prismatic => {
            let axis = unit_axis(joint)?;
            let value = match held.get(&joint.name) {
                Some(&v) => {
                    let (lower, upper) = position_limits(joint)?;
                    if !(v.is_finite() && lower <= v && v <= upper) {
                        return Err(UrdfLoadError::HeldJointValue {
                            joint: joint.name.clone(),
                            value: v,
                            lower,
                            upper,
                        });
                    }
                    v
                }
                None => default_value(joint, joints, on_chain, held, 0)?,
            };
            tree.held.push(HeldJoint {
                name: joint.name.clone(),
                value,
                child: id,
            });
            if matches!(joint.joint_type, urdf_rs::JointType::Prismatic) {
                Pose::new(DMat3::IDENTITY, axis * value)
            } else {
                Pose::new(DMat3::from_axis_angle(axis, value), DVec3::ZERO)
            }
        }
        // Floating and planar joints off the chains stay at their origin.
        _ => Pose::IDENTITY,
    };
    let link = &mut tree.links[id];
    link.origin = link.origin.mul(&motion);
    link.origin_is_translation = link.origin.rotation == DMat3::IDENTITY;
    Ok(id)
}

/// The held value of a joint not given in `held`: its mimicked joint's (when that one is off
/// the chains too) times the multiplier plus the offset, else zero; clamped into its limits.
fn default_value(
    joint: &urdf_rs::Joint,
    joints: &HashMap<&str, &urdf_rs::Joint>,
    on_chain: &HashSet<&str>,
    held: &BTreeMap<String, f64>,
    depth: usize,
) -> Result<f64, UrdfLoadError> {
    let (lower, upper) = position_limits(joint)?;
    let mimicked = joint
        .mimic
        .as_ref()
        .filter(|m| depth < MAX_MIMIC_DEPTH && !on_chain.contains(m.joint.as_str()))
        .and_then(|m| joints.get(m.joint.as_str()).map(|j| (m, *j)));
    let value = match mimicked {
        Some((m, source)) => {
            let v = match held.get(&source.name) {
                Some(&v) => v,
                None => default_value(source, joints, on_chain, held, depth + 1)?,
            };
            let v = m.multiplier.unwrap_or(1.0) * v + m.offset.unwrap_or(0.0);
            if v.is_finite() { v } else { 0.0 }
        }
        None => 0.0,
    };
    Ok(value.clamp(lower, upper))
}
