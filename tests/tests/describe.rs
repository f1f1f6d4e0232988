//! `cik-service --describe [--json]` on each of our robots: every link's collision model and
//! the self-collision pairs are the ones the solver builds for that robot.

use std::process::Command;

use cik_engine::{Robot, Solver, SolverSettings};

fn describe(robot: &str, json: bool) -> String {
    let mut cmd = Command::new(cik_tests::service_bin());
    cmd.args(["--robot", robot, "--describe"]);
    if json {
        cmd.arg("--json");
    }
    let out = cmd.output().expect("run cik-service (set CIK_SERVICE_BIN)");
    assert!(
        out.status.success(),
        "{robot}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

#[test]
fn describe_json_lists_the_solvers_capsules_and_pairs_for_every_robot() {
    for name in cik_tests::robot_names() {
        let robot = Robot::from_dir(&cik_tests::robots_dir().join(&name)).expect("robot");
        let solver = Solver::for_robot(&robot, SolverSettings::default()).expect("solver");
        let json: serde_json::Value =
            serde_json::from_str(&describe(&name, true)).expect("one JSON object");
        let links = json["links"].as_array().expect("links");
        assert_eq!(links.len(), robot.model.links().len(), "{name}");
        let capsules = solver.objective().capsules();
        let mut listed = 0;
        for (id, link) in links.iter().enumerate() {
            assert_eq!(link["name"], robot.model.links()[id].name.as_str());
            let mine: Vec<_> = capsules.iter().filter(|c| c.link == id).collect();
            let shown = link["capsules"].as_array().expect("capsules");
            assert_eq!(shown.len(), mine.len(), "{name}: {}", link["name"]);
            for (s, c) in shown.iter().zip(&mine) {
                assert_eq!(s["radius_m"].as_f64(), Some(c.radius_m));
                assert_eq!(s["source"], c.source.name());
                let b: Vec<f64> = s["b_m"]
                    .as_array()
                    .expect("b")
                    .iter()
                    .map(|v| v.as_f64().expect("f"))
                    .collect();
                assert_eq!(b, c.b.to_array().to_vec());
                // Our robots are built of primitives and joint segments: no mesh.
                assert!(s["mesh"].is_null());
                assert!(["primitive", "segment"].contains(&s["source"].as_str().expect("source")));
            }
            listed += shown.len();
        }
        assert_eq!(listed, capsules.len(), "{name}");
        let pairs = json["self_collision_pairs"].as_array().expect("pairs");
        let expected: Vec<[String; 2]> = solver
            .objective()
            .self_pairs()
            .iter()
            .map(|&(i, j)| {
                let n = |k: usize| robot.model.links()[capsules[k].link].name.clone();
                [n(i), n(j)]
            })
            .collect();
        let got: Vec<[String; 2]> =
            serde_json::from_value(json["self_collision_pairs"].clone()).expect("pairs");
        assert!(!pairs.is_empty(), "{name}: no self-collision pair");
        assert_eq!(got, expected, "{name}");
        let joints = json["joints"].as_array().expect("joints");
        assert_eq!(joints.len(), robot.model.dof());
        assert_eq!(
            json["chains"].as_array().expect("chains").len(),
            robot.model.chains().len()
        );
    }
}

#[test]
fn describe_text_shows_capsules_and_pairs() {
    let text = describe("ur5", false);
    assert!(text.contains("collision capsules (link frame):"), "{text}");
    assert!(
        text.contains("upper_arm_link") && text.contains("primitive"),
        "{text}"
    );
    assert!(text.contains("self-collision pairs checked"), "{text}");
    assert!(text.contains("base_link - forearm_link"), "{text}");
}
