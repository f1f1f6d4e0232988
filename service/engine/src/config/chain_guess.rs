//! The chain of a bare URDF when none is given: the base is the tree's root and the tip the
//! last moving link of the arm, told from the tree's structure alone (never from names).
//!
//! The rule: count the movable joints on the path from the base to every link, not counting
//! gripper branches: a joint whose own motion and every motion below it are prismatic or
//! mimic joints (fingers) leaves the arm. The tip is the child of the last counted joint on
//! the longest such path: the arm's last moving link (UR5: `wrist_3_link`; Panda:
//! `panda_link7`). Its fixed children (flange, `tool0`, a TCP frame) and the gripper come
//! along as links beyond the tip. Two different links at the same greatest count (two arms)
//! are ambiguous: the caller names the candidates and asks for the tip.

use std::collections::HashMap;

/// The only root of the URDF tree, or the roots found.
pub(super) fn root(robot: &urdf_rs::Robot) -> Result<String, Vec<String>> {
    let roots: Vec<String> = robot
        .links
        .iter()
        .filter(|l| !robot.joints.iter().any(|j| j.child.link == l.name))
        .map(|l| l.name.clone())
        .collect();
    match roots.as_slice() {
        [one] => Ok(one.clone()),
        _ => Err(roots),
    }
}

/// The arm's tip below `base` (see the module doc), or why there is none: `Err(candidates)`
/// with the tied links, empty when no movable joint lies below the base.
pub(super) fn arm_tip(robot: &urdf_rs::Robot, base: &str) -> Result<String, Vec<String>> {
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    let below = |link: &str| children.get(link).map_or(&[][..], Vec::as_slice);
    // Depth first from the base, counting arm joints; `visited` guards against cycles.
    let mut best: (usize, Vec<String>) = (0, Vec::new());
    let mut stack: Vec<(&str, usize)> = vec![(base, 0)];
    let mut visited = 0usize;
    while let Some((link, count)) = stack.pop() {
        visited += 1;
        if visited > robot.links.len() + 1 {
            break;
        }
        for &j in below(link) {
            let counted = moves(j) && !is_gripper_branch(j, &below);
            let count = count + usize::from(counted);
            if counted {
                if count > best.0 {
                    best = (count, Vec::new());
                }
                if count == best.0 && !best.1.contains(&j.child.link) {
                    best.1.push(j.child.link.clone());
                }
            }
            stack.push((j.child.link.as_str(), count));
        }
    }
    match best.1.as_slice() {
        [one] => Ok(one.clone()),
        _ => Err(best.1),
    }
}

fn moves(j: &urdf_rs::Joint) -> bool {
    !matches!(j.joint_type, urdf_rs::JointType::Fixed)
}

/// Whether every motion at and below `joint` is a prismatic or mimic joint (a gripper).
fn is_gripper_branch<'a>(
    joint: &'a urdf_rs::Joint,
    below: &impl Fn(&str) -> &'a [&'a urdf_rs::Joint],
) -> bool {
    let mut stack = vec![joint];
    let mut seen = 0usize;
    while let Some(j) = stack.pop() {
        seen += 1;
        if seen > 100_000 {
            return false;
        }
        let finger = matches!(j.joint_type, urdf_rs::JointType::Prismatic) || j.mimic.is_some();
        if moves(j) && !finger {
            return false;
        }
        stack.extend(below(j.child.link.as_str()).iter().copied());
    }
    true
}
