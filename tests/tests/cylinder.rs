//! Cylinder obstacles through the Rust client against the real service: a cylinder moved into
//! the arm is avoided, and bad cylinders are refused (by the client when it can tell, by the
//! service and counted otherwise) while the loop runs on.

use std::time::Duration;

use cik_client::{ChainTarget, Client, ObstacleError};
use cik_tests::{IDENTITY, at, start_service, sweep_along_y, wait_stats, with_timeout};

#[test]
fn a_cylinder_moved_into_the_arm_is_avoided() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("cylmove", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        // The forearm of the UR5 at its start passes near (0.35, -0.02, 0.48): an upright
        // cylinder 20 cm tall, 4 cm in radius, swept along y through it at 0.5 m/s.
        let target = [0.35, -0.02, 0.48];
        let from = [target[0], target[1] - 0.6, target[2]];
        c.add_cylinder(1, 0.1, 0.04, at(from)).unwrap();
        wait_stats(&mut c, Duration::from_secs(3), |s| s.obstacles == 1);
        c.set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        std::thread::sleep(Duration::from_millis(200));
        let closest = sweep_along_y(&mut c, 1, from, 500.0);
        eprintln!("closest approach of the cylinder: {closest} m");
        assert!(
            closest < 0.15,
            "the cylinder never came near the arm ({closest} m): the test proves nothing"
        );
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.poses_applied > 100);
        assert_eq!(stats.poses_refused, 0);
        assert_eq!(stats.shapes_refused, 0);
    });
}

#[test]
fn bad_cylinders_are_refused_and_counted() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("cylbad", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        // The client refuses what it can tell is wrong, before sending.
        for (h, r) in [(0.1, 0.0), (0.0, 0.05), (f64::NAN, 0.05), (0.1, -1.0)] {
            assert!(
                matches!(
                    c.add_cylinder(5, h, r, at([1.0, 1.0, 1.0])),
                    Err(ObstacleError::Invalid { id: 5, .. })
                ),
                "half height {h}, radius {r} was sent"
            );
        }
        c.add_cylinder(1, 0.1, 0.04, at([1.0, 1.0, 1.0])).unwrap();
        let before = wait_stats(&mut c, Duration::from_secs(3), |s| s.obstacles == 1);
        // Beyond the service's size bound (1e4 m): sent, refused and counted.
        let seq = c.add_cylinder(2, 1e9, 0.05, at([1.0, -1.0, 1.0])).unwrap();
        let after = wait_stats(&mut c, Duration::from_secs(5), |s| {
            s.shapes_refused > before.shapes_refused
        });
        assert_eq!(after.shapes_refused, before.shapes_refused + 1);
        assert_eq!(after.last_refused_shape_seq, seq);
        assert_eq!(
            after.obstacles, 1,
            "the good cylinder stays, the bad one is not added"
        );
        let s = wait_stats(&mut c, Duration::from_secs(3), |s| s.rate_hz > 450.0);
        assert!(s.rate_hz < 550.0, "rate {}", s.rate_hz);
    });
}
