//! Independent collision and singularity checks of a configuration: the robot's exact URDF
//! collision geometry (cylinders, boxes, spheres; capsules only for links that have no
//! geometry) against the obstacles with parry's own queries, and the manipulability.

use cik_engine::glam::{DQuat, DVec3};
use cik_engine::{Kinematics, LinkGeometry, Objective, ObstacleShape, Pose, RobotModel};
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
        // parry's cylinder lies along y: a quarter turn about x lays it along z.
        ObstacleShape::Cylinder {
            half_height_m,
            radius_m,
        } => vec![SharedShape::compound(vec![(
            PPose::from_parts(
                DVec3::ZERO,
                DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2),
            ),
            SharedShape::cylinder(*half_height_m, *radius_m),
        )])],
        ObstacleShape::Convex(parts) => parts
            .iter()
            .filter_map(|h| SharedShape::convex_hull(h.vertices()))
            .collect(),
    }
}

impl Checker {
    /// Geometry of `model`; the capsules of `objective` stand in for links without URDF
    /// geometry, and the self-collision pairs are the links of the pairs it checks.
    pub fn new(model: &RobotModel, objective: &Objective) -> Self {
        let (capsules, capsule_pairs) = (objective.capsules(), objective.self_pairs());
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
                let shape = match &c.geometry {
                    LinkGeometry::Sphere { radius_m } => SharedShape::ball(*radius_m),
                    // parry's cylinders run along y, URDF's along z.
                    LinkGeometry::Cylinder { radius_m, length_m } => {
                        let s = SharedShape::cylinder(length_m * 0.5, *radius_m);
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
                        SharedShape::capsule_z(length_m * 0.5, *radius_m)
                    }
                    LinkGeometry::Box { half_extents_m: h } => SharedShape::cuboid(h.x, h.y, h.z),
                    // The vertices are in the link frame already; the mesh's convex hull.
                    LinkGeometry::Mesh { vertices_m, .. } => {
                        if let Some(hull) = SharedShape::convex_hull(vertices_m) {
                            parts.push(LinkPart {
                                link: id,
                                origin: Pose::IDENTITY,
                                shape: hull,
                            });
                        }
                        continue;
                    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use cik_engine::glam::DMat3;
    use cik_engine::{Robot, Solver, SolverSettings};

    /// The ur5, its solver (for the capsules) and a checker at the start configuration.
    fn ur5() -> (Robot, Solver, Checker) {
        let robot = Robot::from_dir(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ur5"),
        )
        .unwrap();
        let solver = Solver::for_robot(&robot, SolverSettings::default()).unwrap();
        let mut c = Checker::new(&robot.model, solver.objective());
        c.set(&robot.model, &robot.config.start);
        (robot, solver, c)
    }

    #[test]
    fn a_sphere_on_a_link_is_a_collision_and_a_far_one_is_not() {
        let (robot, solver, c) = ur5();
        let tip = c.tip_pose().translation;
        let sphere = |at: DVec3, r: f64| {
            (
                obstacle_shapes(&ObstacleShape::Sphere { radius_m: r }),
                Pose::new(DMat3::IDENTITY, at),
            )
        };
        let (d, hit) = c.env(&[sphere(tip, 0.02)]);
        assert!(hit && d == 0.0, "a sphere at the tip: {d}");
        let (d, hit) = c.env(&[sphere(DVec3::new(5.0, 5.0, 5.0), 0.1)]);
        assert!(!hit && d > 4.0, "a far sphere: {d}");
        // The exact geometry sits inside the solver's capsules: never closer than they say.
        let near = tip + DVec3::new(0.0, 0.0, 0.25);
        let (exact, _) = c.env(&[sphere(near, 0.05)]);
        let mut kin = Kinematics::new(&robot.model);
        kin.update(&robot.model, &robot.config.start).unwrap();
        let capsule = solver
            .objective()
            .capsules()
            .iter()
            .map(|cap| {
                let (a, b) = cap.world_segment(kin.link_pose(cap.link));
                let (_, p) = cik_engine::closest_on_segment(a, b, near);
                p.distance(near) - cap.radius_m - 0.05
            })
            .fold(f64::INFINITY, f64::min);
        assert!(exact + 1e-9 >= capsule, "exact {exact} < capsule {capsule}");
        assert!(
            exact - capsule < 0.05,
            "exact {exact} far from capsule {capsule}"
        );
    }

    #[test]
    fn the_start_is_free_of_self_collision_and_folding_the_arm_is_not() {
        let (robot, _solver, mut c) = ur5();
        assert!(!c.self_collision().1, "the start configuration is free");
        assert!(c.manipulability(&robot.model) > 0.0);
        // Elbow folded all the way back: the forearm lies on the upper arm.
        let mut q = robot.config.start.clone();
        q[2] = std::f64::consts::PI;
        c.set(&robot.model, &q);
        assert!(c.self_collision().1, "a folded elbow must collide");
    }
}
