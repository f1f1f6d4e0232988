//! A tool below the chain's tip is part of the collision model of the real service: a sphere
//! moved through where the tool is (not the arm) is kept out of the tool's capsule; and the
//! tool itself, below a fixed joint, can be the chain's tip, its goals reached.

use std::path::{Path, PathBuf};
use std::time::Duration;

use cik_client::{ChainTarget, Client};
use cik_engine::glam::DVec3;
use cik_engine::{
    Kinematics, LinkCapsule, Robot, Solver, SolverSettings, closest_between_segments,
};
use cik_tests::{IDENTITY, at, check_solution, start_service, with_timeout};

/// A tool 15 cm long (a cylinder of radius 2 cm along the flange's x axis) fixed below ur5's
/// tip frame `ee_link`.
const TOOL: &str = r#"
  <link name="tool">
    <collision>
      <origin xyz="0.075 0 0" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.02" length="0.15"/></geometry>
    </collision>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="ee_link"/>
    <child link="tool"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>"#;

/// robots/ur5 with [`TOOL`] added to its URDF and its chain ending at `tip`, in a fresh temp
/// folder.
fn ur5_with_tool(tip: &str) -> PathBuf {
    let src = cik_tests::robots_dir().join("ur5");
    let dir = std::env::temp_dir().join(format!("cik-tool-{}-{tip}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = std::fs::read_to_string(src.join("robot.urdf")).unwrap();
    std::fs::write(dir.join("robot.urdf"), urdf.replace("</robot>", TOOL)).unwrap();
    let toml = std::fs::read_to_string(src.join("cik.toml")).unwrap();
    let toml = toml.replace("tip = \"ee_link\"", &format!("tip = \"{tip}\""));
    std::fs::write(dir.join("cik.toml"), toml).unwrap();
    dir
}

/// Distance (m) from a sphere to a link capsule with the links where `kin` puts them.
fn sphere_to_capsule_m(c: &LinkCapsule, kin: &Kinematics, center: DVec3, radius_m: f64) -> f64 {
    let (a, b) = c.world_segment(kin.link_pose(c.link));
    let (p, _) = closest_between_segments(a, b, center, center);
    p.distance(center) - c.radius_m - radius_m
}

#[test]
fn a_sphere_moved_onto_the_tool_is_kept_out_of_it() {
    let dir = ur5_with_tool("ee_link");
    // The engine's own model of the same folder: the tool's capsule, as the service builds it.
    let robot = Robot::from_dir(&dir).unwrap();
    let solver = Solver::for_robot(&robot, SolverSettings::default()).unwrap();
    let tool_link = robot
        .model
        .link_id("tool")
        .expect("the tool is in the model");
    let tool: LinkCapsule = *solver
        .objective()
        .capsules()
        .iter()
        .find(|c| c.link == tool_link)
        .expect("the tool has a capsule");
    let mut kin = Kinematics::new(&robot.model);
    kin.update(&robot.model, &robot.config.start).unwrap();
    let (a, b) = tool.world_segment(kin.link_pose(tool_link));
    assert!((a.distance(b) - 0.15).abs() < 1e-9, "tool capsule {a} {b}");
    // The sphere's path: straight down through the tool's middle, from 30 cm above it.
    let radius_m = 0.03;
    let middle = (a + b) * 0.5;
    let from = middle + DVec3::Z * 0.3;
    let to = middle - DVec3::Z * 0.3;
    let at_start = sphere_to_capsule_m(&tool, &kin, middle, radius_m);
    assert!(
        at_start < -0.04,
        "the path does not cross the tool: {at_start} m"
    );
    let path = dir.to_string_lossy().into_owned();

    with_timeout(Duration::from_secs(60), move || {
        let service = start_service("tool", &["--robot", &path, "--rate-hz", "500"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        let info = c.robot_info().clone();
        assert_eq!(info.dof(), 6, "the tool adds no degree of freedom");
        c.add_sphere(1, radius_m, at(from.to_array())).unwrap();
        c.set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        std::thread::sleep(Duration::from_millis(200));
        let mut prev = None;
        let mut closest = f64::INFINITY;
        let mut tool_moved_m = 0.0f64;
        let mut before = from;
        // Down through the tool and 30 cm past it, 0.4 mm per solution (0.2 m/s at 500 Hz):
        // steps per solution, not per wall-clock time, so a stalled VM makes no jump.
        let steps = 1500;
        for step in 0..=steps {
            let center = from.lerp(to, f64::from(step) / f64::from(steps));
            c.move_obstacle(1, at(center.to_array())).unwrap();
            let s = c.wait_solution(Duration::from_secs(1)).unwrap();
            check_solution(&info, prev.as_ref(), &s, 1.0 / 500.0);
            // The tool's capsule where this solution puts it, against the sphere where the
            // service saw it: at the pose just sent or the one before.
            kin.update(&robot.model, s.q()).unwrap();
            let d = sphere_to_capsule_m(&tool, &kin, center, radius_m)
                .max(sphere_to_capsule_m(&tool, &kin, before, radius_m));
            assert!(d > -1e-3, "the sphere is {} mm inside the tool", -d * 1e3);
            before = center;
            assert!(
                s.min_distance_m >= 0.0,
                "penetration of {} m",
                s.min_distance_m
            );
            closest = closest.min(d);
            let (a_now, b_now) = tool.world_segment(kin.link_pose(tool_link));
            tool_moved_m = tool_moved_m.max(((a_now + b_now) * 0.5).distance(middle));
            prev = Some(s);
        }
        assert!(
            closest < 0.05,
            "the sphere never came near the tool ({closest} m): the test proves nothing"
        );
        assert!(
            tool_moved_m > 0.03,
            "the tool moved only {tool_moved_m} m out of the way"
        );
    });
    std::fs::remove_dir_all(Path::new(&dir)).ok();
}

#[test]
fn a_tool_below_a_fixed_joint_is_a_tip_whose_goals_are_reached() {
    let dir = ur5_with_tool("tool");
    let robot = Robot::from_dir(&dir).unwrap();
    let tool = robot.model.link_id("tool").unwrap();
    let mut kin = Kinematics::new(&robot.model);
    kin.update(&robot.model, &robot.config.start).unwrap();
    let start = *kin.link_pose(tool);
    let goal = start.translation + DVec3::new(0.03, -0.02, 0.02);
    let path = dir.to_string_lossy().into_owned();
    with_timeout(Duration::from_secs(60), move || {
        let service = start_service("tool-tip", &["--robot", &path]);
        let mut c = Client::connect(service.instance()).expect("connect");
        let info = c.robot_info().clone();
        assert_eq!(
            info.chains,
            vec![("base_link".to_string(), "tool".to_string())]
        );
        let q = start.quaternion();
        let target = ChainTarget::absolute(goal.to_array(), [q.x, q.y, q.z, q.w]);
        let every = Duration::from_millis(5);
        let s = cik_tests::poll_until(
            Duration::from_secs(10),
            every,
            || {
                c.set_goal(target).ok()?;
                c.latest_solution()
            },
            |s| s.position_error_m < 1e-3,
        )
        .unwrap_or_else(|last| panic!("the tool's goal was not reached: {last:?}"));
        // The engine's own forward kinematics of the tool frame at the service's answer.
        kin.update(&robot.model, s.q()).unwrap();
        let reached = kin.link_pose(tool).translation;
        assert!(
            reached.distance(goal) < 1e-3,
            "the tool frame is {} m from its goal",
            reached.distance(goal)
        );
    });
    std::fs::remove_dir_all(Path::new(&dir)).ok();
}
