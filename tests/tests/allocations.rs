//! The real service's solver loop never calls the system allocator after start-up: its own
//! counter, published in the status, stays constant over 10,000 solving cycles at 1 kHz with
//! goals and obstacle poses streaming in, among obstacles of every kind (a mesh that the wrist
//! may touch included), and a viewer reading the view topics; and while it escapes dead ends:
//! a plan computed on the planner thread and followed by the loop, there and back.

use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Client, SolutionFlags};
use cik_tests::{IDENTITY, at, check_solution, start_service, wait_stats, with_timeout};

#[test]
fn the_solver_loop_allocates_nothing_over_10_s_at_1_khz() {
    with_timeout(Duration::from_secs(90), || {
        let service = start_service("alloc", &["--robot", "ur5", "--rate-hz", "1000"]);
        let mut c = service.connect().unwrap();
        let robot = c.robot_info().clone();
        c.add_sphere(1, 0.05, at([0.6, 0.4, 0.3])).unwrap();
        c.add_box(2, [0.05, 0.05, 0.05], at([-0.5, 0.4, 0.3]))
            .unwrap();
        c.set_padding(3, 0.02).unwrap();
        c.add_cylinder(3, 0.1, 0.04, at([0.5, -0.4, 0.3])).unwrap();
        // A hull too, so the scene views the loop publishes carry vertices; and a viewer
        // reading them, so the frames and scene views go out to a subscriber.
        let cloud: Vec<[f64; 3]> = (0..64)
            .map(|i| {
                let t = f64::from(i) * 0.9;
                [0.04 * t.sin(), 0.04 * t.cos(), 0.03 * (0.5 * t).sin()]
            })
            .collect();
        c.add_point_cloud(4, &cloud, at([-0.5, -0.4, 0.4])).unwrap();
        let mut viewer = cik_client::ViewSubscriber::connect(service.instance()).unwrap();
        // A mesh (a tetrahedron's hull) the wrist may touch, near the tip.
        c.allow_touch(5, &["wrist_3_link"]).unwrap();
        let tetra = [
            [0.0, 0.0, 0.0],
            [0.1, 0.0, 0.0],
            [0.0, 0.1, 0.0],
            [0.0, 0.0, 0.1],
        ];
        let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        c.add_mesh(5, &tetra, &faces, at([0.55, -0.1, 0.45]), false)
            .unwrap();
        let stream = |c: &mut Client, t_s: f64| {
            let x = 0.05 * (t_s * 2.0).sin();
            c.set_goal(ChainTarget::relative([x, 0.0, 0.02], IDENTITY))
                .unwrap();
            c.move_obstacle(1, at([0.6, 0.4 + x, 0.3])).unwrap();
        };
        // Warm-up: connections made, the obstacles in the scene, the allocator's cache filled.
        let started = Instant::now();
        while started.elapsed() < Duration::from_millis(1500) {
            stream(&mut c, started.elapsed().as_secs_f64());
            std::thread::sleep(Duration::from_millis(1));
        }
        let before = wait_stats(&mut c, Duration::from_secs(3), |s| {
            s.shapes_applied >= 5 && s.goals_answered > 500
        });
        // The counter is live: iceoryx2's first sample loan and the connections reached the
        // heap before the cache was warm.
        assert!(
            before.loop_allocations > 0,
            "the allocation counter never counted: it proves nothing"
        );
        // Measured over a count of solving cycles, not a time: a stalled host only makes the
        // window longer (statuses come about once a second).
        let mut prev = None;
        let mut n = 0u64;
        let mut cycles = before.cycles;
        let mut scenes = 0u32;
        let deadline = Instant::now() + Duration::from_secs(60);
        while cycles < before.cycles + 10_000 {
            assert!(
                Instant::now() < deadline,
                "only {} solving cycles in 60 s at 1 kHz",
                cycles - before.cycles
            );
            stream(&mut c, started.elapsed().as_secs_f64());
            n += 1;
            if let Some(s) = c.latest_solution() {
                check_solution(&robot, prev.as_ref(), &s, 0.1);
                prev = Some(s);
            }
            if let Some(status) = c.stats() {
                cycles = status.stats.cycles;
            }
            let _ = viewer.latest_frame();
            if let Some(scene) = viewer.latest_scene() {
                scenes += 1;
                assert_eq!(scene.header.obstacle_count, 5);
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        // The obstacle moves every cycle, so the scene view went out at its frame rate.
        assert!(scenes > 10, "only {scenes} scene views in 10,000 cycles");
        let after = wait_stats(&mut c, Duration::from_secs(3), |s| {
            s.goals_received >= before.goals_received + n
        });
        assert!(after.poses_applied >= before.poses_applied + n);
        assert_eq!(
            after.loop_allocations,
            before.loop_allocations,
            "the solver loop called the system allocator {} times in 10 s",
            after.loop_allocations - before.loop_allocations
        );
        assert_eq!(
            after.goals_received,
            after.goals_answered + after.goals_superseded
        );
    });
}

/// Follows the solutions to goal `seq` until one is within 1 cm of it with no escape under way
/// (every one checked against the robot's limits); returns whether an escape was planned and
/// whether one was followed on the way.
fn reach(c: &mut Client, seq: u64, timeout: Duration) -> (bool, bool) {
    let robot = c.robot_info().clone();
    let escaping = SolutionFlags::ESCAPE_PLANNING | SolutionFlags::ESCAPE_FOLLOWING;
    let deadline = Instant::now() + timeout;
    let (mut planned, mut followed) = (false, false);
    let mut prev = None;
    loop {
        assert!(
            Instant::now() < deadline,
            "goal {seq} not reached: {prev:?}"
        );
        if let Some(s) = c.latest_solution() {
            check_solution(&robot, prev.as_ref(), &s, 0.1);
            if s.goal_seq >= seq {
                planned |= s.flags.contains(SolutionFlags::ESCAPE_PLANNING);
                followed |= s.flags.contains(SolutionFlags::ESCAPE_FOLLOWING);
                if s.position_error_m < 0.01 && s.flags.0 & escaping == 0 {
                    return (planned, followed);
                }
            }
            prev = Some(s);
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

#[test]
fn the_solver_loop_allocates_nothing_while_an_escape_is_planned_and_followed() {
    with_timeout(Duration::from_secs(150), || {
        let service = start_service("alloc-escape", &["--robot", "ur5", "--rate-hz", "1000"]);
        let mut c = service.connect().unwrap();
        let start = c.robot_info().start_tip_poses[0];
        let p0 = start.position_m;
        // A plate under the tip and a goal under the plate: a dead end for the solver alone.
        let below = |dz: f64| [p0[0], p0[1], p0[2] - dz];
        c.add_box(1, [0.10, 0.12, 0.01], at(below(0.115))).unwrap();
        c.add_sphere(2, 0.05, at([-0.5, 0.4, 0.3])).unwrap();
        // Warm-up: goals near the start, the connections made, the allocator's cache filled.
        let started = Instant::now();
        while started.elapsed() < Duration::from_millis(1500) {
            let x = 0.03 * (started.elapsed().as_secs_f64() * 2.0).sin();
            c.set_goal(ChainTarget::relative([x, 0.0, 0.02], IDENTITY))
                .unwrap();
            std::thread::sleep(Duration::from_millis(1));
        }
        let before = wait_stats(&mut c, Duration::from_secs(3), |s| {
            s.shapes_applied >= 2 && s.goals_answered > 500
        });
        assert!(
            before.loop_allocations > 0,
            "the allocation counter never counted: it proves nothing"
        );
        // Under the plate and back above it: each way a dead end, planned and followed.
        let under = c
            .set_goal(ChainTarget::absolute(below(0.215), start.quaternion_xyzw))
            .unwrap();
        let (planned, followed) = reach(&mut c, under, Duration::from_secs(60));
        assert!(planned && followed, "no escape under the plate");
        let above = c
            .set_goal(ChainTarget::absolute(below(0.0), start.quaternion_xyzw))
            .unwrap();
        reach(&mut c, above, Duration::from_secs(60));
        let after = wait_stats(&mut c, Duration::from_secs(5), |s| {
            s.escape_succeeded > before.escape_succeeded && s.cycles > before.cycles + 1000
        });
        assert!(after.escape_planned > before.escape_planned, "{after:?}");
        assert_eq!(
            after.loop_allocations,
            before.loop_allocations,
            "the solver loop called the system allocator {} times while escaping",
            after.loop_allocations - before.loop_allocations
        );
    });
}
