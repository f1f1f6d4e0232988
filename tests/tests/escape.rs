//! Escape through the real service: a goal under a plate, which the per-instant solver alone
//! cannot reach (it stays above the plate, `--escape off`), is reached with the escape on,
//! without touching the plate (parry's exact capsule-box distance at every solution seen,
//! with the engine's own kinematics and capsules); and while the arm follows its way out, a
//! sphere moved onto its path ahead of the tip is avoided and the goal still reached.

use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Client, Solution, SolutionFlags};
use cik_engine::glam::{DQuat, DVec3};
use cik_engine::{Kinematics, Robot, Solver, SolverSettings, closest_on_segment};
use cik_tests::{at, check, robots_dir, start_service, wait_stats, with_timeout};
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

/// The UR5's capsules and kinematics: the reference the distances are checked with.
struct Reference {
    solver: Solver,
    kin: Kinematics,
}

impl Reference {
    fn ur5() -> Self {
        let robot = Robot::from_dir(&robots_dir().join("ur5")).expect("robots/ur5 loads");
        let solver = Solver::for_robot(&robot, SolverSettings::default()).expect("a solver");
        let kin = Kinematics::new(solver.model());
        Self { solver, kin }
    }

    fn segments(&mut self, q: &[f64]) -> Vec<(DVec3, DVec3, f64)> {
        let model = self.solver.model();
        self.kin.update(model, q).expect("one value per joint");
        self.solver
            .scene()
            .capsules()
            .iter()
            .map(|c| {
                let (a, b) = c.world_segment(self.kin.link_pose(c.link));
                (a, b, c.radius_m)
            })
            .collect()
    }

    fn tip_m(&mut self, q: &[f64]) -> DVec3 {
        let model = self.solver.model();
        self.kin.update(model, q).expect("one value per joint");
        self.kin.link_pose(model.chains()[0].tip).translation
    }

    /// Exact distance (parry) from the arm at `q` to the plate centred at `centre`.
    fn plate_distance_m(&mut self, q: &[f64], centre: DVec3) -> f64 {
        let plate = Cuboid::new(DVec3::from_array(PLATE_HALF_M));
        let pose = PPose::from_parts(centre, DQuat::IDENTITY);
        self.segments(q)
            .into_iter()
            .map(|(a, b, r)| {
                let cap = Capsule::new(a, b, r);
                parry3d_f64::query::distance(&PPose::IDENTITY, &cap, &pose, &plate)
                    .expect("supported shapes")
                    .distance
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Exact distance from the arm at `q` to a sphere (negative when overlapping).
    fn sphere_distance_m(&mut self, q: &[f64], centre: DVec3) -> f64 {
        self.segments(q)
            .into_iter()
            .map(|(a, b, r)| {
                let (_, p) = closest_on_segment(a, b, centre);
                (p - centre).length() - r - SPHERE_RADIUS_M
            })
            .fold(f64::INFINITY, f64::min)
    }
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
/// the robot's limits by `check`), or the timeout.
fn follow(
    c: &mut Client,
    timeout: Duration,
    mut each: impl FnMut(&mut Client, &Solution),
    done: impl Fn(&Solution) -> bool,
) -> Result<Solution, Option<Solution>> {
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
    Err(last)
}

#[test]
fn without_escape_the_goal_under_the_plate_stays_out_of_reach() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("escape-off", &["--robot", "ur5", "--escape", "off"]);
        let mut c = service.connect().unwrap();
        let mut reference = Reference::ur5();
        let scene = add_plate(&mut c);
        let seq = c.set_goal(scene.goal).unwrap();
        let escape = SolutionFlags::ESCAPE_PLANNING | SolutionFlags::ESCAPE_FOLLOWING;
        let mut closest = f64::INFINITY;
        let r = follow(
            &mut c,
            Duration::from_secs(4),
            |_, s| {
                assert_eq!(s.flags.0 & escape, 0, "escaping while off: {s:?}");
                closest = closest.min(reference.plate_distance_m(s.q(), scene.plate_m));
            },
            |s| s.goal_seq >= seq && s.position_error_m < 0.05,
        );
        let last = r
            .expect_err("the plain solver got under the plate")
            .unwrap();
        assert!(closest > 0.0, "touched the plate: {closest} m");
        assert!(last.flags.contains(SolutionFlags::BLOCKED), "{last:?}");
    });
}

#[test]
fn the_escape_reaches_the_goal_under_the_plate_and_avoids_a_sphere_moved_onto_its_path() {
    with_timeout(Duration::from_secs(120), || {
        let service = start_service("escape-on", &["--robot", "ur5"]);
        let mut c = service.connect().unwrap();
        let mut reference = Reference::ur5();
        let scene = add_plate(&mut c);
        // The sphere waits far away until the arm follows its way out.
        c.add_sphere(2, SPHERE_RADIUS_M, at([3.0, 3.0, 3.0]))
            .unwrap();
        wait_stats(&mut c, Duration::from_secs(10), |s| s.shapes_applied >= 2);
        let seq = c.set_goal(scene.goal).unwrap();

        let mut closest_plate = f64::INFINITY;
        let mut closest_sphere = f64::INFINITY;
        let mut planned = false;
        let mut sphere: Option<DVec3> = None;
        let mut tip_before: Option<DVec3> = None;
        let reached = follow(
            &mut c,
            ESCAPE_TIMEOUT,
            |c, s| {
                let q = s.q();
                closest_plate = closest_plate.min(reference.plate_distance_m(q, scene.plate_m));
                planned |= s.flags.contains(SolutionFlags::ESCAPE_PLANNING);
                let tip = reference.tip_m(q);
                if let Some(centre) = sphere {
                    closest_sphere = closest_sphere.min(reference.sphere_distance_m(q, centre));
                } else if s.flags.contains(SolutionFlags::ESCAPE_FOLLOWING)
                    && let Some(before) = tip_before
                    && (tip - before).length() > 2e-3
                {
                    // 12 cm ahead of the tip along its motion: on the way out.
                    let centre = tip + (tip - before).normalize() * 0.12;
                    if reference.sphere_distance_m(q, centre) > 0.03 {
                        c.move_obstacle(2, at(centre.to_array())).unwrap();
                        sphere = Some(centre);
                    }
                }
                tip_before = Some(tip);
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
        assert!(sphere.is_some(), "the sphere was never moved onto the path");
        assert!(closest_plate > 0.0, "touched the plate: {closest_plate} m");
        assert!(
            closest_sphere > 0.0,
            "touched the sphere: {closest_sphere} m"
        );
        eprintln!(
            "escape: reached; closest to the plate {closest_plate:.4} m, to the sphere {closest_sphere:.4} m"
        );
    });
}
