//! Bad obstacle shapes over the real shape topic, written with iceoryx2 directly (not through
//! the validating client): clouds with too few, coplanar, coincident, NaN or far points,
//! unknown kinds and ops, bad sizes (spheres, cylinders) and paddings, removals of unknown ids; and more obstacles than the
//! scene holds. Each is refused and counted, the scene keeps its previous obstacles, and the
//! loop runs on at its rate.

use std::time::Duration;

use cik_schemas::{ServiceKind, ShapeCommand, ShapeKind, ShapeOp};
use cik_tests::{
    IDENTITY, at, check, event_notifier, raw_node, shape_publisher, start_service, wait_stats,
    with_timeout,
};

/// A cube's corners plus its centre: a cloud with a proper hull.
fn cube(h: f64) -> Vec<[f64; 3]> {
    let mut pts = vec![[0.0; 3]];
    for x in [-h, h] {
        for y in [-h, h] {
            for z in [-h, h] {
                pts.push([x, y, z]);
            }
        }
    }
    pts
}

#[test]
fn bad_shape_commands_are_refused_and_the_scene_kept() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("badshape", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = service.connect().unwrap();
        c.add_sphere(1, 0.05, at([0.6, 0.5, 0.3])).unwrap();
        wait_stats(&mut c, Duration::from_secs(3), |s| s.obstacles == 1);

        let node = raw_node();
        let shapes = shape_publisher(&node, service.instance());
        let shapes_ready = event_notifier(&node, service.instance(), ServiceKind::ShapesReady);
        let cmd = |seq: u64, op: u32, id: u32, kind: u32, size: [f64; 4]| ShapeCommand {
            seq,
            op,
            id,
            kind,
            flags: 0,
            vertex_count: 0,
            reserved: 0,
            size,
            padding_m: 0.0,
            touch_links: 0,
            pose: at([-0.5, -0.5, 0.4]),
        };
        let add = ShapeOp::Add as u32;
        let cloud = ShapeKind::PointCloud as u32;
        let sphere = ShapeKind::Sphere as u32;
        let cylinder = ShapeKind::Cylinder as u32;
        let flat: Vec<[f64; 3]> = (0..20)
            .map(|i| [i as f64 * 0.01, (i % 5) as f64 * 0.01, 0.0])
            .collect();
        let mut nan = cube(0.05);
        nan[3][1] = f64::NAN;
        let mut far = cube(0.05);
        far[2][0] = 1e300;
        let bad: Vec<(ShapeCommand, Vec<[f64; 3]>)> = vec![
            (cmd(100, add, 10, cloud, [0.0; 4]), cube(0.05)[..3].to_vec()), // 3 points
            (cmd(101, add, 11, cloud, [0.0; 4]), flat),                     // coplanar
            (
                cmd(102, add, 12, cloud, [0.0; 4]),
                vec![[0.1, 0.2, 0.3]; 50],
            ), // one point, 50 times
            (cmd(103, add, 13, cloud, [0.0; 4]), nan),                      // a NaN point
            (cmd(104, add, 14, cloud, [0.0; 4]), far),                      // a point 1e300 m away
            (cmd(105, add, 15, 77, [0.1, 0.0, 0.0, 0.0]), vec![]),          // unknown kind
            (cmd(106, 99, 16, sphere, [0.1, 0.0, 0.0, 0.0]), vec![]),       // unknown op
            (cmd(107, add, 17, sphere, [-0.1, 0.0, 0.0, 0.0]), vec![]),     // negative radius
            (
                cmd(108, add, 18, sphere, [f64::INFINITY, 0.0, 0.0, 0.0]),
                vec![],
            ), // infinite radius
            (cmd(109, add, 19, sphere, [1e9, 0.0, 0.0, 0.0]), vec![]),      // 1e9 m radius
            (cmd(110, ShapeOp::Remove as u32, 999, 0, [0.0; 4]), vec![]),   // unknown id
            (cmd(111, add, 21, cylinder, [0.1, 0.0, 0.0, 0.0]), vec![]),    // zero radius
            (
                cmd(112, add, 22, cylinder, [f64::NAN, 0.05, 0.0, 0.0]),
                vec![],
            ), // NaN half height
            (cmd(113, add, 23, cylinder, [1e9, 0.05, 0.0, 0.0]), vec![]),   // 1e9 m half height
            (cmd(114, add, 24, cylinder, [0.0, 0.05, 0.0, 0.0]), vec![]),   // zero half height
            (
                ShapeCommand {
                    padding_m: -0.01,
                    ..cmd(115, add, 25, sphere, [0.1, 0.0, 0.0, 0.0])
                },
                vec![],
            ), // negative padding
            (
                ShapeCommand {
                    padding_m: f64::NAN,
                    ..cmd(116, add, 26, sphere, [0.1, 0.0, 0.0, 0.0])
                },
                vec![],
            ), // NaN padding
        ];
        let refused = bad.len() as u64;
        let before = wait_stats(&mut c, Duration::from_secs(3), |_| true);
        // In batches within the topic's buffer of 16 samples.
        let mut sent = 0;
        for batch in bad.chunks(8) {
            for (header, points) in batch {
                let sample = shapes.loan_slice_uninit(points.len()).unwrap();
                let mut sample = sample.write_from_slice(points);
                *sample.user_header_mut() = *header;
                sample.send().unwrap();
            }
            shapes_ready.notify().unwrap();
            sent += batch.len() as u64;
            wait_stats(&mut c, Duration::from_secs(5), |s| {
                s.shapes_refused >= before.shapes_refused + sent
            });
        }
        let after = wait_stats(&mut c, Duration::from_secs(5), |s| {
            s.shapes_refused >= before.shapes_refused + refused
        });
        assert_eq!(after.shapes_refused, before.shapes_refused + refused);
        assert_eq!(after.shapes_applied, before.shapes_applied);
        assert_eq!(
            after.obstacles, 1,
            "the sphere stays, nothing bad was added"
        );
        // A duplicated but sound cloud (the cube three times over) is accepted.
        let mut dup = cube(0.05);
        dup.extend(cube(0.05));
        dup.extend(cube(0.05));
        c.add_point_cloud(20, &dup, at([-0.5, -0.5, 0.4])).unwrap();
        let s = wait_stats(&mut c, Duration::from_secs(5), |s| s.obstacles == 2);
        assert_eq!(s.shapes_applied, before.shapes_applied + 1);
        // The loop kept its rate throughout.
        let s = wait_stats(&mut c, Duration::from_secs(3), |s| s.rate_hz > 450.0);
        assert!(s.rate_hz < 550.0, "rate {}", s.rate_hz);
        let sol = c.wait_solution(Duration::from_secs(1)).unwrap();
        check(&c, &sol);
    });
}

#[test]
fn more_obstacles_than_the_capacity_are_refused_and_none_is_lost() {
    with_timeout(Duration::from_secs(90), || {
        let service = start_service("capacity", &["--robot", "ur5"]);
        let mut c = service.connect().unwrap();
        let capacity = 256u32; // SceneSettings::default().capacity
        let extra = 6;
        // Back to back, far faster than the worker drains its queue: the client waits for
        // room instead of overwriting a command.
        for id in 0..capacity + extra {
            let k = f64::from(id);
            c.add_sphere(
                id,
                0.02,
                at([3.0 + 0.1 * (k % 20.0), 0.1 * (k / 20.0).floor(), 1.0]),
            )
            .unwrap();
        }
        let s = wait_stats(&mut c, Duration::from_secs(20), |s| {
            s.shapes_applied + s.shapes_refused >= u64::from(capacity + extra)
        });
        assert_eq!(s.shapes_applied, u64::from(capacity));
        assert_eq!(s.shapes_refused, u64::from(extra));
        assert_eq!(s.obstacles, capacity);
        // Removing one makes room for one more.
        c.remove_obstacle(0).unwrap();
        c.add_sphere(1000, 0.02, at([-3.0, 0.0, 1.0])).unwrap();
        let s = wait_stats(&mut c, Duration::from_secs(5), |s| {
            s.shapes_applied >= u64::from(capacity) + 2
        });
        assert_eq!(s.obstacles, capacity);
        // And it still answers goals.
        let seq = c
            .set_goal(cik_client::ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        let sol = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        check(&c, &sol);
    });
}
