//! Independent collision and singularity checks of a configuration: the robot's exact URDF
//! collision geometry (cylinders, boxes, spheres; capsules only for links that have no
//! geometry) against the obstacles with parry's own queries, and the manipulability.

use cik_engine::glam::{DQuat, DVec3};
use cik_engine::{Kinematics, LinkCapsule, LinkGeometry, ObstacleShape, Pose, RobotModel};
use nalgebra::DMatrix;
use parry3d_f64::math::Pose as PPose;
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;

/// A piece of a link's geometry in the link frame.
struct LinkPart {
    link: usize,
    origin: Pose,
    shape: SharedShape,
}

/// Exact collision geometry of a robot.
pub struct Checker {
    parts: Vec<LinkPart>,
    /// Pairs of part indices checked for self-collision.
    self_pairs: Vec<(usize, usize)>,
    kin: Kinematics,
    tip: usize,
    jac: Vec<[f64; 6]>,
}

impl std::fmt::Debug for Checker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Checker({} parts)", self.parts.len())
    }
}

fn to_parry(p: &Pose) -> PPose {
    PPose::from_parts(p.translation, DQuat::from_mat3(&p.rotation).normalize())
}

/// The parry shape of an obstacle, in its own frame.
pub fn obstacle_shapes(shape: &ObstacleShape) -> Vec<SharedShape> {
    match shape {
        ObstacleShape::Sphere { radius_m } => vec![SharedShape::ball(*radius_m)],
        ObstacleShape::Box { half_extents_m: h } => vec![SharedShape::cuboid(h.x, h.y, h.z)],
        ObstacleShape::Capsule {
            half_length_m,
            radius_m,
        } => vec![SharedShape::capsule_z(*half_length_m, *radius_m)],
        ObstacleShape::Convex(parts) => parts
            .iter()
            .filter_map(|h| SharedShape::convex_hull(h.vertices()))
            .collect(),
    }
}

impl Checker {
    /// Geometry of `model`; `capsules` stand in for links without URDF geometry, and the
    /// self-collision pairs are the links of `capsule_pairs` (the solver's checked pairs).
    pub fn new(
        model: &RobotModel,
        capsules: &[LinkCapsule],
        capsule_pairs: &[(usize, usize)],
    ) -> Self {
        let mut parts = Vec::new();
        for (id, link) in model.links().iter().enumerate() {
            if link.collision.is_empty() {
                for c in capsules.iter().filter(|c| c.link == id) {
                    parts.push(LinkPart {
                        link: id,
                        origin: Pose::IDENTITY,
                        shape: SharedShape::capsule(c.a, c.b, c.radius_m),
                    });
                }
                continue;
            }
            for c in &link.collision {
                let shape = match c.geometry {
                    LinkGeometry::Sphere { radius_m } => SharedShape::ball(radius_m),
                    // parry's cylinders run along y, URDF's along z.
                    LinkGeometry::Cylinder { radius_m, length_m } => {
                        let s = SharedShape::cylinder(length_m * 0.5, radius_m);
                        let turn = Pose::from_quat(
                            DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2),
                            DVec3::ZERO,
                        );
                        parts.push(LinkPart {
                            link: id,
                            origin: c.origin.mul(&turn),
                            shape: s,
                        });
                        continue;
                    }
                    LinkGeometry::Capsule { radius_m, length_m } => {
                        SharedShape::capsule_z(length_m * 0.5, radius_m)
                    }
                    LinkGeometry::Box { half_extents_m: h } => SharedShape::cuboid(h.x, h.y, h.z),
                };
                parts.push(LinkPart {
                    link: id,
                    origin: c.origin,
                    shape,
                });
            }
        }
        let mut link_pairs: Vec<(usize, usize)> = capsule_pairs
            .iter()
            .map(|&(i, j)| {
                let (a, b) = (capsules[i].link, capsules[j].link);
                (a.min(b), a.max(b))
            })
            .collect();
        link_pairs.sort_unstable();
        link_pairs.dedup();
        let mut self_pairs = Vec::new();
        for (i, pi) in parts.iter().enumerate() {
            for (j, pj) in parts.iter().enumerate().skip(i + 1) {
                let key = (pi.link.min(pj.link), pi.link.max(pj.link));
                if pi.link != pj.link && link_pairs.binary_search(&key).is_ok() {
                    self_pairs.push((i, j));
                }
            }
        }
        let tip = model.chains()[0].tip;
        Self {
            parts,
            self_pairs,
            kin: Kinematics::new(model),
            tip,
            jac: vec![[0.0; 6]; model.dof()],
        }
    }

    /// Moves the robot to `q`.
    pub fn set(&mut self, model: &RobotModel, q: &[f64]) {
        let _ = self.kin.update(model, q);
    }

    /// Pose of the first chain's tip at the last [`Checker::set`].
    pub fn tip_pose(&self) -> Pose {
        *self.kin.link_pose(self.tip)
    }

    fn part_pose(&self, p: &LinkPart) -> PPose {
        to_parry(&self.kin.link_pose(p.link).mul(&p.origin))
    }

    /// Smallest distance (m, 0 when touching or overlapping) from the robot to the obstacles
    /// and whether any part intersects one.
    pub fn env(&self, obstacles: &[(Vec<SharedShape>, Pose)]) -> (f64, bool) {
        let mut best = f64::INFINITY;
        let mut hit = false;
        for part in &self.parts {
            let pp = self.part_pose(part);
            for (shapes, pose) in obstacles {
                let op = to_parry(pose);
                for s in shapes {
                    if let Ok(d) = query::distance(&pp, part.shape.as_ref(), &op, s.as_ref()) {
                        best = best.min(d.distance);
                        if d.distance <= 0.0 {
                            hit = true;
                        }
                    }
                }
            }
        }
        (best, hit)
    }

    /// Smallest distance between checked link pairs and whether any pair intersects.
    pub fn self_collision(&self) -> (f64, bool) {
        let mut best = f64::INFINITY;
        let mut hit = false;
        for &(i, j) in &self.self_pairs {
            let (a, b) = (&self.parts[i], &self.parts[j]);
            if let Ok(d) = query::distance(
                &self.part_pose(a),
                a.shape.as_ref(),
                &self.part_pose(b),
                b.shape.as_ref(),
            ) {
                best = best.min(d.distance);
                if d.distance <= 0.0 {
                    hit = true;
                }
            }
        }
        (best, hit)
    }

    /// Yoshikawa manipulability `sqrt(det(J J^T))` of the tip's 6 x n geometric Jacobian.
    pub fn manipulability(&mut self, model: &RobotModel) -> f64 {
        let tip = self.kin.link_pose(self.tip).translation;
        self.kin.jacobian(model, self.tip, tip, &mut self.jac);
        let n = self.jac.len();
        let j = DMatrix::from_fn(6, n, |r, c| self.jac[c][r]);
        let jjt = &j * j.transpose();
        jjt.determinant().max(0.0).sqrt()
    }
}
