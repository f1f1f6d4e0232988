//! Escape through the real service: a goal under a plate, which the per-instant solver alone
//! cannot reach (it stays above the plate, `--escape off`, or a goal that switches it off), is
//! reached with the escape on (the service's default, or a goal that switches it on against
//! `--escape off`), without touching the plate (parry's exact capsule-box distance at every solution seen,
//! with the engine's own kinematics and capsules); and while the arm follows its way out, a
//! sphere moved onto its path ahead of the tip is avoided and the goal still reached.

use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Client, GoalOptions, Solution, SolutionFlags};
use cik_engine::glam::{DQuat, DVec3};
use cik_tests::{ArmCapsules, at, check, start_service, wait_stats, with_timeout};
use parry3d_f64::math::Pose as PPose;
use parry3d_f64::shape::{Capsule, Cuboid};

/// The plate: 20 x 24 x 2 cm, its centre 11.5 cm below the starting tip.
const PLATE_HALF_M: [f64; 3] = [0.10, 0.12, 0.01];
const PLATE_BELOW_M: f64 = 0.115;
/// The goal, 21.5 cm below the starting tip (9 cm under the plate's underside).
const GOAL_BELOW_M: f64 = 0.215;
const SPHERE_RADIUS_M: f64 = 0.04;

/// Far above the 1-3 s the escape takes (planning well under a second, then the path).
const ESCAPE_TIMEOUT: Duration = Duration::from_secs(40);

/// Exact distance (parry) from the arm at `q` to the plate centred at `centre`.
fn plate_distance_m(arm: &mut ArmCapsules, q: &[f64], centre: DVec3) -> f64 {
    let plate = Cuboid::new(DVec3::from_array(PLATE_HALF_M));
    let pose = PPose::from_parts(centre, DQuat::IDENTITY);
    arm.segments(q)
        .into_iter()
        .map(|(a, b, r)| {
            let cap = Capsule::new(a, b, r);
            parry3d_f64::query::distance(&PPose::IDENTITY, &cap, &pose, &plate)
                .expect("supported shapes")
                .distance
        })
        .fold(f64::INFINITY, f64::min)
}

struct Scene {
    plate_m: DVec3,
    goal: ChainTarget,
    goal_m: DVec3,
}

/// Adds the plate under the starting tip and returns it with the goal under it.
fn add_plate(c: &mut Client) -> Scene {
    let start = c.robot_info().start_tip_poses[0];
    let p0 = DVec3::from_array(start.position_m);
    let plate_m = p0 - DVec3::new(0.0, 0.0, PLATE_BELOW_M);
    c.add_box(1, PLATE_HALF_M, at(plate_m.to_array())).unwrap();
    wait_stats(c, Duration::from_secs(10), |s| s.shapes_applied >= 1);
    let goal_m = p0 - DVec3::new(0.0, 0.0, GOAL_BELOW_M);
    Scene {
        plate_m,
        goal: ChainTarget::absolute(goal_m.to_array(), start.quaternion_xyzw),
        goal_m,
    }
}

/// Every distinct solution published from now until `done` holds of one (checked against
/// the robot's limits by `check`), or the timeout (then the last solution seen, if any).
fn follow(
    c: &mut Client,
    timeout: Duration,
    mut each: impl FnMut(&mut Client, &Solution),
    done: impl Fn(&Solution) -> bool,
) -> Result<Solution, Box<Option<Solution>>> {
    let deadline = Instant::now() + timeout;
    let mut last: Option<Solution> = None;
    while Instant::now() < deadline {
        if let Some(s) = c.latest_solution()
            && last.is_none_or(|l| l.cycle != s.cycle)
        {
            check(c, &s);
            each(c, &s);
            if done(&s) {
                return Ok(s);
            }
            last = Some(s);
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    Err(Box::new(last))
}

/// Sends `goal` with `options` and asserts that for `window` the arm stays clear of the plate,
/// never escapes and never gets within 5 cm of the goal; returns the last solution.
fn stays_out_of_reach(
    c: &mut Client,
    reference: &mut ArmCapsules,
    scene: &Scene,
    options: GoalOptions,
    window: Duration,
) -> Solution {
    let seq = c.set_goals(&[scene.goal], options).unwrap();
    let escape = SolutionFlags::ESCAPE_PLANNING | SolutionFlags::ESCAPE_FOLLOWING;
    let mut closest = f64::INFINITY;
    let r = follow(
        c,
        window,
        |_, s| {
            if s.goal_seq >= seq {
                assert_eq!(s.flags.0 & escape, 0, "escaping while off: {s:?}");
            }
            closest = closest.min(plate_distance_m(reference, s.q(), scene.plate_m));
        },
        |s| s.goal_seq >= seq && s.position_error_m < 0.05,
    );
    let last = r
        .expect_err("the plain solver got under the plate")
        .expect("solutions were published");
    assert!(closest > 0.0, "touched the plate: {closest} m");
    assert!(last.flags.contains(SolutionFlags::BLOCKED), "{last:?}");
    last
}

/// Sends `goal` with `options` and follows the arm until it reaches the goal under the plate
/// with no escape under way (`each` sees every solution on the way); asserts it planned and
/// never touched the plate.
fn escapes_to_goal(
    c: &mut Client,
    reference: &mut ArmCapsules,
    scene: &Scene,
    options: GoalOptions,
    mut each: impl FnMut(&mut Client, &Solution, &mut ArmCapsules),
) -> Solution {
    let seq = c.set_goals(&[scene.goal], options).unwrap();
    let mut closest = f64::INFINITY;
    let mut planned = false;
    let reached = follow(
        c,
        ESCAPE_TIMEOUT,
        |c, s| {
            closest = closest.min(plate_distance_m(reference, s.q(), scene.plate_m));
            planned |= s.goal_seq >= seq && s.flags.contains(SolutionFlags::ESCAPE_PLANNING);
            each(c, s, reference);
        },
        |s| {
            s.goal_seq >= seq
                && s.position_error_m < 0.01
                && !s.flags.contains(SolutionFlags::ESCAPE_FOLLOWING)
                && !s.flags.contains(SolutionFlags::ESCAPE_PLANNING)
        },
    )
    .unwrap_or_else(|last| panic!("not reached within {ESCAPE_TIMEOUT:?}: {last:?}"));
    let tip = reference.tip_m(reached.q());
    assert!((tip - scene.goal_m).length() < 0.01, "tip at {tip}");
    assert!(planned, "reached without a plan: the scene is no dead end");
    assert!(closest > 0.0, "touched the plate: {closest} m");
    reached
}

#[test]
fn with_the_service_switched_off_a_goal_that_switches_escape_on_is_reached() {
    with_timeout(Duration::from_secs(90), || {
        let service = start_service("escape-off", &["--robot", "ur5", "--escape", "off"]);
        let mut c = service.connect().unwrap();
        let mut reference = ArmCapsules::of("ur5");
        let scene = add_plate(&mut c);
        let window = Duration::from_secs(4);
        stays_out_of_reach(
            &mut c,
            &mut reference,
            &scene,
            GoalOptions::default(),
            window,
        );
        let stats = c.stats().expect("a status").stats;
        assert_eq!(stats.escape_dead_ends, 0, "{stats:?}");
        assert_eq!(stats.escape_planned, 0, "{stats:?}");
        // The same goal with its own switch on.
        let on = GoalOptions::default().with_escape(true);
        escapes_to_goal(&mut c, &mut reference, &scene, on, |_, _, _| {});
        let stats = wait_stats(&mut c, Duration::from_secs(5), |s| s.escape_succeeded >= 1);
        assert!(stats.escape_dead_ends >= 1, "{stats:?}");
        assert!(stats.escape_planned >= 1, "{stats:?}");
    });
}

#[test]
fn a_goal_that_switches_escape_off_stays_out_of_reach_under_a_service_on() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("escape-goal-off", &["--robot", "ur5"]);
        let mut c = service.connect().unwrap();
        let mut reference = ArmCapsules::of("ur5");
        let scene = add_plate(&mut c);
        let off = GoalOptions::default().with_escape(false);
        stays_out_of_reach(&mut c, &mut reference, &scene, off, Duration::from_secs(4));
        let stats = c.stats().expect("a status").stats;
        assert_eq!(stats.escape_planned, 0, "{stats:?}");
    });
}

#[test]
fn the_escape_reaches_the_goal_under_the_plate_and_avoids_a_sphere_moved_onto_its_path() {
    with_timeout(Duration::from_secs(120), || {
        let service = start_service("escape-on", &["--robot", "ur5"]);
        let mut c = service.connect().unwrap();
        let mut reference = ArmCapsules::of("ur5");
        let scene = add_plate(&mut c);
        // The sphere waits far away until the arm follows its way out.
        c.add_sphere(2, SPHERE_RADIUS_M, at([3.0, 3.0, 3.0]))
            .unwrap();
        wait_stats(&mut c, Duration::from_secs(10), |s| s.shapes_applied >= 2);
        let mut closest_sphere = f64::INFINITY;
        let mut sphere: Option<DVec3> = None;
        let mut tip_before: Option<DVec3> = None;
        let options = GoalOptions::default();
        escapes_to_goal(
            &mut c,
            &mut reference,
            &scene,
            options,
            |c, s, reference| {
                let q = s.q();
                let tip = reference.tip_m(q);
                if let Some(centre) = sphere {
                    closest_sphere =
                        closest_sphere.min(reference.sphere_distance_m(q, centre, SPHERE_RADIUS_M));
                } else if s.flags.contains(SolutionFlags::ESCAPE_FOLLOWING)
                    && let Some(before) = tip_before
                    && (tip - before).length() > 2e-3
                {
                    // 12 cm ahead of the tip along its motion: on the way out.
                    let centre = tip + (tip - before).normalize() * 0.12;
                    if reference.sphere_distance_m(q, centre, SPHERE_RADIUS_M) > 0.03 {
                        c.move_obstacle(2, at(centre.to_array())).unwrap();
                        sphere = Some(centre);
                    }
                }
                tip_before = Some(tip);
            },
        );
        assert!(sphere.is_some(), "the sphere was never moved onto the path");
        assert!(
            closest_sphere > 0.0,
            "touched the sphere: {closest_sphere} m"
        );
        let stats = wait_stats(&mut c, Duration::from_secs(5), |s| s.escape_succeeded >= 1);
        assert!(stats.escape_dead_ends >= 1, "{stats:?}");
        assert!(stats.escape_planned >= 1, "{stats:?}");
        eprintln!("escape: reached; closest to the sphere {closest_sphere:.4} m");
    });
}
