//! Pick problems of `cik-bench escape`: a cell (the bookcase of `cell.rs`, a box open at the
//! top, a cage of bars) placed at a seeded spot beside the robot, the arm starting outside it,
//! a pick pose inside it that has a collision-free IK, and the straight goal line from the
//! starting tip pose to the pick pose, as a user would send it.
//!
//! Every cell is built in a frame of its own, `L`: x points away from the robot's base axis
//! (into the cell), z up, the origin on the base axis's side of the cell. `L` sits at an
//! azimuth about the base's z axis; the pick's tool points along `L`'s x (shelf, cage) or
//! straight down (box), turned from the starting orientation (both ur5 and sawyer start with
//! the tool along the base's +x).

use anyhow::Context;
use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{
    EscapeSettings, Kinematics, Obstacle, ObstacleShape, PlanningWorld, Pose, Robot, Solver,
    SolverSettings, TouchLinks, collision_free_ik,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::cell::{Cell, CellKind};

/// Which cell a pick problem is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PickCell {
    /// `cell.rs`'s bookcase (four boards, sides, a back), its open front toward the base;
    /// the pick between two boards.
    Shelf,
    /// A box open at the top on the floor beside the robot; the tool reaches down into it.
    Box,
    /// A cage of vertical bars on a plate, a door in its front; the pick behind it.
    Cage,
}

impl PickCell {
    pub const ALL: [Self; 3] = [Self::Shelf, Self::Box, Self::Cage];

    pub fn name(self) -> &'static str {
        match self {
            Self::Shelf => "shelf",
            Self::Box => "box",
            Self::Cage => "cage",
        }
    }
}

/// Most candidates drawn for one problem before giving up.
const MAX_CANDIDATES: u32 = 400;

/// Descents the pick's collision-free IK tries (the planner's default when the problems were
/// first drawn; fixed so that a change of the planner's own does not change the problems).
const PICK_IK_ATTEMPTS: usize = 80;

/// Why candidates were drawn again.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Regenerated {
    /// The starting tip was inside the cell's bounds (the problem starts outside the cell).
    pub start_inside: u32,
    /// The starting configuration touched the cell (or sat within the planner's margin).
    pub start_in_collision: u32,
    /// The planner's IK found no collision-free configuration at the pick pose.
    pub no_collision_free_ik: u32,
}

/// One problem.
#[derive(Debug, Clone)]
pub struct PickProblem {
    pub cell: PickCell,
    pub seed: u64,
    /// The cell's obstacles, base frame, ids from 0.
    pub obstacles: Vec<Obstacle>,
    /// The tip pose at the starting configuration.
    pub start: (DVec3, DQuat),
    /// The pick pose.
    pub pick: (DVec3, DQuat),
    /// The collision-free configuration the planner's IK found at the pick pose.
    pub pick_q: Vec<f64>,
    /// Candidates drawn again before this one.
    pub regenerated: Regenerated,
    /// The cell's frame `L` in the base frame, and the corners of the box the cell fills in
    /// `L`.
    pub frame: Pose,
    pub bounds_m: (DVec3, DVec3),
}

impl PickProblem {
    /// Whether `p` (base frame) is inside the box the cell fills.
    pub fn inside_cell(&self, p: DVec3) -> bool {
        inside(&self.frame, self.bounds_m, p)
    }
}

/// Whether `p` (base frame) is inside the box `bounds_m` of the frame `frame`.
fn inside(frame: &Pose, bounds_m: (DVec3, DVec3), p: DVec3) -> bool {
    let local = frame.rotation.transpose() * (p - frame.translation);
    local.cmpge(bounds_m.0).all() && local.cmple(bounds_m.1).all()
}

/// Speed of the goal along its line (m/s), and the slowest turn of its orientation (rad/s).
const LINE_SPEED_M_S: f64 = 0.25;
const TURN_RAD_S: f64 = 1.0;

impl PickProblem {
    /// How long the goal takes from the start pose to the pick pose (s).
    pub fn move_s(&self) -> f64 {
        let d = (self.pick.0 - self.start.0).length();
        let a = self.start.1.angle_between(self.pick.1);
        (d / LINE_SPEED_M_S).max(a / TURN_RAD_S).max(1.0)
    }

    /// The goal at time `t_s`: along the straight line (and the shortest turn) from the start
    /// pose to the pick pose in `move_s`, then the pick pose.
    pub fn goal_at(&self, t_s: f64) -> (DVec3, DQuat) {
        let f = (t_s / self.move_s()).clamp(0.0, 1.0);
        (
            self.start.0.lerp(self.pick.0, f),
            self.start.1.slerp(self.pick.1, f).normalize(),
        )
    }
}

fn board(centre: DVec3, half_extents_m: DVec3) -> Obstacle {
    Obstacle {
        id: 0,
        shape: ObstacleShape::Box { half_extents_m },
        pose: Pose::new(DMat3::IDENTITY, centre),
        padding_m: 0.0,
        touch_links: TouchLinks::NONE,
    }
}

fn bar(centre: DVec3, rotation: DMat3, half_height_m: f64) -> Obstacle {
    Obstacle {
        id: 0,
        shape: ObstacleShape::Cylinder {
            half_height_m,
            radius_m: 0.012,
        },
        pose: Pose::new(rotation, centre),
        padding_m: 0.0,
        touch_links: TouchLinks::NONE,
    }
}

/// A candidate in the cell's frame: obstacles, the pick position, and whether the tool points
/// down (else along `L`'s x).
struct Candidate {
    obstacles: Vec<Obstacle>,
    pick_m: DVec3,
    tool_down: bool,
    /// Corners of the box the cell fills (in `L`).
    bounds_m: (DVec3, DVec3),
}

fn shelf(rng: &mut ChaCha8Rng) -> Candidate {
    // cell.rs's bookcase has its front 2 cm beyond its anchor and boards at -0.40, -0.10,
    // 0.22 and 0.52 m from it; the anchor's height puts the lower boards within reach.
    let z = rng.random_range(0.30..0.45);
    let anchor = Pose::new(DMat3::IDENTITY, DVec3::new(-0.02, 0.0, z));
    let obstacles = Cell::new(CellKind::Shelf, anchor, 1.0, &[]).obstacles();
    // The two lower compartments.
    let (lo, hi) = if rng.random_bool(0.5) {
        (-0.39, -0.11)
    } else {
        (-0.09, 0.21)
    };
    let pick_m = DVec3::new(
        rng.random_range(0.06..0.16),
        rng.random_range(-0.2..0.2),
        z + 0.5 * (lo + hi) + rng.random_range(-0.03..0.03),
    );
    Candidate {
        obstacles,
        pick_m,
        tool_down: false,
        bounds_m: (
            DVec3::new(0.0, -0.37, z - 0.41),
            DVec3::new(0.39, 0.37, z + 0.53),
        ),
    }
}

fn open_box(rng: &mut ChaCha8Rng) -> Candidate {
    let (hx, hy) = (rng.random_range(0.14..0.18), rng.random_range(0.14..0.18));
    let (height, t) = (0.2, 0.01);
    let floor = rng.random_range(-0.05..0.12);
    let xc = hx + t;
    let zc = floor + 0.5 * height;
    let obstacles = vec![
        board(
            DVec3::new(xc, 0.0, floor - t),
            DVec3::new(hx + 2.0 * t, hy + 2.0 * t, t),
        ),
        board(
            DVec3::new(xc - hx - t, 0.0, zc),
            DVec3::new(t, hy + 2.0 * t, 0.5 * height),
        ),
        board(
            DVec3::new(xc + hx + t, 0.0, zc),
            DVec3::new(t, hy + 2.0 * t, 0.5 * height),
        ),
        board(DVec3::new(xc, -hy - t, zc), DVec3::new(hx, t, 0.5 * height)),
        board(DVec3::new(xc, hy + t, zc), DVec3::new(hx, t, 0.5 * height)),
    ];
    let pick_m = DVec3::new(
        xc + rng.random_range(-0.05..0.05),
        rng.random_range(-0.05..0.05),
        floor + rng.random_range(0.07..0.11),
    );
    Candidate {
        obstacles,
        pick_m,
        tool_down: true,
        bounds_m: (
            DVec3::new(0.0, -hy - 2.0 * t, floor - 2.0 * t),
            DVec3::new(2.0 * (hx + 2.0 * t), hy + 2.0 * t, floor + height),
        ),
    }
}

fn cage(rng: &mut ChaCha8Rng) -> Candidate {
    let (depth, half_width, height) = (0.4, 0.25, 0.45);
    let floor = rng.random_range(-0.05..0.15);
    let zc = floor + 0.5 * height;
    let upright = DMat3::IDENTITY;
    let mut obstacles = vec![board(
        DVec3::new(0.5 * depth, 0.0, floor - 0.01),
        DVec3::new(0.5 * depth + 0.02, half_width + 0.02, 0.01),
    )];
    // Front: a bar at each corner and one 0.15 m either side of the middle, a door 0.3 m
    // wide between those two.
    for y in [-half_width, -0.15, 0.15, half_width] {
        obstacles.push(bar(DVec3::new(0.0, y, zc), upright, 0.5 * height));
    }
    // Back and sides: a bar every 0.1 m.
    for j in 0..=5 {
        let y = -half_width + 2.0 * half_width * j as f64 / 5.0;
        obstacles.push(bar(DVec3::new(depth, y, zc), upright, 0.5 * height));
    }
    for x in [0.1, 0.2, 0.3] {
        for y in [-half_width, half_width] {
            obstacles.push(bar(DVec3::new(x, y, zc), upright, 0.5 * height));
        }
    }
    // Rails round the top and across it.
    let along_x = DMat3::from_rotation_y(std::f64::consts::FRAC_PI_2);
    let along_y = DMat3::from_rotation_x(std::f64::consts::FRAC_PI_2);
    let top = floor + height;
    for x in [0.0, 0.1, 0.2, 0.3, depth] {
        obstacles.push(bar(DVec3::new(x, 0.0, top), along_y, half_width));
    }
    for y in [-half_width, 0.0, half_width] {
        obstacles.push(bar(DVec3::new(0.5 * depth, y, top), along_x, 0.5 * depth));
    }
    let pick_m = DVec3::new(
        rng.random_range(0.08..0.2),
        rng.random_range(-0.08..0.08),
        floor + rng.random_range(0.12..0.3),
    );
    Candidate {
        obstacles,
        pick_m,
        tool_down: false,
        bounds_m: (
            DVec3::new(-0.02, -half_width - 0.02, floor - 0.02),
            DVec3::new(depth + 0.02, half_width + 0.02, top + 0.02),
        ),
    }
}

/// The problem `index` of `cell` for `robot` under `seed`: candidates are drawn until one
/// leaves the starting configuration clear of the cell (by the planner's margin) and its pick
/// pose has a collision-free IK by the planner's own IK (what the escape would plan to).
///
/// # Errors
/// If the solver cannot be built, or no candidate passes within the bound.
pub fn generate(
    robot: &Robot,
    cell: PickCell,
    seed: u64,
    index: u64,
) -> anyhow::Result<PickProblem> {
    let seed = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add((cell as u64) << 32)
        .wrapping_add(index);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut settings = SolverSettings::default();
    settings.scene.capacity = 64;
    let solver = Solver::for_robot(robot, settings).context("solver")?;
    let start = *solver.start_pose(0);
    let start_q = DQuat::from_mat3(&start.rotation).normalize();
    // The problems stay the same whatever the planner's own settings: the pick's IK keeps
    // the planner's default margin and tolerances with a fixed number of attempts.
    let escape = EscapeSettings {
        ik_attempts: PICK_IK_ATTEMPTS,
        ..EscapeSettings::default()
    };
    let mut regenerated = Regenerated::default();
    for _ in 0..MAX_CANDIDATES {
        let c = match cell {
            PickCell::Shelf => shelf(&mut rng),
            PickCell::Box => open_box(&mut rng),
            PickCell::Cage => cage(&mut rng),
        };
        // Beside the robot: the near side 0.3-0.5 m out from the base axis, at an azimuth
        // of up to 110 degrees either way.
        let azimuth = rng.random_range(-1.9..1.9);
        let reach = rng.random_range(0.3..0.5);
        let turn = DMat3::from_rotation_z(azimuth);
        let place = |p: DVec3| turn * (p + DVec3::new(reach, 0.0, 0.0));
        let obstacles: Vec<Obstacle> = c
            .obstacles
            .into_iter()
            .enumerate()
            .map(|(i, mut o)| {
                o.id = i as u32;
                o.pose = Pose::new(turn * o.pose.rotation, place(o.pose.translation));
                o
            })
            .collect();
        let tool = if c.tool_down {
            DQuat::from_rotation_z(azimuth) * DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2)
        } else {
            DQuat::from_rotation_z(azimuth)
        };
        let pick = (place(c.pick_m), (tool * start_q).normalize());
        let frame = Pose::new(turn, turn * DVec3::new(reach, 0.0, 0.0));
        if inside(&frame, c.bounds_m, start.translation) {
            regenerated.start_inside += 1;
            continue;
        }
        let mut solver = solver.clone();
        for o in &obstacles {
            solver.scene_mut().add(o.clone()).context("cell obstacle")?;
        }
        let mut world = PlanningWorld::from_solver(&solver, escape.margin_m);
        if !world.is_free(&robot.config.start) {
            regenerated.start_in_collision += 1;
            continue;
        }
        let goals = [(pick.0, DMat3::from_quat(pick.1))];
        let Some(pick_q) =
            collision_free_ik(&mut world, &robot.config.start, &goals, &escape, &mut rng)
        else {
            regenerated.no_collision_free_ik += 1;
            continue;
        };
        // The planner's IK settles for the nearest pose it can take when none is within both
        // tolerances (for the paper's out-of-reach goals); a pick pose must be reachable.
        let mut kin = Kinematics::new(&robot.model);
        kin.update(&robot.model, &pick_q)
            .context("pick configuration")?;
        let tip = kin.link_pose(robot.model.chains()[0].tip);
        let turn = DQuat::from_mat3(&tip.rotation)
            .normalize()
            .angle_between(pick.1);
        if (tip.translation - pick.0).length() > escape.ik_tolerance_m
            || turn > escape.ik_tolerance_rad
        {
            regenerated.no_collision_free_ik += 1;
            continue;
        }
        return Ok(PickProblem {
            cell,
            seed,
            obstacles,
            start: (start.translation, start_q),
            pick,
            pick_q,
            regenerated,
            frame,
            bounds_m: c.bounds_m,
        });
    }
    anyhow::bail!(
        "{} problem {index}: no candidate in {MAX_CANDIDATES} leaves the start clear with a collision-free IK at the pick",
        cell.name()
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::check::{Checker, obstacle_shapes};

    /// Every cell's problems start with the arm clear of the cell and the tip outside it, and
    /// their pick configuration reaches the pick pose clear of the cell and of itself: checked
    /// with the URDF's own geometry and parry's exact distances, not the planner's capsules.
    #[test]
    fn problems_start_clear_outside_the_cell_and_their_pick_has_a_collision_free_ik() {
        let robot = Robot::load("ur5", &crate::robot_search_path()).unwrap();
        let solver = Solver::for_robot(&robot, SolverSettings::default()).unwrap();
        let mut checker = Checker::new(&robot.model, solver.objective());
        for cell in PickCell::ALL {
            for index in 0..2 {
                let p = generate(&robot, cell, 7, index).unwrap();
                let name = format!("{} {index}", cell.name());
                let exact: Vec<_> = p
                    .obstacles
                    .iter()
                    .map(|o| (obstacle_shapes(&o.shape), o.pose))
                    .collect();
                checker.set(&robot.model, &robot.config.start);
                let (clear, hit) = checker.env(&exact);
                assert!(!hit && clear > 0.0, "{name}: the start touches the cell");
                let tip = checker.tip_pose();
                assert!((tip.translation - p.start.0).length() < 1e-9);
                checker.set(&robot.model, &p.pick_q);
                let (clear, hit) = checker.env(&exact);
                assert!(
                    !hit && clear > 0.0,
                    "{name}: the pick configuration touches the cell"
                );
                assert!(
                    !checker.self_collision().1,
                    "{name}: the pick touches itself"
                );
                let tip = checker.tip_pose();
                let rot = DQuat::from_mat3(&tip.rotation).normalize();
                assert!((tip.translation - p.pick.0).length() < 2e-3, "{name}");
                assert!(rot.angle_between(p.pick.1) < 2e-2, "{name}");
                assert!(
                    p.inside_cell(p.pick.0),
                    "{name}: the pick is outside the cell"
                );
                assert!(
                    !p.inside_cell(p.start.0),
                    "{name}: the start is inside the cell"
                );
                assert!((p.goal_at(0.0).0 - p.start.0).length() < 1e-12);
                assert!((p.goal_at(p.move_s()).0 - p.pick.0).length() < 1e-12);
                assert!(p.goal_at(p.move_s() + 5.0).1.angle_between(p.pick.1) < 1e-9);
            }
        }
    }
}
