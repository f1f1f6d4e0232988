//! Cluttered cells of `cik-bench solve` (`shelf`, `tabletop`, `cage`): fixed obstacles of
//! boxes and cylinders placed around the robot's starting tip pose, each with a goal path of
//! its own that passes a few centimetres from them. The shelf also serves the pick problems of
//! `cik-bench escape` (`pick.rs`), which place it beside the robot.
//!
//! Every cell is written in the frame of the starting tip: origin at the tip, x along the
//! base's x (both ur5 and sawyer start with the tool pointing along +x), z up. The goal keeps
//! the starting orientation; only its position moves, along a closed loop of `period` solves.

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{EeGoal, Obstacle, ObstacleShape, Pose, TouchLinks};

/// Which cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellKind {
    /// A bookcase of boards in front of the tool; the goal reaches between two boards.
    Shelf,
    /// A table with five boxes and five cylinders around the loop the tool traces above it.
    Tabletop,
    /// Vertical bars in front of and beside the tool, rails across them.
    Cage,
}

/// A cell: its obstacles and its goal path.
pub struct Cell {
    kind: CellKind,
    start: Pose,
    period: f64,
    /// Least and greatest y (base frame, m) of the link frames at the start, so that walls
    /// beside the arm clear an arm offset sideways (the sawyer's elbow).
    arm_y_m: (f64, f64),
}

fn board(id: u32, centre: DVec3, half_extents_m: DVec3) -> Obstacle {
    Obstacle {
        id,
        shape: ObstacleShape::Box { half_extents_m },
        pose: Pose::new(DMat3::IDENTITY, centre),
        padding_m: 0.0,
        touch_links: TouchLinks::NONE,
    }
}

fn cylinder(
    id: u32,
    centre: DVec3,
    rotation: DMat3,
    half_height_m: f64,
    radius_m: f64,
) -> Obstacle {
    Obstacle {
        id,
        shape: ObstacleShape::Cylinder {
            half_height_m,
            radius_m,
        },
        pose: Pose::new(rotation, centre),
        padding_m: 0.0,
        touch_links: TouchLinks::NONE,
    }
}

impl Cell {
    /// The cell `kind` around the tip pose `start`, its loop `period` solves long, for an arm
    /// whose link frames are at `link_origins` (base frame) at the start.
    pub fn new(kind: CellKind, start: Pose, period: f64, link_origins: &[DVec3]) -> Self {
        let arm_y_m = link_origins
            .iter()
            .fold((start.translation.y, start.translation.y), |(lo, hi), p| {
                (lo.min(p.y), hi.max(p.y))
            });
        Self {
            kind,
            start,
            period,
            arm_y_m,
        }
    }

    /// The name used by `--scene`.
    pub fn name(&self) -> &'static str {
        match self.kind {
            CellKind::Shelf => "shelf",
            CellKind::Tabletop => "tabletop",
            CellKind::Cage => "cage",
        }
    }

    /// The path's offset from the starting tip at phase `t` (rad).
    fn offset(&self, t: f64) -> DVec3 {
        match self.kind {
            // In 20 cm between the boards and back, sweeping 15 cm sideways, dipping 3 cm
            // toward the lower board.
            CellKind::Shelf => DVec3::new(
                0.10 * (1.0 - t.cos()),
                0.15 * t.sin(),
                -0.03 * (2.0 * t).sin(),
            ),
            // A loop 24 x 36 cm above the table, 4 cm lower at its sides.
            CellKind::Tabletop => DVec3::new(
                0.12 * (1.0 - t.cos()),
                0.18 * t.sin(),
                -0.02 * (1.0 - (2.0 * t).cos()),
            ),
            // Toward the front bars and along them, up and down between the rails.
            CellKind::Cage => DVec3::new(
                0.06 * (1.0 - t.cos()),
                0.25 * t.sin(),
                0.08 * (2.0 * t).sin(),
            ),
        }
    }

    /// The goal at solve `k` (k = 0 is the starting tip pose).
    pub fn goal(&self, k: usize) -> EeGoal {
        let t = std::f64::consts::TAU * k as f64 / self.period;
        EeGoal::absolute(
            self.start.translation + self.offset(t),
            DQuat::from_mat3(&self.start.rotation),
        )
    }

    /// The obstacles, ids from 0, in the robot's base frame.
    pub fn obstacles(&self) -> Vec<Obstacle> {
        let p0 = self.start.translation;
        let at = |x: f64, y: f64, z: f64| p0 + DVec3::new(x, y, z);
        let mut out = Vec::new();
        match self.kind {
            CellKind::Shelf => {
                // 70 cm wide, 35 cm deep, its front 2 cm beyond the tip; 2 cm boards.
                let (front, depth, half_width) = (0.02, 0.35, 0.35);
                let xc = front + depth * 0.5;
                let boards = [-0.40, -0.10, 0.22, 0.52];
                for z in boards {
                    let id = out.len() as u32;
                    out.push(board(
                        id,
                        at(xc, 0.0, z),
                        DVec3::new(depth * 0.5, half_width, 0.01),
                    ));
                }
                let (bottom, top) = (boards[0] - 0.01, boards[3] + 0.01);
                let (zc, half_height) = ((bottom + top) * 0.5, (top - bottom) * 0.5);
                for side in [-1.0, 1.0] {
                    let id = out.len() as u32;
                    out.push(board(
                        id,
                        at(xc, side * (half_width + 0.01), zc),
                        DVec3::new(depth * 0.5, 0.01, half_height),
                    ));
                }
                let id = out.len() as u32;
                out.push(board(
                    id,
                    at(front + depth + 0.01, 0.0, zc),
                    DVec3::new(0.01, half_width + 0.02, half_height),
                ));
            }
            CellKind::Tabletop => {
                // A 70 x 100 cm table, its top 13 cm below the tip, on four legs to z = 0.
                let top_z = -0.13;
                let (xc, hx, hy) = (0.12, 0.35, 0.5);
                out.push(board(
                    0,
                    at(xc, 0.0, top_z - 0.02),
                    DVec3::new(hx, hy, 0.02),
                ));
                let leg_top = p0.z + top_z - 0.04;
                if leg_top > 0.0 {
                    for (sx, sy) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
                        let id = out.len() as u32;
                        let c = DVec3::new(
                            p0.x + xc + sx * (hx - 0.03),
                            p0.y + sy * (hy - 0.03),
                            leg_top * 0.5,
                        );
                        out.push(board(id, c, DVec3::new(0.025, 0.025, leg_top * 0.5)));
                    }
                }
                // Ten objects outside the loop, each 8-11 cm beyond it (plus its own size)
                // at its phase; none behind the tip's start, where the wrist hangs.
                for i in 0..10 {
                    let t = std::f64::consts::PI * (0.35 + 1.3 * i as f64 / 9.0);
                    let on_path = self.offset(t);
                    // Outward normal of the loop in the plane of the table.
                    let tangent = DVec3::new(0.12 * t.sin(), 0.18 * t.cos(), 0.0);
                    let normal = DVec3::new(tangent.y, -tangent.x, 0.0).normalize();
                    let normal = if normal.dot(DVec3::new(on_path.x - 0.12, on_path.y, 0.0)) < 0.0 {
                        -normal
                    } else {
                        normal
                    };
                    let size = 0.025 + 0.005 * (i % 3) as f64;
                    let height = 0.08 + 0.03 * (i % 4) as f64;
                    let gap = if i % 2 == 0 { 0.08 } else { 0.11 };
                    let xy = DVec3::new(on_path.x, on_path.y, 0.0) + normal * (gap + size);
                    let centre = at(xy.x, xy.y, top_z + height * 0.5);
                    let id = out.len() as u32;
                    if i % 2 == 0 {
                        let yaw = DMat3::from_rotation_z(0.4 * i as f64);
                        let mut o = board(id, centre, DVec3::new(size, size * 1.2, height * 0.5));
                        o.pose = Pose::new(yaw, centre);
                        out.push(o);
                    } else {
                        out.push(cylinder(id, centre, DMat3::IDENTITY, height * 0.5, size));
                    }
                }
            }
            CellKind::Cage => {
                // Front wall of bars 17 cm ahead of the tip; side walls 12 cm beyond both the
                // arm and the path's sideways reach; rails across the front below and above
                // the tip and along the top of the side walls.
                let (front, bottom, top, r) = (0.17, -0.35, 0.45, 0.015);
                let reach = 0.25;
                let y0 = p0.y;
                let left = self.arm_y_m.0.min(y0 - reach) - 0.12 - y0;
                let right = self.arm_y_m.1.max(y0 + reach) + 0.12 - y0;
                let (zc, half_height) = ((bottom + top) * 0.5, (top - bottom) * 0.5);
                for j in 0..8 {
                    let y = left + (right - left) * (j as f64 + 0.5) / 8.0;
                    let id = out.len() as u32;
                    out.push(cylinder(
                        id,
                        at(front, y, zc),
                        DMat3::IDENTITY,
                        half_height,
                        r,
                    ));
                }
                for y in [left, right] {
                    for x in [-0.30, -0.10, 0.10] {
                        let id = out.len() as u32;
                        out.push(cylinder(id, at(x, y, zc), DMat3::IDENTITY, half_height, r));
                    }
                }
                let across = DMat3::from_rotation_x(std::f64::consts::FRAC_PI_2);
                for z in [-0.18, top] {
                    let id = out.len() as u32;
                    let c = at(front, (left + right) * 0.5, z);
                    out.push(cylinder(id, c, across, (right - left) * 0.5, r));
                }
                for y in [left, right] {
                    let id = out.len() as u32;
                    out.push(board(id, at(-0.10, y, top), DVec3::new(0.27, r, r)));
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cik_engine::{Kinematics, Robot, Solver, SolverSettings};

    /// Every cell leaves the starting configuration clear of its obstacles but within 30 cm of
    /// one, and its goal loop starts at the starting tip and closes; the run itself (clearance
    /// and collisions along the path) is the benchmark's to report.
    #[test]
    fn every_cell_leaves_the_start_clear_and_its_path_starts_at_the_tip() {
        for name in ["ur5", "sawyer"] {
            let robot = Robot::load(name, &crate::robot_search_path()).unwrap();
            for kind in [CellKind::Shelf, CellKind::Tabletop, CellKind::Cage] {
                let mut settings = SolverSettings::default();
                settings.scene.capacity = 64;
                let mut solver = Solver::for_robot(&robot, settings).unwrap();
                let start = *solver.start_pose(0);
                let mut kin = Kinematics::new(solver.model());
                kin.update(solver.model(), &robot.config.start).unwrap();
                let origins: Vec<DVec3> = (0..solver.model().links().len())
                    .map(|l| kin.link_pose(l).translation)
                    .collect();
                let cell = Cell::new(kind, start, 400.0, &origins);
                for o in cell.obstacles() {
                    solver.scene_mut().add(o).unwrap();
                }
                solver.scene_mut().update(&kin);
                let clear = solver.scene().min_distance_m();
                assert!(
                    clear > 0.02 && clear < 0.3,
                    "{name} {}: {clear} m clear at the start",
                    cell.name()
                );
                assert!(
                    (cell.goal(0).position_m - start.translation).length() < 1e-12,
                    "{name} {}: the path starts elsewhere",
                    cell.name()
                );
                // The loop closes.
                let end = cell.goal(400).position_m;
                assert!((end - start.translation).length() < 1e-9);
            }
        }
    }
}
