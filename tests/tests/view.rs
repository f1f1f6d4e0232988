//! The view topics against the real service: the robot model lists the capsules the solver
//! uses, frames place them where the solution's configuration puts the links and carry the
//! solution's clearance, the scene view shows obstacles as modelled (primitives with their
//! padding, a cloud's hull containing every point of the cloud) and follows their moves, and
//! more viewers than the service serves get a typed error.

use std::time::Duration;

use cik_client::{ChainTarget, Client, ConnectError, MAX_VIEWERS, ShapeKind, ViewSubscriber};
use cik_engine::{Kinematics, Robot, RobotSearchPath};
use cik_tests::{IDENTITY, at, robots_dir, start_service, wait_stats, with_timeout};

/// Reads `read` every 2 ms until it gives a value, for up to `timeout`.
fn poll_until<T>(timeout: Duration, mut read: impl FnMut() -> Option<T>) -> Option<T> {
    let deadline = std::time::Instant::now() + timeout;
    loop {
        if let Some(v) = read() {
            return Some(v);
        }
        if std::time::Instant::now() >= deadline {
            return None;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn ur5() -> Robot {
    Robot::load("ur5", &RobotSearchPath::new([robots_dir()])).expect("load ur5")
}

#[test]
fn the_view_shows_the_solvers_robot_and_scene() {
    with_timeout(Duration::from_secs(90), || {
        let service = start_service("view", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        let mut v = ViewSubscriber::connect(service.instance()).expect("viewer");
        let robot = ur5();

        // The model: every capsule of the solver's scene, in its link's frame.
        let model = *v.robot_model(Duration::from_secs(5)).expect("robot model");
        let capsules = robot.link_capsules();
        assert_eq!(model.capsules().len(), capsules.len());
        assert_eq!(model.capsules_truncated, 0);
        for (view, engine) in model.capsules().iter().zip(&capsules) {
            let name = model.link_names()[view.link as usize].as_str();
            assert_eq!(name, robot.model.links()[engine.link].name);
            assert_eq!(view.a_m, engine.a.to_array());
            assert_eq!(view.b_m, engine.b.to_array());
            assert_eq!(view.radius_m, engine.radius_m);
        }

        // A goal: the frames follow the solutions, link poses are the forward kinematics
        // of the solution's configuration, and the goal is the one sent.
        let offset = [0.05, -0.04, 0.03];
        let seq = c.set_goal(ChainTarget::relative(offset, IDENTITY)).unwrap();
        c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        let start_tip = c.robot_info().start_tip_poses[0].position_m;
        let frame = poll_until(Duration::from_secs(5), || {
            let f = v.latest_frame()?;
            let s = c.latest_solution()?;
            (s.cycle == f.cycle && s.goal_seq == seq).then_some((f, s))
        });
        let (frame, solution) = frame.expect("a frame of a solution to the goal");
        let mut kin = Kinematics::new(&robot.model);
        kin.update(&robot.model, solution.q()).unwrap();
        for (name, pose) in model.link_names().iter().zip(frame.link_poses()) {
            let link = robot
                .model
                .link_id(name.as_str())
                .expect("a link of the robot");
            let fk = kin.link_pose(link).translation.to_array();
            for k in 0..3 {
                assert!(
                    (pose.position_m[k] - fk[k]).abs() < 1e-9,
                    "{name:?} {pose:?} {fk:?}"
                );
            }
        }
        let goal = frame.goals()[0].position_m;
        for k in 0..3 {
            assert!((goal[k] - (start_tip[k] + offset[k])).abs() < 1e-9);
        }

        // A sphere: the clearances are the solution's, and the scene shows it padded.
        c.set_padding(1, 0.02).unwrap();
        let sphere_at = [0.3, -0.15, 0.45];
        c.add_sphere(1, 0.05, at(sphere_at)).unwrap();
        wait_stats(&mut c, Duration::from_secs(5), |s| s.obstacles == 1);
        let (frame, solution) = poll_until(Duration::from_secs(5), || {
            let f = v.latest_frame()?;
            let s = c.latest_solution()?;
            (s.cycle == f.cycle && s.min_distance_m < 0.9).then_some((f, s))
        })
        .expect("a frame with the sphere near");
        let nearest = frame
            .link_clearance_m()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        assert!(
            (nearest - solution.min_distance_m).abs() < 1e-9,
            "{nearest} vs {}",
            solution.min_distance_m
        );
        let scene = poll_until(Duration::from_secs(5), || {
            v.latest_scene().filter(|s| s.header.obstacle_count == 1)
        })
        .expect("a scene with the sphere");
        let part = scene.header.parts()[0];
        assert_eq!(part.id, 1);
        assert_eq!(ShapeKind::from_wire(part.kind), Some(ShapeKind::Sphere));
        assert_eq!(part.size[0], 0.05);
        assert_eq!(part.padding_m, 0.02);
        assert_eq!(part.pose.position_m, sphere_at);

        // A moved sphere is shown moved.
        let moved = [0.3, -0.25, 0.45];
        c.move_obstacle(1, at(moved)).unwrap();
        poll_until(Duration::from_secs(5), || {
            v.latest_scene().filter(|s| {
                s.header
                    .parts()
                    .first()
                    .is_some_and(|p| p.pose.position_m == moved)
            })
        })
        .expect("the moved sphere");

        // A cloud is shown as its hull: every point of the cloud inside the vertices' box,
        // and the hull no bigger than the cloud's box (it is the cloud's own hull).
        let mut cloud = Vec::new();
        for i in 0..200 {
            let t = f64::from(i) * 0.7;
            cloud.push([
                0.05 * t.sin(),
                0.04 * (1.3 * t).cos(),
                0.03 * (0.7 * t).sin(),
            ]);
        }
        c.add_point_cloud(2, &cloud, at([0.0, -0.5, 0.3])).unwrap();
        wait_stats(&mut c, Duration::from_secs(5), |s| s.obstacles == 2);
        let scene = poll_until(Duration::from_secs(5), || {
            v.latest_scene().filter(|s| s.header.obstacle_count == 2)
        })
        .expect("a scene with the cloud");
        let hull = scene
            .header
            .parts()
            .iter()
            .find(|p| p.id == 2)
            .copied()
            .expect("the cloud's part");
        assert_eq!(ShapeKind::from_wire(hull.kind), Some(ShapeKind::PointCloud));
        let first = hull.first_vertex as usize;
        let vertices = &scene.vertices[first..first + hull.vertex_count as usize];
        assert!(vertices.len() >= 4);
        for k in 0..3 {
            let lo = vertices.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
            let hi = vertices
                .iter()
                .map(|p| p[k])
                .fold(f64::NEG_INFINITY, f64::max);
            let clo = cloud.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
            let chi = cloud.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
            assert!(
                lo <= clo + 1e-9 && hi >= chi - 1e-9,
                "axis {k}: hull does not contain the cloud"
            );
            assert!(
                lo >= clo - 0.02 && hi <= chi + 0.02,
                "axis {k}: hull far larger than the cloud"
            );
        }
    });
}

#[test]
fn more_viewers_than_the_service_serves_are_refused_with_a_typed_error() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("viewers", &["--robot", "ur5"]);
        let viewers: Vec<ViewSubscriber> = (0..MAX_VIEWERS)
            .map(|_| {
                ViewSubscriber::connect(service.instance()).expect("a viewer within the limit")
            })
            .collect();
        match ViewSubscriber::connect(service.instance()) {
            Err(ConnectError::Port { service, .. }) => assert!(!service.is_empty()),
            other => panic!("expected a refused port, got {other:?}"),
        }
        drop(viewers);
        assert!(matches!(
            ViewSubscriber::connect("no-such-instance-view"),
            Err(ConnectError::ServiceAbsent(_))
        ));
    });
}
