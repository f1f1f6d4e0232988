//! Scene clouds through the Rust client against the real service: a camera-like cloud of a
//! box on a plate, sent again at camera rate as it moves into the arm, is avoided and
//! replaces itself under its id; bad clouds are refused (by the client when it can tell, by
//! the service and counted otherwise) while the loop runs on.

use std::time::Duration;

use cik_client::{ChainTarget, Client, ObstacleError, SceneCloudOptions, Solution};
use cik_tests::{IDENTITY, at, check_solution, start_service, wait_stats, with_timeout};

/// A box (8 x 8 x 20 cm, centred on the origin) standing on a 12 x 12 cm plate, sampled every
/// 5 mm on the faces a camera around it sees (sides, top, the plate around it), with up to
/// 1 mm of deterministic noise.
fn box_on_plate() -> Vec<[f64; 3]> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut noise = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.002
    };
    let mut points = Vec::new();
    let steps = |from: f64, to: f64| {
        let n = ((to - from) / 0.005).round() as usize;
        (0..=n).map(move |i| from + (to - from) * i as f64 / n as f64)
    };
    for x in steps(-0.06, 0.06) {
        for y in steps(-0.06, 0.06) {
            if x.abs() > 0.04 || y.abs() > 0.04 {
                points.push([x, y, -0.1 + noise()]);
            }
        }
    }
    for t in steps(-0.04, 0.04) {
        for z in steps(-0.1, 0.1) {
            for p in [[t, -0.04, z], [t, 0.04, z], [-0.04, t, z], [0.04, t, z]] {
                points.push([p[0] + noise(), p[1] + noise(), p[2]]);
            }
        }
        for u in steps(-0.04, 0.04) {
            points.push([t, u, 0.1 + noise()]);
        }
    }
    points
}

#[test]
fn a_scene_cloud_sent_at_camera_rate_into_the_arm_is_avoided_and_replaced() {
    with_timeout(Duration::from_secs(90), || {
        let service = start_service("cloudmove", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        let robot = c.robot_info().clone();
        // The UR5's forearm at its start passes near (0.35, -0.02, 0.48): the box on its plate
        // swept along y through it at 0.5 m/s, its cloud sent again every 16 steps (about
        // 30 Hz), moved in between.
        let target = [0.35, -0.02, 0.48];
        let cloud = box_on_plate();
        let settings = SceneCloudOptions::default();
        let from = [target[0], target[1] - 0.6, target[2]];
        c.add_scene_cloud(1, &cloud, at(from), &settings).unwrap();
        let before = wait_stats(&mut c, Duration::from_secs(5), |s| s.obstacles == 1);
        c.set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        std::thread::sleep(Duration::from_millis(200));
        let mut prev: Option<Solution> = None;
        let (mut closest, mut sent) = (f64::INFINITY, 0u64);
        for k in 0..800 {
            let pose = at([from[0], from[1] + 0.001 * f64::from(k), from[2]]);
            if k % 16 == 0 {
                c.add_scene_cloud(1, &cloud, pose, &settings).unwrap();
                sent += 1;
            } else {
                c.move_obstacle(1, pose).unwrap();
            }
            let s = c.wait_solution(Duration::from_secs(1)).unwrap();
            check_solution(&robot, prev.as_ref(), &s, 1.0 / 500.0);
            assert!(
                s.min_distance_m >= 0.0,
                "penetration of {} m",
                s.min_distance_m
            );
            if s.min_distance_m.is_finite() {
                closest = closest.min(s.min_distance_m);
            }
            prev = Some(s);
        }
        eprintln!("closest approach of the scene cloud: {closest} m");
        assert!(
            closest < 0.15,
            "the cloud never came near the arm ({closest} m): the test proves nothing"
        );
        // Every cloud was built and swapped in under the one id: still one obstacle.
        let after = wait_stats(&mut c, Duration::from_secs(5), |s| {
            s.shapes_applied >= before.shapes_applied + sent
        });
        assert_eq!(after.obstacles, 1);
        assert_eq!(after.shapes_refused, 0);
        assert!(after.last_shape_build_ns > 0);
    });
}

#[test]
fn bad_scene_clouds_are_refused_and_counted() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("cloudbad", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        let far = at([1.5, 1.5, 1.0]);
        let ok = SceneCloudOptions::default();
        // The client refuses what it can tell is wrong, before sending.
        let mut nan = box_on_plate();
        nan[10][2] = f64::NAN;
        let negative = SceneCloudOptions {
            voxel_m: -0.01,
            ..ok
        };
        let too_many = SceneCloudOptions {
            max_parts: 1000,
            ..ok
        };
        for (points, settings) in [
            (Vec::new(), ok),
            (nan, ok),
            (box_on_plate(), negative),
            (box_on_plate(), too_many),
        ] {
            assert!(
                matches!(
                    c.add_scene_cloud(5, &points, far, &settings),
                    Err(ObstacleError::Invalid { id: 5, .. })
                ),
                "{} points, {settings:?} was sent",
                points.len()
            );
        }
        c.add_scene_cloud(1, &box_on_plate(), far, &ok).unwrap();
        let mut before = wait_stats(&mut c, Duration::from_secs(5), |s| s.obstacles == 1);
        // What only the service can tell: a cloud of one plane only (a tilted table top with
        // nothing on it), and settings out of its ranges. Each refused and counted, the good
        // cloud kept.
        let plane: Vec<[f64; 3]> = (0..2500)
            .map(|i| {
                let (u, v) = (f64::from(i % 50) * 0.01, f64::from(i / 50) * 0.01);
                [u, v, 0.3 * u - 0.2 * v]
            })
            .collect();
        let coarse = SceneCloudOptions { voxel_m: 5.0, ..ok };
        let loose = SceneCloudOptions {
            cluster_tolerance_m: 0.5,
            ..ok
        };
        for (points, settings) in [
            (plane, ok),
            (box_on_plate(), coarse),
            (box_on_plate(), loose),
        ] {
            let seq = c.add_scene_cloud(2, &points, far, &settings).unwrap();
            let refused = before.shapes_refused + 1;
            // Counted once, as this command, and nothing else changed.
            let after = wait_stats(&mut c, Duration::from_secs(5), |s| {
                s.shapes_refused == refused && s.last_refused_shape_seq == seq
            });
            assert_eq!(
                after.obstacles, 1,
                "the good cloud stays, the bad one is not added"
            );
            before = after;
        }
        let s = wait_stats(&mut c, Duration::from_secs(3), |s| s.rate_hz > 450.0);
        assert!(s.rate_hz < 550.0, "rate {}", s.rate_hz);
    });
}
