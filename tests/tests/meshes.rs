//! Vendor URDFs with collision meshes (example-robot-data's UR5 and Panda, bare, meshes
//! resolved from the package): every mesh vertex, read here independently of the engine's
//! loader, lies inside its link's capsule as the solver builds it and as the real
//! `cik-service --describe --json` reports it.

use std::path::{Path, PathBuf};
use std::process::Command;

use cik_engine::glam::{DMat3, DVec3, EulerRot};
use cik_engine::{Robot, Solver, SolverSettings, closest_on_segment};

/// The vertices of a binary STL file, read with nothing but the format's layout: an 80-byte
/// header, a triangle count, then 50 bytes per triangle (normal, three vertices, attribute).
fn read_binary_stl(path: &Path) -> Vec<DVec3> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let n = u32::from_le_bytes(bytes[80..84].try_into().expect("count")) as usize;
    assert_eq!(
        bytes.len(),
        84 + 50 * n,
        "{} is not a binary STL",
        path.display()
    );
    let f = |at: usize| {
        f64::from(f32::from_le_bytes(
            bytes[at..at + 4].try_into().expect("f32"),
        ))
    };
    (0..n)
        .flat_map(|t| (0..3).map(move |v| 84 + 50 * t + 12 + 12 * v))
        .map(|at| DVec3::new(f(at), f(at + 4), f(at + 8)))
        .collect()
}

/// Every collision mesh vertex of every link, in the link frame: the URDF's mesh elements
/// (urdf-rs), `package://example-robot-data/` mapped to the data folder by hand, the STL read
/// above, scale and origin (R = Rz Ry Rx of the rpy) applied here.
fn mesh_vertices_by_link(urdf: &Path, data: &Path) -> Vec<(String, Vec<DVec3>)> {
    let robot = urdf_rs::read_file(urdf).expect("urdf");
    let mut out = Vec::new();
    for link in &robot.links {
        let mut all = Vec::new();
        for c in &link.collision {
            let urdf_rs::Geometry::Mesh { filename, scale } = &c.geometry else {
                continue;
            };
            let rel = filename
                .strip_prefix("package://example-robot-data/")
                .unwrap_or_else(|| panic!("unexpected mesh URI {filename}"));
            let scale = DVec3::from_array(scale.as_ref().map_or([1.0; 3], |s| **s));
            let [r, p, y] = *c.origin.rpy;
            let rot = DMat3::from_euler(EulerRot::ZYX, y, p, r);
            let xyz = DVec3::from_array(*c.origin.xyz);
            all.extend(
                read_binary_stl(&data.join(rel))
                    .into_iter()
                    .map(|v| rot * (v * scale) + xyz),
            );
        }
        if !all.is_empty() {
            out.push((link.name.clone(), all));
        }
    }
    out
}

/// A capsule as `(a, b, radius)` in the link frame.
type Capsule = (DVec3, DVec3, f64);

/// A link as `--describe --json` reports it: name, capsules, their sources.
type DescribedLink = (String, Vec<Capsule>, Vec<String>);

/// Asserts every vertex lies inside one of the link's capsules (to 1e-9 m).
fn assert_inside(robot: &str, link: &str, vertices: &[DVec3], capsules: &[Capsule]) {
    assert!(
        !capsules.is_empty(),
        "{robot}: link {link} has a mesh but no capsule"
    );
    let mut worst = f64::NEG_INFINITY;
    for v in vertices {
        let excess = capsules
            .iter()
            .map(|(a, b, r)| closest_on_segment(*a, *b, *v).1.distance(*v) - r)
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(excess);
    }
    assert!(
        worst <= 1e-9,
        "{robot}: a vertex of {link} is {worst} m outside its capsule"
    );
}

/// The capsules of each link from the real `cik-service --describe --json`.
fn described_capsules(urdf: &Path, tip: &str) -> Vec<DescribedLink> {
    let out = Command::new(cik_tests::service_bin())
        .args([
            "--robot",
            urdf.to_str().expect("utf-8"),
            "--tip",
            tip,
            "--describe",
            "--json",
        ])
        .output()
        .expect("run cik-service");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let v3 = |v: &serde_json::Value| {
        let a: Vec<f64> = v
            .as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_f64().expect("f64"))
            .collect();
        DVec3::new(a[0], a[1], a[2])
    };
    let links = json["links"].as_array().expect("links");
    assert!(
        !json["self_collision_pairs"]
            .as_array()
            .expect("pairs")
            .is_empty()
    );
    links
        .iter()
        .map(|l| {
            let caps = l["capsules"].as_array().expect("capsules");
            (
                l["name"].as_str().expect("name").to_string(),
                caps.iter()
                    .map(|c| {
                        (
                            v3(&c["a_m"]),
                            v3(&c["b_m"]),
                            c["radius_m"].as_f64().expect("r"),
                        )
                    })
                    .collect(),
                caps.iter()
                    .map(|c| c["source"].as_str().expect("source").to_string())
                    .collect(),
            )
        })
        .collect()
}

fn check_robot(rel: &str, tip: &str) -> Option<Vec<(String, Capsule)>> {
    let data = cik_tests::example_robot_data()?;
    let urdf: PathBuf = data.join(rel);
    let robot = Robot::from_urdf(&urdf, None, Some(tip)).expect("bare URDF with meshes loads");
    let solver = Solver::for_robot(&robot, SolverSettings::default()).expect("solver");
    let capsules = solver.objective().capsules();
    let described = described_capsules(&urdf, tip);
    let mut seen = Vec::new();
    for (link, vertices) in mesh_vertices_by_link(&urdf, &data) {
        let Some(id) = robot.model.link_id(&link) else {
            continue; // not on the chain
        };
        let mine: Vec<Capsule> = capsules
            .iter()
            .filter(|c| c.link == id)
            .map(|c| (c.a, c.b, c.radius_m))
            .collect();
        assert_inside(rel, &link, &vertices, &mine);
        let (_, caps, sources) = described.iter().find(|(n, ..)| *n == link).expect("link");
        assert_inside(rel, &link, &vertices, caps);
        assert!(
            sources.iter().all(|s| s == "mesh-fit"),
            "{link}: {sources:?}"
        );
        seen.push((link, mine[0]));
    }
    assert!(
        seen.len() >= 7,
        "{rel}: only {} mesh links checked",
        seen.len()
    );
    Some(seen)
}

#[test]
fn ur5_mesh_vertices_lie_inside_the_capsules_and_the_upper_arm_is_slim() {
    let Some(seen) = check_robot("robots/ur_description/urdf/ur5_robot.urdf", "tool0") else {
        return;
    };
    let (_, (_, _, r)) = seen
        .iter()
        .find(|(l, _)| l == "upper_arm_link")
        .expect("upper arm");
    // Joint-to-joint needed 0.18 m, a capsule on the link's own axis 0.088 m.
    assert!(*r < 0.1, "upper arm capsule radius {r}");
}

#[test]
fn panda_mesh_vertices_lie_inside_the_capsules() {
    let Some(seen) = check_robot("robots/panda_description/urdf/panda.urdf", "panda_hand") else {
        return;
    };
    assert!(seen.iter().any(|(l, _)| l == "panda_hand"));
}
