//! Triangle-mesh obstacles and touch-allowed links through the Rust client against the real
//! service: a mesh (one hull) and a non-convex mesh (convex parts) swept into the arm are
//! avoided, and once the first is gone the arm goes back to where it was; malformed meshes are refused by the client when it can tell, and by the service
//! (typed in the status, counted) when sent raw; and a gripper link allowed to touch an
//! object reaches a goal on its surface that the clearance keeps it from otherwise, while
//! the other links keep their clearance.

use std::time::Duration;

use cik_client::{ChainTarget, Client, ObstacleError, PoseMsg};
use cik_schemas::{
    ServiceKind, ShapeCommand, ShapeFlags, ShapeKind, ShapeOp, ShapeRefusal, SolutionFlags,
};
use cik_tests::{
    IDENTITY, at, check, event_notifier, poll_until, raw_node, shape_publisher, start_service,
    sweep_along_y, wait_stats, with_timeout,
};

/// A box mesh with these half extents, centred on the origin: 8 vertices, 12 triangles.
fn box_mesh(h: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let v = (0..8)
        .map(|i| {
            let s = |bit: u32| if i >> bit & 1 == 1 { 1.0 } else { -1.0 };
            [s(0) * h[0], s(1) * h[1], s(2) * h[2]]
        })
        .collect();
    // Two triangles per face: the faces x-, x+, y-, y+, z-, z+ by their corner indices.
    let faces = [
        [0, 2, 6, 4],
        [1, 5, 7, 3],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 1, 3, 2],
        [4, 6, 7, 5],
    ];
    let t = faces
        .iter()
        .flat_map(|[a, b, c, d]| [[*a, *b, *c], [*a, *c, *d]])
        .collect();
    (v, t)
}

/// An upright U (a channel open at the top), 20 cm wide, 16 cm tall, 8 cm deep, walls 3 cm:
/// non-convex, so its decomposition has several parts and its notch stays free.
fn channel_mesh() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    // Profile in the x-z plane (counter-clockwise), extruded along y from -0.04 to 0.04.
    let profile = [
        [-0.1, -0.08],
        [0.1, -0.08],
        [0.1, 0.08],
        [0.07, 0.08],
        [0.07, -0.05],
        [-0.07, -0.05],
        [-0.07, 0.08],
        [-0.1, 0.08],
    ];
    let n = profile.len() as u32;
    let mut v = Vec::new();
    for y in [-0.04, 0.04] {
        v.extend(profile.iter().map(|[x, z]| [*x, y, *z]));
    }
    let mut t = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        t.push([i, j, n + j]);
        t.push([i, n + j, n + i]);
    }
    // The two caps as convex pieces of the profile: the floor and the two walls.
    for [a, b, c, d] in [[0, 1, 4, 5], [1, 2, 3, 4], [5, 6, 7, 0]] {
        t.push([a, c, b]);
        t.push([a, d, c]);
        t.push([n + a, n + b, n + c]);
        t.push([n + a, n + c, n + d]);
    }
    (v, t)
}

/// A mesh's vertices and triangles, borrowed.
type MeshRef<'a> = (&'a [[f64; 3]], &'a [[u32; 3]]);

/// A raw mesh command: its flags, touch mask, vertex count and slice, and the reason the
/// service must give for refusing it.
type RawMesh = (u32, u64, (u32, Vec<[f64; 3]>), ShapeRefusal);

fn pose(position_m: [f64; 3], quaternion_xyzw: [f64; 4]) -> PoseMsg {
    PoseMsg {
        position_m,
        quaternion_xyzw,
    }
}

#[test]
fn mesh_obstacles_moved_into_the_arm_are_avoided() {
    with_timeout(Duration::from_secs(90), || {
        let service = start_service("meshmove", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        // The UR5's forearm at its start passes near (0.35, -0.02, 0.48), as in the cylinder
        // test: a box mesh (one hull), then a channel (convex parts), swept along y through it.
        let target = [0.35, -0.02, 0.48];
        let from = [target[0], target[1] - 0.6, target[2]];
        let (v, t) = box_mesh([0.04, 0.04, 0.1]);
        c.add_mesh(1, &v, &t, at(from), false).unwrap();
        let s = wait_stats(&mut c, Duration::from_secs(3), |s| s.obstacles == 1);
        assert_eq!(s.last_hull_excess_m, 0.0, "a box's hull is exact");
        c.set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        std::thread::sleep(Duration::from_millis(200));
        let closest = sweep_along_y(&mut c, 1, from, 500.0);
        eprintln!("closest approach of the box mesh: {closest} m");
        assert!(
            closest < 0.15,
            "the mesh never came near the arm ({closest} m): the test proves nothing"
        );
        c.remove_obstacle(1).unwrap();
        // The box pushed the arm off its goal (a dead end while it passed: an escape may be
        // under way). With the box gone the arm goes back the direct way, to the goal's
        // configuration it left, not round to another branch of its IK.
        let start = c.robot_info().start.clone();
        let escaping = SolutionFlags::ESCAPE_PLANNING | SolutionFlags::ESCAPE_FOLLOWING;
        let back = poll_until(
            Duration::from_secs(10),
            Duration::from_millis(20),
            || c.wait_solution(Duration::from_secs(1)).ok(),
            |s| s.position_error_m < 1e-3 && s.flags.0 & escaping == 0,
        )
        .unwrap_or_else(|s| panic!("not back at the goal: {s:?}"));
        let off = back
            .q()
            .iter()
            .zip(&start)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            off < 0.05,
            "back at the goal {off} rad from where it left it"
        );

        let (v, t) = channel_mesh();
        c.add_mesh(2, &v, &t, at(from), true).unwrap();
        let s = wait_stats(&mut c, Duration::from_secs(20), |s| {
            s.obstacles == 1 && s.shapes_applied >= 3
        });
        assert!(
            s.last_hull_excess_m <= 0.002 + 1e-9,
            "{}",
            s.last_hull_excess_m
        );
        let closest = sweep_along_y(&mut c, 2, from, 500.0);
        eprintln!("closest approach of the decomposed channel: {closest} m");
        assert!(closest < 0.15, "the channel never came near ({closest} m)");
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.poses_applied > 1000);
        assert_eq!(stats.poses_refused, 0);
        assert_eq!(stats.shapes_refused, 0);
    });
}

#[test]
fn malformed_meshes_are_refused_typed_and_counted() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("meshbad", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        let (v, t) = box_mesh([0.05; 3]);
        let far = at([1.0, 1.0, 1.0]);
        // The client refuses what it can tell is wrong, before sending.
        let mut nan = v.clone();
        nan[3][2] = f64::NAN;
        let mut repeated = t.clone();
        repeated[4] = [2, 2, 5];
        let cases: [MeshRef<'_>; 5] = [
            (&[], &t),
            (&v, &[]),
            (&v, &[[0, 1, 8]]),
            (&nan, &t),
            (&v, &repeated),
        ];
        for (k, (vertices, triangles)) in cases.iter().enumerate() {
            assert!(
                matches!(
                    c.add_mesh(9, vertices, triangles, far, false),
                    Err(ObstacleError::Invalid { id: 9, .. })
                ),
                "case {k} was sent"
            );
        }
        assert!(matches!(
            c.allow_touch(9, &["wrist_3_link", "no_such_link"]),
            Err(ObstacleError::UnknownLink { id: 9, .. })
        ));
        c.add_mesh(1, &v, &t, far, false).unwrap();
        wait_stats(&mut c, Duration::from_secs(3), |s| s.obstacles == 1);

        // Raw commands, past the client's checks: each refused with its reason.
        let node = raw_node();
        let shapes = shape_publisher(&node, service.instance());
        let shapes_ready = event_notifier(&node, service.instance(), ServiceKind::ShapesReady);
        let mesh = |vertices: &[[f64; 3]], triangles: &[[f64; 3]]| {
            let mut points = vertices.to_vec();
            points.extend_from_slice(triangles);
            (vertices.len() as u32, points)
        };
        let tri: Vec<[f64; 3]> = t.iter().map(|t| t.map(f64::from)).collect();
        let line = [
            [0.0, 0.0, 0.0],
            [0.1, 0.0, 0.0],
            [0.2, 0.0, 0.0],
            [0.0, 0.1, 0.0],
        ];
        let mut inf = v.clone();
        inf[0][0] = f64::INFINITY;
        let flat = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]];
        let cases: Vec<RawMesh> = vec![
            (0, 0, (0, tri.clone()), ShapeRefusal::MeshEmpty), // no vertex
            (0, 0, mesh(&v, &[]), ShapeRefusal::MeshEmpty),    // no triangle
            (0, 0, mesh(&v, &[[0.0, 1.0, 8.0]]), ShapeRefusal::MeshIndex),
            (0, 0, mesh(&v, &[[0.0, 1.5, 2.0]]), ShapeRefusal::MeshIndex),
            (0, 0, mesh(&v, &[[0.0, -1.0, 2.0]]), ShapeRefusal::MeshIndex),
            (
                0,
                0,
                mesh(&v, &[[0.0, 3.0, 3.0]]),
                ShapeRefusal::MeshDegenerate,
            ),
            (
                0,
                0,
                mesh(&line, &[[0.0, 1.0, 2.0]]),
                ShapeRefusal::MeshDegenerate,
            ),
            (0, 0, mesh(&nan, &tri), ShapeRefusal::MeshVertex),
            (0, 0, mesh(&inf, &tri), ShapeRefusal::MeshVertex),
            (
                0,
                0,
                mesh(&flat, &[[0.0, 1.0, 2.0]]),
                ShapeRefusal::MeshHull,
            ),
            (0, 1 << 40, mesh(&v, &tri), ShapeRefusal::TouchLinks),
            (4, 0, mesh(&v, &tri), ShapeRefusal::Kind), // a flag no one defined
        ];
        let before = wait_stats(&mut c, Duration::from_secs(3), |_| true);
        for (k, (flags, touch_links, (vertex_count, points), reason)) in
            cases.into_iter().enumerate()
        {
            let seq = 100 + k as u64;
            let header = ShapeCommand {
                seq,
                op: ShapeOp::Add as u32,
                id: 10 + k as u32,
                kind: ShapeKind::Mesh as u32,
                flags,
                vertex_count,
                touch_links,
                pose: at([-0.5, -0.5, 0.4]),
                ..ShapeCommand::default()
            };
            let sample = shapes.loan_slice_uninit(points.len()).unwrap();
            let mut sample = sample.write_from_slice(&points);
            *sample.user_header_mut() = header;
            sample.send().unwrap();
            shapes_ready.notify().unwrap();
            let s = wait_stats(&mut c, Duration::from_secs(5), |s| {
                s.last_refused_shape_seq == seq
            });
            assert_eq!(
                ShapeRefusal::from_wire(s.last_refused_shape_reason),
                Some(reason),
                "case {k}"
            );
            assert_eq!(s.shapes_refused, before.shapes_refused + k as u64 + 1);
        }
        // The decompose flag on a sphere means nothing: refused.
        let header = ShapeCommand {
            seq: 200,
            op: ShapeOp::Add as u32,
            id: 40,
            kind: ShapeKind::Sphere as u32,
            flags: ShapeFlags::DECOMPOSE,
            size: [0.1, 0.0, 0.0, 0.0],
            pose: at([-0.5, -0.5, 0.4]),
            ..ShapeCommand::default()
        };
        let sample = shapes.loan_slice_uninit(0).unwrap();
        let mut sample = sample.write_from_slice(&[]);
        *sample.user_header_mut() = header;
        sample.send().unwrap();
        shapes_ready.notify().unwrap();
        let s = wait_stats(&mut c, Duration::from_secs(5), |s| {
            s.last_refused_shape_seq == 200
        });
        assert_eq!(
            ShapeRefusal::from_wire(s.last_refused_shape_reason),
            Some(ShapeRefusal::Kind)
        );
        assert_eq!(s.shapes_applied, before.shapes_applied);
        assert_eq!(s.obstacles, 1, "the good mesh stays, no bad one was added");
        let s = wait_stats(&mut c, Duration::from_secs(3), |s| s.rate_hz > 450.0);
        assert!(s.rate_hz < 550.0, "rate {}", s.rate_hz);
        let sol = c.wait_solution(Duration::from_secs(1)).unwrap();
        check(&c, &sol);
    });
}

/// Rotates `v` by the unit quaternion `q` (x, y, z, w).
fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let [x, y, z, w] = q;
    let u = [x, y, z];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [0, 1, 2].map(|i| v[i] + w * t[i] + ut[i])
}

#[test]
fn a_touch_allowed_gripper_reaches_the_objects_surface() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("meshtouch", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        // The goal: the tip 5 cm ahead along its own x axis (the UR5 ee_link's tool axis),
        // orientation kept; the object (a box mesh aligned with the tool) has its near face
        // exactly there, so the tip touching it is the grasp.
        let (p0, q0) = {
            let start = c.robot_info().start_tip_poses[0];
            (start.position_m, start.quaternion_xyzw)
        };
        let ahead = rotate(q0, [1.0, 0.0, 0.0]);
        let along = |d: f64| [0, 1, 2].map(|i| p0[i] + d * ahead[i]);
        let (v, t) = box_mesh([0.05, 0.04, 0.04]);
        c.add_mesh(1, &v, &t, pose(along(0.10), q0), false).unwrap();
        wait_stats(&mut c, Duration::from_secs(3), |s| s.obstacles == 1);
        let offset = ahead.map(|a| 0.05 * a);
        // Solves toward the goal for 1.5 s at 500 Hz (far longer than the 5 cm move takes);
        // unless `from_inside`, no solution may report a penetration.
        let settle = |c: &mut Client, from_inside: bool| {
            let seq = c.set_goal(ChainTarget::relative(offset, IDENTITY)).unwrap();
            c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
            let mut last = None;
            for _ in 0..750 {
                let s = c.wait_solution(Duration::from_secs(1)).unwrap();
                check(c, &s);
                assert!(
                    from_inside || s.min_distance_m >= 0.0,
                    "penetration {}",
                    s.min_distance_m
                );
                last = Some(s);
            }
            last.unwrap()
        };
        // Every link keeps the clearance: the wrist stops short of the face.
        let held = settle(&mut c, false);
        eprintln!(
            "clearance for all: tip {:.1} mm from its goal, {:.1} mm from the object",
            held.position_error_m * 1e3,
            held.min_distance_m * 1e3
        );
        assert!(
            held.position_error_m > 0.01,
            "the tip reached the surface ({} m) with every link's clearance: the test proves nothing",
            held.position_error_m
        );
        // The gripper's links may touch: the tip reaches the surface.
        let before = wait_stats(&mut c, Duration::from_secs(3), |_| true);
        c.allow_touch(1, &["wrist_3_link", "ee_link"])
            .unwrap()
            .expect("the mesh is sent again");
        wait_stats(&mut c, Duration::from_secs(5), |s| {
            s.shapes_applied > before.shapes_applied
        });
        let touching = settle(&mut c, false);
        eprintln!(
            "gripper may touch: tip {:.2} mm from its goal, other links {:.1} mm from the object",
            touching.position_error_m * 1e3,
            touching.min_distance_m * 1e3
        );
        assert!(
            touching.position_error_m < 0.004,
            "the touch-allowed tip stayed {} m from the surface",
            touching.position_error_m
        );
        // The other links still keep clear of it.
        assert!(touching.min_distance_m > 0.0);
        // Forbidding the touch again finds the wrist inside the object: it is pushed back out,
        // to the clearance.
        let before = wait_stats(&mut c, Duration::from_secs(3), |_| true);
        c.allow_touch(1, &[]).unwrap();
        wait_stats(&mut c, Duration::from_secs(5), |s| {
            s.shapes_applied > before.shapes_applied
        });
        let again = settle(&mut c, true);
        assert!(again.position_error_m > 0.01, "{}", again.position_error_m);
        assert!(
            again.min_distance_m >= 0.0,
            "still inside: {}",
            again.min_distance_m
        );
        let s = wait_stats(&mut c, Duration::from_secs(3), |_| true);
        assert_eq!(s.shapes_refused, 0);
    });
}
