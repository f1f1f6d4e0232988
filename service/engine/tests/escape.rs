//! Escape: the dead-end detector fires behind an obstacle and never in free space or while
//! tracking the lissajous path; the planner's path is free in the solver's own collision
//! model; the solver, following it through the joint attraction and tip sub-goals, reaches a
//! goal under a plate that the plain solver cannot reach, with no collision on the way
//! (checked with parry's exact distances, not the solver's own); the IK of a pose out of
//! reach reaches its position with the orientation nearest; a joint limit holding the tip far
//! off its goal in free space is a dead end too; a followed path gives way to the direct one
//! once the obstacle it went round is gone.

mod common;

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{
    ConvexHull, EeGoal, Escape, EscapePhase, EscapeRequest, EscapeSettings, HullSettings,
    JointPath, Kinematics, Obstacle, ObstacleShape, PathCheck, Planner, PlanningWorld, Pose,
    Solver, SolverSettings, TouchLinks,
};
use common::robot;
use parry3d_f64::math::Pose as PPose;
use parry3d_f64::shape::{Capsule, Cuboid};
use rand::SeedableRng;

const DT_S: f64 = 0.005;

fn solver(name: &str, dt_s: f64) -> Solver {
    Solver::for_robot(
        &robot(name),
        SolverSettings {
            dt_s,
            ..SolverSettings::default()
        },
    )
    .unwrap()
}

fn tip(solver: &Solver, q: &[f64]) -> Pose {
    let model = solver.model();
    let mut kin = Kinematics::new(model);
    kin.update(model, q).unwrap();
    *kin.link_pose(model.chains()[0].tip)
}

/// A plate 2 cm thick, 20 x 24 cm, 11.5 cm below UR5's starting tip, and a goal 10 cm under
/// it (same orientation).
fn plate_scene(s: &mut Solver) -> (Obstacle, EeGoal) {
    let p0 = tip(s, s.current());
    let plate = Obstacle {
        id: 1,
        shape: ObstacleShape::Box {
            half_extents_m: DVec3::new(0.10, 0.12, 0.01),
        },
        pose: Pose::new(
            DMat3::IDENTITY,
            p0.translation - DVec3::new(0.0, 0.0, 0.115),
        ),
        padding_m: 0.0,
        touch_links: TouchLinks::NONE,
    };
    s.scene_mut().add(plate.clone()).unwrap();
    let goal = EeGoal::absolute(
        p0.translation - DVec3::new(0.0, 0.0, 0.215),
        DQuat::from_mat3(&p0.rotation),
    );
    (plate, goal)
}

/// Smallest exact distance (parry) from a link capsule to the box obstacle at `q`.
fn exact_box_distance_m(s: &Solver, q: &[f64], obstacle: &Obstacle) -> f64 {
    let ObstacleShape::Box { half_extents_m } = obstacle.shape else {
        unreachable!()
    };
    let cuboid = Cuboid::new(half_extents_m);
    let box_pose = PPose::from_parts(
        obstacle.pose.translation,
        DQuat::from_mat3(&obstacle.pose.rotation),
    );
    let model = s.model();
    let mut kin = Kinematics::new(model);
    kin.update(model, q).unwrap();
    s.scene()
        .capsules()
        .iter()
        .map(|c| {
            let (a, b) = c.world_segment(kin.link_pose(c.link));
            let cap = Capsule::new(a, b, c.radius_m);
            parry3d_f64::query::distance(&PPose::IDENTITY, &cap, &box_pose, &cuboid)
                .unwrap()
                .distance
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_planning_world_sees_padding_touch_links_and_hulls_as_the_solver_models_them() {
    let mut s = solver("ur5", DT_S);
    let p0 = tip(&s, s.current()).translation;
    let half = DVec3::new(0.05, 0.06, 0.04);
    let corners: Vec<DVec3> = (0..8)
        .map(|i| {
            let sign = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
            DVec3::new(sign(1) * half.x, sign(2) * half.y, sign(4) * half.z)
        })
        .collect();
    let hull = ConvexHull::build(&corners, &HullSettings::default()).unwrap();
    let cuboid = Cuboid::new(half);
    let model = s.model().clone();
    let mut kin = Kinematics::new(&model);
    let q0 = s.current().to_vec();
    kin.update(&model, &q0).unwrap();
    let around_tip = PPose::from_parts(p0, DQuat::IDENTITY);
    // The links whose capsules meet the hull at the start: the grasp.
    let touching: Vec<usize> = s
        .scene()
        .capsules()
        .iter()
        .filter(|c| {
            let (a, b) = c.world_segment(kin.link_pose(c.link));
            let cap = Capsule::new(a, b, c.radius_m);
            parry3d_f64::query::distance(&PPose::IDENTITY, &cap, &around_tip, &cuboid)
                .unwrap()
                .distance
                <= 0.0
        })
        .map(|c| c.link)
        .collect();
    assert!(!touching.is_empty());
    // A padded box below the tip, and a hull (of a box's corners) around the tip that the
    // last links may touch.
    let padded = Obstacle {
        id: 1,
        shape: ObstacleShape::Box {
            half_extents_m: half,
        },
        pose: Pose::new(DMat3::IDENTITY, p0 - DVec3::new(0.0, 0.0, 0.2)),
        padding_m: 0.03,
        touch_links: TouchLinks::NONE,
    };
    let grasped = Obstacle {
        id: 2,
        shape: ObstacleShape::hull(hull),
        pose: Pose::new(DMat3::IDENTITY, p0),
        padding_m: 0.0,
        touch_links: TouchLinks::of(&touching).unwrap(),
    };
    s.scene_mut().add(padded.clone()).unwrap();
    s.scene_mut().add(grasped.clone()).unwrap();
    let mut world = PlanningWorld::from_solver(&s, 0.0);
    // The start (the tip inside the hull it may touch), then configurations around it.
    for k in 0..40 {
        let scale = if k == 0 { 0.0 } else { 0.4 };
        let q: Vec<f64> = q0
            .iter()
            .enumerate()
            .map(|(j, v)| v + scale * ((k * 7 + j * 3) as f64 * 0.91).sin())
            .collect();
        kin.update(&model, &q).unwrap();
        // Parry's exact distances: to the box less its padding, to the hull's box only from
        // links that may not touch it.
        let mut expected = f64::INFINITY;
        for c in s.scene().capsules() {
            let (a, b) = c.world_segment(kin.link_pose(c.link));
            let cap = Capsule::new(a, b, c.radius_m);
            for o in [&padded, &grasped] {
                if o.touch_links.contains(c.link) {
                    continue;
                }
                let pose = PPose::from_parts(o.pose.translation, DQuat::IDENTITY);
                let d = parry3d_f64::query::distance(&PPose::IDENTITY, &cap, &pose, &cuboid)
                    .unwrap()
                    .distance;
                expected = expected.min(d - o.padding_m);
            }
        }
        let got = world.obstacle_clearance_m(&q);
        // Parry reports 0 for shapes that overlap; the world a depth below 0.
        let agrees = if expected <= 0.0 {
            got <= 1e-4
        } else {
            (got - expected).abs() < 1e-4
        };
        assert!(agrees, "q {k}: {got} m vs parry {expected} m");
        if k == 0 {
            assert!(
                got > 0.0,
                "the grasp's own links count at the start: {got} m"
            );
        }
    }
}

/// The world's yes/no test skips far pairs by balls about the capsules and obstacles and by
/// the scene's cheap lower bound before the exact test; among obstacles of every kind (some
/// padded) scattered round the arm, it answers as the exact clearance does (the obstacles'
/// clearance against the margin, the self pairs on their own) at every configuration.
#[test]
fn the_world_s_quick_rejection_of_far_obstacles_changes_no_answer() {
    use rand::Rng;
    let s = solver("sawyer", DT_S);
    let model = s.model().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let corners: Vec<DVec3> = (0..12)
        .map(|_| {
            DVec3::new(
                rng.random_range(-0.06..0.06),
                rng.random_range(-0.04..0.04),
                rng.random_range(-0.08..0.08),
            )
        })
        .collect();
    let hull = ConvexHull::build(&corners, &HullSettings::default()).unwrap();
    let obstacles: Vec<Obstacle> = (0..40)
        .map(|i| {
            let shape = match i % 5 {
                0 => ObstacleShape::Sphere {
                    radius_m: rng.random_range(0.02..0.08),
                },
                1 => ObstacleShape::Box {
                    half_extents_m: DVec3::new(
                        rng.random_range(0.01..0.15),
                        rng.random_range(0.01..0.15),
                        rng.random_range(0.01..0.15),
                    ),
                },
                2 => ObstacleShape::Cylinder {
                    half_height_m: rng.random_range(0.05..0.3),
                    radius_m: rng.random_range(0.005..0.03),
                },
                3 => ObstacleShape::Capsule {
                    half_length_m: rng.random_range(0.02..0.2),
                    radius_m: rng.random_range(0.01..0.05),
                },
                _ => ObstacleShape::hull(hull.clone()),
            };
            let axis = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize_or(DVec3::Z);
            let centre = DVec3::new(
                rng.random_range(-0.9..0.9),
                rng.random_range(-0.9..0.9),
                rng.random_range(-0.3..1.1),
            );
            Obstacle {
                id: i,
                shape,
                pose: Pose::new(
                    DMat3::from_axis_angle(axis, rng.random_range(0.0..3.0)),
                    centre,
                ),
                padding_m: if i % 3 == 0 { 0.02 } else { 0.0 },
                touch_links: TouchLinks::NONE,
            }
        })
        .collect();
    let margin_m = 0.03;
    let mut world = PlanningWorld::from_solver(&s, margin_m);
    world.set_obstacles(&obstacles);
    // The self pairs' reference: every checked pair's exact capsule distance against its
    // floor (0 for pairs apart at the start).
    let objective = s.objective();
    let (capsules, pairs) = (objective.capsules(), objective.self_pairs());
    let mut kin = Kinematics::new(&model);
    let mut self_free = |q: &[f64]| {
        kin.update(&model, q).unwrap();
        pairs
            .iter()
            .zip(objective.self_floors_m())
            .all(|(&(i, j), floor)| {
                let floor = if floor.is_finite() {
                    floor.min(0.0)
                } else {
                    0.0
                };
                capsules[i].distance_to_m(&capsules[j], &kin) > floor - 1e-9
            })
    };
    // The world of no obstacles answers by its self pairs alone.
    let mut self_only = PlanningWorld::from_solver(&s, margin_m);
    let (mut free, mut blocked, mut self_blocked) = (0, 0, 0);
    for _ in 0..3000 {
        let q: Vec<f64> = model
            .joints()
            .iter()
            .map(|j| rng.random_range(j.lower.max(-3.0)..=j.upper.min(3.0)))
            .collect();
        let clearance_m = world.obstacle_clearance_m(&q);
        // Leave out configurations at the margin's edge, where rounding decides.
        if (clearance_m - margin_m).abs() < 1e-9 {
            continue;
        }
        let apart = self_free(&q);
        assert_eq!(self_only.is_free(&q), apart, "q {q:?}: the self pairs");
        let expected = clearance_m > margin_m && apart;
        let got = world.is_free(&q);
        assert_eq!(got, expected, "q {q:?}: clearance {clearance_m} m");
        if got {
            free += 1;
        } else if clearance_m > 0.0 && clearance_m <= margin_m {
            blocked += 1;
        } else if clearance_m > margin_m && !apart {
            self_blocked += 1;
        }
    }
    // Both answers, configurations blocked by the margin alone and by a self pair alone
    // are exercised.
    assert!(
        free > 100 && blocked > 100 && self_blocked > 20,
        "{free} free, {blocked} within the margin, {self_blocked} self-blocked"
    );
}

/// Runs `solves` instants of the solver with the escape driven synchronously (the planner
/// answers at once); returns the final tip error (m), the smallest exact distance to the
/// plate on the way, and the escape.
fn run(
    s: &mut Solver,
    goal: EeGoal,
    plate: &Obstacle,
    on: bool,
    solves: usize,
) -> (f64, f64, Escape) {
    let mut d = Driven::new(s, EscapeSettings::default());
    d.escape.set_enabled(on);
    let (error, closest) = d.run(s, goal, plate, solves);
    (error, closest, d.escape)
}

/// An escape driven synchronously: its planner (in the solver's world, seed 7) and the path
/// it follows.
struct Driven {
    escape: Escape,
    planner: Planner,
    path: Option<JointPath>,
}

impl Driven {
    fn new(s: &Solver, settings: EscapeSettings) -> Self {
        Self {
            escape: Escape::new(s, settings).unwrap(),
            planner: Planner::new(PlanningWorld::from_solver(s, 0.0), settings, 7),
            path: None,
        }
    }

    fn phase(&self) -> EscapePhase {
        self.escape.phase()
    }

    /// As [`run`], continuing the escape (its planner and followed path): the final tip
    /// error (m) and the smallest exact distance to the plate on the way.
    fn run(&mut self, s: &mut Solver, goal: EeGoal, plate: &Obstacle, solves: usize) -> (f64, f64) {
        let Self {
            escape,
            planner,
            path,
        } = self;
        let mut sub = [goal];
        let mut q = vec![0.0; s.model().dof()];
        let mut closest = f64::INFINITY;
        for _ in 0..solves {
            escape.prepare(s, &[goal], &mut sub);
            let status = s.solve(&sub, &mut q).unwrap();
            closest = closest.min(exact_box_distance_m(s, &q, plate));
            match escape.observe(s, &status, DT_S) {
                EscapeRequest::None => {}
                EscapeRequest::Plan => {
                    escape.planning_started();
                    planner.world_mut().set_obstacles(s.scene().obstacles());
                    match planner.plan(s.current(), escape.goals()) {
                        Ok(p) => {
                            assert!(escape.accept_path(p.as_flat()));
                            *path = Some(p);
                        }
                        Err(_) => escape.plan_failed(),
                    }
                }
                EscapeRequest::Check => {
                    escape.check_started();
                    let p = path.as_ref().unwrap();
                    let free = planner.path_still_free(p, escape.next_waypoint());
                    assert!(free, "nothing moved, yet the path is blocked");
                    escape.check_passed();
                }
                EscapeRequest::Retarget => {
                    escape.retarget_started();
                    planner.world_mut().set_obstacles(s.scene().obstacles());
                    match planner.retarget(s.current(), escape.goals()) {
                        Some(p) => {
                            assert!(escape.accept_retarget(p.as_flat()));
                            *path = Some(p);
                        }
                        None => escape.retarget_failed(),
                    }
                }
            }
        }
        let (p_goal, _) = s.resolve_goal(0, &goal);
        ((tip(s, &q).translation - p_goal).length(), closest)
    }
}

/// `solves` solves toward `goal` (the escape's sub-goals, none while it plans nothing): how
/// many times the detector asked for a plan.
fn dead_ends_in(
    s: &mut Solver,
    escape: &mut Escape,
    goal: EeGoal,
    solves: usize,
    q: &mut [f64],
) -> u64 {
    let mut fired = 0;
    for _ in 0..solves {
        let mut sub = [goal];
        escape.prepare(s, &[goal], &mut sub);
        let status = s.solve(&sub, q).unwrap();
        if escape.observe(s, &status, DT_S) == EscapeRequest::Plan {
            fired += 1;
        }
    }
    fired
}

#[test]
fn the_plain_solver_stays_above_the_plate_and_the_detector_fires() {
    let mut s = solver("ur5", DT_S);
    let (plate, goal) = plate_scene(&mut s);
    let mut escape = Escape::new(&s, EscapeSettings::default()).unwrap();
    let mut q = vec![0.0; 6];
    let fired = dead_ends_in(&mut s, &mut escape, goal, 800, &mut q);
    let (p_goal, _) = s.resolve_goal(0, &goal);
    let error = (tip(&s, &q).translation - p_goal).length();
    assert!(
        error > 0.05,
        "the plain solver got past the plate ({error} m)"
    );
    assert!(exact_box_distance_m(&s, &q, &plate) > 0.0);
    assert!(fired >= 1, "stuck {error} m from the goal, yet no dead end");
    assert_eq!(escape.counts().dead_ends, fired);
}

#[test]
fn the_escape_reaches_the_goal_under_the_plate_without_touching_it() {
    let mut s = solver("ur5", DT_S);
    let (plate, goal) = plate_scene(&mut s);
    let (error, closest, escape) = run(&mut s, goal, &plate, true, 3000);
    assert!(
        error < 0.01,
        "{error} m from the goal; {:?}",
        escape.counts()
    );
    assert!(closest > 0.0, "touched the plate ({closest} m)");
    assert!(escape.counts().plans >= 1 && escape.counts().completed >= 1);
    assert_eq!(escape.phase(), EscapePhase::Arrived);
    // Off: the same scene stays a dead end.
    let mut s = solver("ur5", DT_S);
    let (plate, goal) = plate_scene(&mut s);
    let (error, closest, escape) = run(&mut s, goal, &plate, false, 1500);
    assert!(error > 0.05 && closest > 0.0, "{error} {closest}");
    assert_eq!(escape.counts().dead_ends, 0);
}

/// After the escape has arrived, the goal moves 1.5 cm under the plate (less than
/// `hand_back_m`, so the attraction stays): the goal's configuration is found again from the
/// arrival and the attraction follows it to the new goal, with no new plan.
#[test]
fn a_goal_moved_a_little_after_the_arrival_is_retargeted_and_reached() {
    let mut s = solver("ur5", DT_S);
    let (plate, goal) = plate_scene(&mut s);
    let settings = EscapeSettings::default();
    let mut d = Driven::new(&s, settings);
    let (error, _) = d.run(&mut s, goal, &plate, 3000);
    assert!(error < 0.01 && d.phase() == EscapePhase::Arrived);
    let plans = d.escape.counts().plans;
    let moved = EeGoal::absolute(goal.position_m + DVec3::new(0.0, 0.015, 0.0), goal.rotation);
    assert!(0.015 < settings.hand_back_m);
    let (error, closest) = d.run(&mut s, moved, &plate, 2000);
    assert!(
        error < 0.01,
        "{error} m from the moved goal; {:?}",
        d.escape.counts()
    );
    // Among obstacles the goal's configuration is found again from the arrival (the
    // attraction follows it): no new dead end, no new plan.
    let c = d.escape.counts();
    assert!(c.retargets >= 1 && c.plans == plans, "{c:?}");
    assert_eq!(d.phase(), EscapePhase::Arrived);
    assert!(closest > 0.0, "touched the plate ({closest} m)");
}

#[test]
fn the_planned_path_is_free_in_the_collision_model() {
    let mut s = solver("ur5", DT_S);
    let (plate, goal) = plate_scene(&mut s);
    let settings = EscapeSettings::default();
    let mut planner = Planner::new(PlanningWorld::from_solver(&s, 0.0), settings, 3);
    let goals = [s.resolve_goal(0, &goal)];
    let path = planner.plan(s.current(), &goals).unwrap();
    assert!(path.len() >= 2);
    assert_eq!(path.waypoint(0), s.current());
    let end = path.waypoint(path.len() - 1);
    assert!((tip(&s, end).translation - goals[0].0).length() < settings.ik_tolerance_m);
    // Every segment, finely sampled, clears the plate by parry's exact distance.
    for i in 0..path.len() - 1 {
        let (a, b) = (path.waypoint(i), path.waypoint(i + 1));
        for k in 0..=50 {
            let f = f64::from(k) / 50.0;
            let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + (y - x) * f).collect();
            let d = exact_box_distance_m(&s, &q, &plate);
            assert!(d > 0.0, "segment {i} at {f}: {d} m");
        }
    }
    // A box moved onto the path's goal end blocks it.
    let mut blocker = plate.clone();
    blocker.id = 2;
    blocker.pose.translation = tip(&s, end).translation;
    s.scene_mut().add(blocker).unwrap();
    planner.world_mut().set_obstacles(s.scene().obstacles());
    assert!(!planner.path_still_free(&path, 1));
}

/// A path planned around the plate, checked with the plate still there, is followed on; with
/// the plate gone (an obstacle that moved off after making the dead end), the check gives the
/// direct way: from the arm's configuration straight to the goal, much shorter than the way
/// round; on the path's last segment the rest is that way already.
#[test]
fn a_path_gives_way_to_the_direct_one_once_its_obstacle_is_gone() {
    let mut s = solver("ur5", DT_S);
    let (_plate, goal) = plate_scene(&mut s);
    let settings = EscapeSettings::default();
    let mut planner = Planner::new(PlanningWorld::from_solver(&s, 0.0), settings, 3);
    let goals = [s.resolve_goal(0, &goal)];
    planner.world_mut().set_obstacles(s.scene().obstacles());
    let path = planner.plan(s.current(), &goals).unwrap();
    let start = s.current().to_vec();
    assert_eq!(planner.check(&path, 1, &start, &goals), PathCheck::Clear);
    planner
        .world_mut()
        .set_obstacles(std::iter::empty::<Obstacle>());
    let PathCheck::Shortcut(direct) = planner.check(&path, 1, &start, &goals) else {
        panic!("the plate gone: no direct way");
    };
    assert_eq!(direct.len(), 2);
    assert_eq!(direct.waypoint(0), start.as_slice());
    let end = direct.waypoint(1);
    assert!((tip(&s, end).translation - goals[0].0).length() < settings.ik_tolerance_m);
    let (short, long) = (direct.length_rad(0), path.length_rad(0));
    assert!(short < 0.8 * long, "{short} rad against {long} rad");
    // On the path's last segment the rest is the direct way already: no change of course.
    let last = path.len() - 2;
    assert_eq!(
        planner.check(&path, last + 1, path.waypoint(last), &goals),
        PathCheck::Clear
    );
}

/// jaco7's tip 0.30 m below and 0.15 m beside its start, the start orientation held: a pose
/// out of its reach (the position is reachable, the orientation there is not), whose goal
/// configuration also needs joints 2, 4, 6 above pi (their ranges lie about pi).
#[test]
fn ik_of_a_pose_out_of_reach_reaches_its_position_with_the_orientation_nearest() {
    let s = solver("jaco7", DT_S);
    let p0 = tip(&s, s.current());
    let goal = (p0.translation + DVec3::new(0.0, 0.15, -0.30), p0.rotation);
    let settings = EscapeSettings::default();
    let mut world = PlanningWorld::from_solver(&s, settings.margin_m);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let q = cik_engine::collision_free_ik(&mut world, s.current(), &[goal], &settings, &mut rng)
        .expect("the position is reachable");
    let reached = tip(&s, &q);
    let position_m = (reached.translation - goal.0).length();
    let turn_rad = DQuat::from_mat3(&reached.rotation).angle_between(DQuat::from_mat3(&goal.1));
    assert!(position_m < settings.ik_tolerance_m, "{position_m} m");
    // Out of reach: the orientation is off, but not by much (it is near the edge of reach).
    assert!(
        turn_rad > settings.ik_tolerance_rad && turn_rad < 0.3,
        "{turn_rad} rad"
    );
    assert!(world.is_free(&q));
    for (v, j) in q.iter().zip(s.model().joints()) {
        assert!((j.lower..=j.upper).contains(v));
    }
}

/// BENCH.md's lissajous goal at solve `k`.
fn lissajous(k: usize, period: f64) -> EeGoal {
    let w = std::f64::consts::TAU / period;
    let t = k as f64 * w;
    EeGoal::relative(
        DVec3::new(
            0.10 * t.sin(),
            0.20 * (1.0 - t.cos()),
            0.10 * (2.0 * t).sin(),
        ),
        DQuat::from_rotation_z(0.3 * t.sin()),
    )
}

#[test]
fn the_detector_never_fires_in_free_space_or_tracking_the_lissajous_path() {
    for name in ["ur5", "sawyer"] {
        for period in [400.0, 4000.0] {
            for with_sphere in [false, true] {
                let mut s = solver(name, 0.001);
                if with_sphere {
                    // Beside the path (which runs toward +y), 7 cm off the start pose's tip.
                    let p0 = tip(&s, s.current()).translation;
                    s.scene_mut()
                        .add(Obstacle {
                            id: 1,
                            shape: ObstacleShape::Sphere { radius_m: 0.05 },
                            pose: Pose::new(DMat3::IDENTITY, p0 - DVec3::new(0.0, 0.12, 0.0)),
                            padding_m: 0.0,
                            touch_links: TouchLinks::NONE,
                        })
                        .unwrap();
                }
                let mut escape = Escape::new(&s, EscapeSettings::default()).unwrap();
                let mut q = vec![0.0; s.model().dof()];
                for k in 0..8000 {
                    let goal = [lissajous(k, period)];
                    let mut sub = goal;
                    escape.prepare(&mut s, &goal, &mut sub);
                    let status = s.solve(&sub, &mut q).unwrap();
                    let r = escape.observe(&s, &status, 0.001);
                    assert_eq!(
                        r,
                        EscapeRequest::None,
                        "{name} period {period} sphere {with_sphere}: fired at solve {k}: {status:?}"
                    );
                }
            }
        }
    }
}

/// A joint limit between the arm and its goal, in free space: UR5's base joint may turn only
/// 0.1 rad toward a goal 0.6 rad round the base (the start pose turned about the base's z).
/// The plain solver stops with that joint at its limit and the tip far off, no collision
/// term active: the detector fires when it counts a joint at its limit as holding the arm
/// (`limit_hold_fraction`), and stays quiet when it watches collision terms only.
#[test]
fn a_tip_held_far_off_by_a_joint_limit_is_a_dead_end() {
    for (limit_hold_fraction, fires) in [(0.02, true), (0.0, false)] {
        let mut r = robot("ur5");
        let pan = r.model.joint_index("shoulder_pan_joint").unwrap();
        let q0 = r.config.start[pan];
        r.model.set_joint_limits(pan, q0 - 0.1, q0 + 1.0);
        let mut s = Solver::for_robot(
            &r,
            SolverSettings {
                dt_s: DT_S,
                ..SolverSettings::default()
            },
        )
        .unwrap();
        let p0 = tip(&s, s.current()).translation;
        let turn = DQuat::from_rotation_z(-0.6);
        let goal = EeGoal::relative(turn * p0 - p0, turn);
        let settings = EscapeSettings {
            limit_hold_fraction,
            ..EscapeSettings::default()
        };
        let mut escape = Escape::new(&s, settings).unwrap();
        let mut q = vec![0.0; 6];
        let fired = dead_ends_in(&mut s, &mut escape, goal, 800, &mut q);
        assert!((q[pan] - (q0 - 0.1)).abs() < 1e-3, "at the limit: {q:?}");
        assert!(escape.goal_error_m() > 0.1, "{} m", escape.goal_error_m());
        assert_eq!(fired > 0, fires, "fraction {limit_hold_fraction}: {fired}");
    }
}
