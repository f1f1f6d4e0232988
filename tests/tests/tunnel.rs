//! The network path, end to end: a client in this process's iceoryx2 domain and the real
//! service in another one, with nothing between them but two `cik-tunnel`s and their Zenoh
//! link on loopback. Goals, a large point cloud and solutions cross; killing either tunnel
//! gives the client its typed `Disconnected` error, and it reconnects when the tunnel is back.
//! Built with the `tunnel` feature (tests/tunnel.sh), with `$CIK_TUNNEL_BIN` set.

use std::time::{Duration, Instant};

use cik_client::{
    ChainTarget, Client, ConnectError, GoalError, RobotModelView, SceneView, ServiceProcess,
    Solution, TunnelProcess, ViewFrame, ViewSubscriber, WaitError, free_loopback_port,
};
use cik_schemas::{ServiceKind, ShapeCommand, ShapeKind, domain_config};
use cik_tests::{IDENTITY, at, check_solution, topic, wait_stats, with_timeout};
use iceoryx2::prelude::*;
use rand::{Rng, SeedableRng};

/// A generous bound for the link to come up or to notice a dead peer: far above the
/// heartbeat's three seconds and any stall of this host.
const PATIENCE: Duration = Duration::from_secs(60);

/// `n` points, reproducibly random, in a ball of 5 cm.
fn cloud(n: usize) -> Vec<[f64; 3]> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    (0..n)
        .map(|_| {
            loop {
                let p: [f64; 3] = std::array::from_fn(|_| rng.random_range(-0.05..0.05));
                if p.iter().map(|c| c * c).sum::<f64>() <= 0.0025 {
                    break p;
                }
            }
        })
        .collect()
}

/// Sends a small goal and waits for its answer; `Err` with the error if either failed.
fn round_trip(c: &mut Client, dx: f64) -> Result<Solution, String> {
    let seq = c
        .set_goal(ChainTarget::relative([dx, 0.0, 0.0], IDENTITY))
        .map_err(|e| match e {
            GoalError::Disconnected => "disconnected".to_string(),
            e => panic!("a goal refused for another reason: {e}"),
        })?;
    c.wait_for_goal(seq, Duration::from_secs(2))
        .map_err(|e| match e {
            WaitError::Disconnected => "disconnected".to_string(),
            WaitError::Timeout => "timeout".to_string(),
        })
}

/// Goals until one fails with `Disconnected` (never hanging: every call is bounded); how long
/// that took.
fn until_disconnected(c: &mut Client) -> Duration {
    let started = Instant::now();
    loop {
        match round_trip(c, 0.01) {
            Err(e) if e == "disconnected" => return started.elapsed(),
            _ => assert!(
                started.elapsed() < PATIENCE,
                "the client never reported the tunnel gone"
            ),
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Goals until one is answered again; the answer.
fn until_answered(c: &mut Client) -> Solution {
    let started = Instant::now();
    loop {
        if let Ok(s) = round_trip(c, 0.02) {
            return s;
        }
        assert!(
            started.elapsed() < PATIENCE,
            "the client never reconnected through the tunnel"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn a_client_in_another_domain_works_through_the_tunnel_and_survives_its_restarts() {
    with_timeout(Duration::from_secs(600), || {
        let far = format!("tfar-{}", std::process::id());
        let service = ServiceProcess::builder()
            .domain(&far)
            .args(["--robot", "ur5"])
            .start()
            .expect("the service in its own domain");
        let instance = service.instance().to_string();
        let endpoint = format!("tcp/127.0.0.1:{}", free_loopback_port().unwrap());

        // A tap in the service's domain: what the service really publishes and receives.
        let tap = NodeBuilder::new()
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .config(&domain_config(Some(&far)).unwrap())
            .create::<ipc::Service>()
            .unwrap();
        let solutions = tap
            .service_builder(&topic(&instance, ServiceKind::Solution))
            .publish_subscribe::<Solution>()
            .open()
            .unwrap()
            .subscriber_builder()
            .create()
            .unwrap();

        // Nothing of the service is visible from this domain.
        let absent = Client::connect_with_timeout(&instance, Duration::from_millis(300));
        assert!(
            matches!(absent, Err(ConnectError::ServiceAbsent(_))),
            "{absent:?}"
        );

        let mut far_tunnel =
            Some(TunnelProcess::service_side(&instance, Some(&far), &endpoint).unwrap());
        let mut near_tunnel = Some(TunnelProcess::client_side(&instance, None, &endpoint).unwrap());
        let mut c = near_tunnel
            .as_ref()
            .unwrap()
            .connect(PATIENCE)
            .expect("the service's status through the tunnel");
        let robot = c.robot_info().clone();
        assert_eq!(robot.name, "ur5");
        assert_eq!(robot.dof(), 6);

        // A goal crosses and its answer comes back; once the arm has settled, the last
        // solution here is the very one the service published last in its domain.
        let s = until_answered(&mut c);
        check_solution(&robot, None, &s, 0.1);
        let mut steps = 0;
        while c.wait_solution(Duration::from_secs(1)).is_ok() {
            steps += 1;
            assert!(steps < 10_000, "the arm never settled");
        }
        let mine = c.latest_solution();
        let mut published = None;
        while let Ok(Some(p)) = solutions.receive() {
            published = Some(*p);
        }
        assert!(mine.is_some());
        assert_eq!(published, mine, "the tunnel changed the solution");

        // A large point cloud crosses whole: the shape worker builds it, the arm's clearance
        // to it shows in the solutions. Subscribed only now: the worker holds the other slot.
        let shapes = tap
            .service_builder(&topic(&instance, ServiceKind::ObstacleShapes))
            .publish_subscribe::<[[f64; 3]]>()
            .user_header::<ShapeCommand>()
            .open()
            .unwrap()
            .subscriber_builder()
            .create()
            .unwrap();
        let points = cloud(200_000);
        c.add_point_cloud(7, &points, at([0.3, 0.3, 0.3])).unwrap();
        let deadline = Instant::now() + PATIENCE;
        let arrived = loop {
            if let Ok(Some(sample)) = shapes.receive() {
                break sample;
            }
            assert!(
                Instant::now() < deadline,
                "the cloud never reached the service's domain"
            );
            std::thread::sleep(Duration::from_millis(5));
        };
        assert_eq!(arrived.user_header().id, 7);
        assert_eq!(arrived.user_header().kind, ShapeKind::PointCloud as u32);
        assert_eq!(arrived.user_header().pose, at([0.3, 0.3, 0.3]));
        assert!(
            arrived.payload() == points.as_slice(),
            "the points changed on the way"
        );
        drop(arrived);
        let stats = wait_stats(&mut c, PATIENCE, |s| s.obstacles == 1);
        assert_eq!(stats.shapes_refused, 0);
        let s = until_answered(&mut c);
        assert!(
            s.min_distance_m.is_finite() && s.min_distance_m < 1.0,
            "the cloud within the margin, min distance {}",
            s.min_distance_m
        );

        check_view(&tap, &instance, &mut c);

        // The client's tunnel dies: a typed error, then the answers resume once it is back,
        // the cloud still in the scene.
        near_tunnel.take().unwrap().kill().unwrap();
        let noticed = until_disconnected(&mut c);
        near_tunnel = Some(TunnelProcess::client_side(&instance, None, &endpoint).unwrap());
        let s = until_answered(&mut c);
        check_solution(&robot, None, &s, 0.1);
        wait_stats(&mut c, PATIENCE, |s| s.obstacles == 1);

        // The service's tunnel dies: the same.
        far_tunnel.take().unwrap().kill().unwrap();
        let noticed_far = until_disconnected(&mut c);
        far_tunnel = Some(TunnelProcess::service_side(&instance, Some(&far), &endpoint).unwrap());
        let s = until_answered(&mut c);
        check_solution(&robot, None, &s, 0.1);
        wait_stats(&mut c, PATIENCE, |s| s.obstacles == 1);

        let mut service = service;
        assert!(service.try_wait().unwrap().is_none(), "the service died");
        eprintln!(
            "tunnel deaths noticed after {noticed:?} (client side) and {noticed_far:?} (service side)"
        );
        drop((near_tunnel, far_tunnel));
    });
}

/// A subscriber of topic `kind` in the service's domain (`tap`'s).
fn far_reader<T: std::fmt::Debug + ZeroCopySend>(
    tap: &Node<ipc::Service>,
    instance: &str,
    kind: ServiceKind,
) -> iceoryx2::port::subscriber::Subscriber<ipc::Service, T, ()> {
    tap.service_builder(&topic(instance, kind))
        .publish_subscribe::<T>()
        .open()
        .unwrap()
        .subscriber_builder()
        .create()
        .unwrap()
}

/// A viewer on the client's side (this domain) sees what the service publishes for viewers
/// in its own: the same robot model, frames of the service's cycles, and the scene with the
/// cloud's hull, vertex for vertex, as a reader in the service's domain (`tap`) gets them.
fn check_view(tap: &Node<ipc::Service>, instance: &str, c: &mut Client) {
    let mut near = ViewSubscriber::connect(instance).expect("the view topics through the tunnel");
    let model = *near
        .robot_model(PATIENCE)
        .expect("the robot model through the tunnel");
    let far_model = far_reader::<RobotModelView>(tap, instance, ServiceKind::RobotModel);
    let deadline = Instant::now() + PATIENCE;
    let reference = loop {
        if let Ok(Some(m)) = far_model.receive() {
            break *m;
        }
        assert!(
            Instant::now() < deadline,
            "no robot model in the service's domain"
        );
        std::thread::sleep(Duration::from_millis(5));
    };
    assert!(model.link_count > 0 && model.capsule_count > 0);
    assert_eq!(model, reference, "the tunnel changed the robot model");

    // Frames: the far reader keeps every frame it gets; the newest the viewer sees is one
    // of them, unchanged.
    let far_frames = far_reader::<ViewFrame>(tap, instance, ServiceKind::ViewFrame);
    let mut seen: Vec<ViewFrame> = Vec::new();
    let deadline = Instant::now() + PATIENCE;
    let frame = loop {
        let _ = round_trip(c, 0.01);
        while let Ok(Some(f)) = far_frames.receive() {
            seen.push(*f);
        }
        if let Some(f) = near.latest_frame()
            && seen.iter().any(|s| s.cycle == f.cycle)
        {
            break f;
        }
        assert!(
            Instant::now() < deadline,
            "no view frame through the tunnel"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(frame.link_count, model.link_count);
    assert_eq!(
        seen.iter().find(|s| s.cycle == frame.cycle),
        Some(&frame),
        "the tunnel changed a view frame"
    );

    // The scene: the cloud as the solver models it, the same sample (version and stamp; the
    // service sends its scene again every second) from both readers.
    let far_scene = tap
        .service_builder(&topic(instance, ServiceKind::SceneView))
        .publish_subscribe::<[[f64; 3]]>()
        .user_header::<SceneView>()
        .open()
        .unwrap()
        .subscriber_builder()
        .create()
        .unwrap();
    let mut far_seen: Vec<(SceneView, Vec<[f64; 3]>)> = Vec::new();
    let deadline = Instant::now() + PATIENCE;
    loop {
        while let Ok(Some(s)) = far_scene.receive() {
            far_seen.push((*s.user_header(), s.payload().to_vec()));
        }
        if let Some(scene) = near.latest_scene()
            && scene.header.obstacle_count == 1
            && let Some((h, v)) = far_seen.iter().find(|(h, _)| {
                (h.version, h.stamp_ns) == (scene.header.version, scene.header.stamp_ns)
            })
        {
            assert!(scene.header.part_count >= 1 && !scene.vertices.is_empty());
            assert_eq!(&scene.header, h, "the tunnel changed the scene's header");
            assert!(
                &scene.vertices == v,
                "the tunnel changed the hull's vertices"
            );
            return;
        }
        assert!(
            Instant::now() < deadline,
            "no scene with the cloud through the tunnel"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}
