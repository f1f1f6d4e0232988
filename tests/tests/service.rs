//! End-to-end tests of the real `cik-service` process: goals answered and reached, obstacles
//! avoided when moved into the arm's way, point clouds added and removed at 1 kHz, SIGTERM.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Client, ConnectError, SolutionFlags};
use cik_tests::{
    IDENTITY, at, check_solution, start_service, sweep_along_y, wait_stats, with_timeout,
};

#[test]
fn goals_are_answered_in_sequence_and_reached() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("goal", &["--robot", "ur5"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        let robot = c.robot_info().clone();
        assert_eq!(robot.dof(), 6);
        assert_eq!(robot.joint_names[0], "shoulder_pan_joint");
        assert_eq!(
            robot.chains,
            vec![("base_link".to_string(), "ee_link".to_string())]
        );
        let target = ChainTarget::relative([0.05, -0.04, 0.03], IDENTITY);
        let mut prev = None;
        let mut last = None;
        // 300 goals at about 200 Hz: the arm has time to get there within its velocity limits.
        for _ in 0..300 {
            let seq = c.set_goal(target).unwrap();
            let s = c
                .wait_for_goal(seq, Duration::from_secs(2))
                .expect("a solution answering the goal");
            assert_eq!(
                s.goal_seq, seq,
                "the solution must answer the goal just sent"
            );
            check_solution(&robot, prev.as_ref(), &s, 0.1);
            prev = Some(s);
            last = Some(s);
            std::thread::sleep(Duration::from_millis(5));
        }
        let s = last.unwrap();
        assert!(
            s.position_error_m < 1e-3,
            "goal not reached: {} m",
            s.position_error_m
        );
        assert!(
            s.flags.contains(SolutionFlags::CONVERGED)
                || s.flags.contains(SolutionFlags::ITERATION_CAP)
        );
        // The status's start pose of the tip is what relative goals are offsets from: the same
        // goal given in the base frame is already reached.
        let start = robot.start_tip_poses[0];
        let p = start.position_m;
        let absolute = ChainTarget::absolute(
            [p[0] + 0.05, p[1] - 0.04, p[2] + 0.03],
            start.quaternion_xyzw,
        );
        let seq = c.set_goal(absolute).unwrap();
        let s = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        check_solution(&robot, prev.as_ref(), &s, 0.1);
        assert!(
            s.position_error_m < 1e-3 && s.rotation_error_rad < 1e-2,
            "the absolute twin of the relative goal is {} m, {} rad away",
            s.position_error_m,
            s.rotation_error_rad
        );
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.goals_answered >= 301);
        assert_eq!(
            stats.goals_received,
            stats.goals_answered + stats.goals_superseded
        );
    });
}

#[test]
fn a_sphere_moved_into_the_arm_is_avoided() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("move", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        // The forearm of the UR5 at its start passes near (0.35, -0.02, 0.48).
        let target = [0.35, -0.02, 0.48];
        let from = [target[0], target[1] - 0.6, target[2]];
        c.add_sphere(1, 0.06, at(from)).unwrap();
        c.set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        std::thread::sleep(Duration::from_millis(200));
        // 1 mm per solution into the arm and through where the forearm was: 0.5 m/s at the
        // service's 500 Hz.
        let closest = sweep_along_y(&mut c, 1, from, 500.0);
        assert!(
            closest < 0.15,
            "the sphere never came near the arm ({closest} m): the test proves nothing"
        );
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.poses_applied > 100);
        assert_eq!(stats.poses_refused, 0);
    });
}

fn blob(n: usize) -> Vec<[f64; 3]> {
    (0..n)
        .map(|i| {
            let t = i as f64;
            let (a, b) = (
                t * 0.618_033_988_7 * std::f64::consts::TAU,
                (t * 0.414_213_562_3).fract(),
            );
            let r = 0.1 * (1.0 - 0.5 * b);
            [
                r * a.cos() * (1.0 - b * b).sqrt() * 1.2,
                r * a.sin() * (1.0 - b * b).sqrt(),
                r * (2.0 * b - 1.0),
            ]
        })
        .collect()
}

#[test]
fn point_clouds_are_added_and_removed_at_1khz_without_missed_cycles() {
    with_timeout(Duration::from_secs(90), || {
        let service = start_service(
            "cloud",
            &[
                "--robot",
                "ur5",
                "--rate-hz",
                "1000",
                "--cpu",
                "1",
                "--rt-priority",
                "20",
            ],
        );
        let mut c = Client::connect(service.instance()).expect("connect");
        c.set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        std::thread::sleep(Duration::from_millis(300));
        let before = wait_stats(&mut c, Duration::from_secs(3), |s| s.cycles > 0);
        // A big cloud, so that building its hull on the solver thread could not hide: it takes
        // several periods.
        let cloud = blob(1_000_000);
        let mut worst_lateness_ns = 0u64;
        let mut build_ns = u64::MAX;
        let mut windows = BTreeSet::new();
        for round in 0..4u32 {
            c.add_point_cloud(10 + round, &cloud, at([0.6, 0.5, 0.3]))
                .unwrap();
            let deadline = Instant::now() + Duration::from_secs(10);
            loop {
                let s = c.stats().unwrap();
                if windows.insert(s.published_ns) {
                    worst_lateness_ns = worst_lateness_ns.max(s.stats.max_lateness_ns);
                }
                if s.stats.obstacles == 1 {
                    build_ns = build_ns.min(s.stats.last_shape_build_ns);
                    break;
                }
                assert!(
                    Instant::now() < deadline,
                    "the cloud never arrived: {:?}",
                    s.stats
                );
                std::thread::sleep(Duration::from_millis(5));
            }
            c.remove_obstacle(10 + round).unwrap();
            std::thread::sleep(Duration::from_millis(100));
        }
        // Every status window that covered a build, and the one after.
        let after = wait_stats(&mut c, Duration::from_secs(3), |s| {
            s.shapes_applied >= 8 + before.shapes_applied
        });
        let end = Instant::now() + Duration::from_millis(1100);
        while Instant::now() < end {
            let s = c.stats().unwrap();
            if windows.insert(s.published_ns) {
                worst_lateness_ns = worst_lateness_ns.max(s.stats.max_lateness_ns);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(after.shapes_refused, 0);
        assert!(
            build_ns > 3_000_000,
            "a 1M-point hull should take milliseconds, took {build_ns} ns"
        );
        assert!(
            (after.rate_hz - 1000.0).abs() < 50.0,
            "loop rate {} Hz",
            after.rate_hz
        );
        // Had a hull been built on the solver thread, a cycle would have woken at least the
        // build time late.
        assert!(
            worst_lateness_ns < build_ns / 2,
            "a cycle woke {worst_lateness_ns} ns late while hulls of {build_ns} ns were built"
        );
        eprintln!(
            "hull build {build_ns} ns, worst cycle lateness {worst_lateness_ns} ns, realtime {}, overruns {} -> {}",
            after.realtime, before.overruns, after.overruns
        );
    });
}

#[test]
fn sigterm_stops_the_service_within_a_second() {
    with_timeout(Duration::from_secs(60), || {
        for args in [
            vec!["--robot", "ur5"],
            vec!["--robot", "ur5", "--rate-hz", "1000"],
        ] {
            let mut service = start_service("term", &args);
            let mut c = Client::connect(service.instance()).unwrap();
            c.set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
                .unwrap();
            std::thread::sleep(Duration::from_millis(100));
            let status = service
                .terminate(Duration::from_secs(1))
                .expect("exits within a second of SIGTERM");
            assert!(status.success(), "non-zero exit after SIGTERM: {status}");
        }
    });
}

#[test]
fn connecting_to_an_absent_service_is_a_typed_error() {
    with_timeout(Duration::from_secs(20), || {
        let e = Client::connect("no-such-instance-here").unwrap_err();
        assert_eq!(
            e,
            ConnectError::ServiceAbsent("no-such-instance-here".into())
        );
        assert!(matches!(
            Client::connect("bad/name").unwrap_err(),
            ConnectError::InvalidInstance(_)
        ));
    });
}

#[test]
fn clients_reconnect_by_themselves_when_the_service_restarts() {
    with_timeout(Duration::from_secs(90), || {
        let instance = cik_tests::unique_instance("restart");
        let mut first = cik_tests::start_service_as(&instance, &["--robot", "ur5"]);
        let mut c = Client::connect(&instance).expect("connect");
        c.add_sphere(3, 0.05, at([0.6, 0.4, 0.3])).unwrap();
        let seq = c
            .set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        let s = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        cik_tests::check(&c, &s);
        first.kill().unwrap(); // SIGKILL: no cleanup at all
        let _second = cik_tests::start_service_as(&instance, &["--robot", "ur5"]);
        // The same client object resumes: goals are answered again, and the obstacle it had
        // added is back in the new service's scene.
        let deadline = Instant::now() + Duration::from_secs(20);
        let answered = loop {
            if let Ok(seq) = c.set_goal(ChainTarget::relative([0.01, 0.0, 0.0], IDENTITY))
                && let Ok(s) = c.wait_for_goal(seq, Duration::from_millis(300))
            {
                cik_tests::check(&c, &s);
                break s;
            }
            assert!(
                Instant::now() < deadline,
                "the client never got an answer from the restarted service"
            );
            std::thread::sleep(Duration::from_millis(50));
        };
        assert!(answered.q().iter().all(|v| v.is_finite()));
        let stats = wait_stats(&mut c, Duration::from_secs(5), |s| s.obstacles == 1);
        assert_eq!(stats.shapes_refused, 0);
    });
}
