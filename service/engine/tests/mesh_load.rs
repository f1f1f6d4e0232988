//! Loading URDF collision meshes: STL, OBJ and COLLADA give the same vertices with scale and
//! origin applied, package:// resolution, and every error path of mesh loading.

use std::path::{Path, PathBuf};

use cik_engine::{
    CapsuleSource, ChainSpec, LinkGeometry, MeshLoadError, MeshResolver, RobotModel, UrdfLoadError,
    fit_link_capsules,
};
use glam::{DMat3, DVec3, EulerRot};

/// The tetrahedron every format below holds.
const TETRA: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [0.1, 0.0, 0.0],
    [0.0, 0.2, 0.0],
    [0.0, 0.0, 0.3],
];
const FACES: [[usize; 3]; 4] = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];

fn binary_stl() -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend_from_slice(&(FACES.len() as u32).to_le_bytes());
    for f in FACES {
        out.extend_from_slice(&[0u8; 12]); // normal
        for &v in &f {
            for c in TETRA[v] {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

fn obj() -> String {
    let mut s = String::new();
    for v in TETRA {
        s += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    for f in FACES {
        s += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    s
}

fn dae() -> String {
    dae_in_unit(1.0)
}

/// The tetrahedron as COLLADA with `<unit meter="unit">`, its numbers in that unit.
fn dae_in_unit(unit: f64) -> String {
    let positions: Vec<String> = TETRA
        .iter()
        .flatten()
        .map(|v| (v / unit).to_string())
        .collect();
    let indices: Vec<String> = FACES.iter().flatten().map(usize::to_string).collect();
    format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="u" meter="{unit}"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="tet" name="tet">
      <mesh>
        <source id="tet-pos">
          <float_array id="tet-pos-array" count="12">{}</float_array>
          <technique_common>
            <accessor source="#tet-pos-array" count="4" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="tet-vtx"><input semantic="POSITION" source="#tet-pos"/></vertices>
        <triangles count="4">
          <input semantic="VERTEX" source="#tet-vtx" offset="0"/>
          <p>{}</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="tet-node"><instance_geometry url="#tet"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"##,
        positions.join(" "),
        indices.join(" ")
    )
}

/// A two-link URDF whose `arm` link's collision is the mesh `filename`.
fn urdf_with_mesh(filename: &str, scale: &str, origin: &str) -> String {
    format!(
        r#"<robot name="m">
  <link name="base"/>
  <link name="arm">
    <collision>
      <origin {origin}/>
      <geometry><mesh filename="{filename}" {scale}/></geometry>
    </collision>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"#
    )
}

fn chain() -> [ChainSpec; 1] {
    [ChainSpec::new("base", "arm")]
}

/// Loads `urdf` written into `dir` as robot.urdf.
fn load_in(dir: &Path, urdf: &str) -> Result<RobotModel, UrdfLoadError> {
    let path = dir.join("robot.urdf");
    std::fs::write(&path, urdf).expect("write urdf");
    RobotModel::from_urdf_file(&path, &chain(), None)
}

fn mesh_vertices(model: &RobotModel) -> (Vec<DVec3>, PathBuf) {
    let arm = model.link_id("arm").expect("arm");
    match &model.links()[arm].collision[0].geometry {
        LinkGeometry::Mesh { vertices_m, path } => (vertices_m.to_vec(), path.clone()),
        other => panic!("not a mesh: {other:?}"),
    }
}

fn mesh_error(result: Result<RobotModel, UrdfLoadError>) -> MeshLoadError {
    match result {
        Err(UrdfLoadError::Mesh(e)) => e,
        other => panic!("expected a mesh error, got {other:?}"),
    }
}

#[test]
fn stl_obj_and_dae_of_one_tetrahedron_load_to_the_same_vertices_with_scale_and_origin() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::create_dir(dir.path().join("meshes")).expect("mkdir");
    std::fs::write(dir.path().join("meshes/t.stl"), binary_stl()).expect("stl");
    std::fs::write(dir.path().join("meshes/t.obj"), obj()).expect("obj");
    std::fs::write(dir.path().join("meshes/t.dae"), dae()).expect("dae");
    let (xyz, rpy, scale) = ([0.1, -0.2, 0.3], [0.3, -0.4, 1.2], [2.0, 0.5, -1.0]);
    // Independent reference: scale, then R = Rz(yaw) Ry(pitch) Rx(roll), then translate.
    let rot = DMat3::from_euler(EulerRot::ZYX, rpy[2], rpy[1], rpy[0]);
    let expected: Vec<DVec3> = TETRA
        .iter()
        .map(|v| rot * (DVec3::from_array(*v) * DVec3::from_array(scale)) + DVec3::from_array(xyz))
        .collect();
    let origin = format!(
        r#"xyz="{} {} {}" rpy="{} {} {}""#,
        xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]
    );
    let scale_attr = format!(r#"scale="{} {} {}""#, scale[0], scale[1], scale[2]);
    for file in ["meshes/t.stl", "meshes/t.obj", "meshes/t.dae"] {
        let model = load_in(dir.path(), &urdf_with_mesh(file, &scale_attr, &origin))
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        let (got, path) = mesh_vertices(&model);
        assert_eq!(path, dir.path().join(file));
        // Every expected vertex is among the loaded ones (STL repeats them per face).
        for e in &expected {
            let nearest = got
                .iter()
                .map(|g| g.distance(*e))
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-6,
                "{file}: vertex {e} missing (nearest {nearest})"
            );
        }
        for g in &got {
            let nearest = expected
                .iter()
                .map(|e| g.distance(*e))
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-6, "{file}: stray vertex {g}");
        }
        // Its capsule is a mesh fit that contains every vertex.
        let capsules = fit_link_capsules(&model, |_| 0.05, |_| None);
        let arm = model.link_id("arm").expect("arm");
        let mine: Vec<_> = capsules.iter().filter(|c| c.link == arm).collect();
        assert_eq!(mine.len(), 1);
        assert_eq!(mine[0].source, CapsuleSource::MeshFit);
        for e in &expected {
            let (_, c) = cik_engine::closest_on_segment(mine[0].a, mine[0].b, *e);
            assert!(
                c.distance(*e) <= mine[0].radius_m,
                "{file}: {e} outside its capsule"
            );
        }
    }
}

#[test]
fn a_collada_unit_is_applied() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("mm.dae"), dae_in_unit(0.001)).expect("dae");
    let model = load_in(dir.path(), &urdf_with_mesh("mm.dae", "", "")).expect("loads");
    let (got, _) = mesh_vertices(&model);
    for e in TETRA.map(DVec3::from_array) {
        let nearest = got
            .iter()
            .map(|g| g.distance(e))
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-6,
            "vertex {e} missing (nearest {nearest}): {got:?}"
        );
    }
}

#[test]
fn file_uri_and_package_uri_resolve() {
    let dir = tempfile::tempdir().expect("temp dir");
    let pkg = dir.path().join("ws/src/my_robot");
    std::fs::create_dir_all(pkg.join("meshes")).expect("mkdir");
    std::fs::create_dir_all(pkg.join("urdf")).expect("mkdir");
    std::fs::write(pkg.join("meshes/t.stl"), binary_stl()).expect("stl");
    let abs = pkg.join("meshes/t.stl");
    let file_uri = format!("file://{}", abs.display());
    let model = load_in(dir.path(), &urdf_with_mesh(&file_uri, "", "")).expect("file://");
    assert_eq!(mesh_vertices(&model).1, abs);
    // package:// from the URDF's ancestors: the URDF lies inside the package folder.
    let path = pkg.join("urdf/robot.urdf");
    std::fs::write(
        &path,
        urdf_with_mesh("package://my_robot/meshes/t.stl", "", ""),
    )
    .expect("w");
    let model = RobotModel::from_urdf_file(&path, &chain(), None).expect("package from ancestors");
    assert_eq!(mesh_vertices(&model).1, abs);

    // Explicit package paths: an entry holding the package, the package itself, its package.xml.
    let none: Option<&Path> = None;
    let by_parent = MeshResolver::new(none, vec![dir.path().join("ws/src")], vec![]);
    assert_eq!(
        by_parent
            .resolve("l", "package://my_robot/meshes/t.stl")
            .expect("p"),
        abs
    );
    let by_name = MeshResolver::new(none, vec![pkg.clone()], vec![]);
    assert_eq!(
        by_name
            .resolve("l", "package://my_robot/meshes/t.stl")
            .expect("n"),
        abs
    );
    let other = dir.path().join("renamed");
    std::fs::create_dir_all(&other).expect("mkdir");
    std::fs::write(
        other.join("package.xml"),
        "<package><name>other_pkg</name></package>",
    )
    .expect("xml");
    let by_xml = MeshResolver::new(none, vec![other.clone()], vec![]);
    assert_eq!(
        by_xml.resolve("l", "package://other_pkg/x.stl").expect("x"),
        other.join("x.stl")
    );
    let prefix = dir.path().join("install");
    std::fs::create_dir_all(prefix.join("share/amented")).expect("mkdir");
    let ament = MeshResolver::new(none, vec![], vec![prefix.clone()]);
    assert_eq!(
        ament.resolve("l", "package://amented/m.dae").expect("a"),
        prefix.join("share/amented/m.dae")
    );
}

#[test]
fn a_missing_file_is_an_error_naming_link_and_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let err = mesh_error(load_in(dir.path(), &urdf_with_mesh("nowhere.stl", "", "")));
    match err {
        MeshLoadError::FileMissing { link, path, .. } => {
            assert_eq!(link, "arm");
            assert_eq!(path, dir.path().join("nowhere.stl"));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_unknown_package_lists_where_it_looked() {
    let dir = tempfile::tempdir().expect("temp dir");
    let uri = "package://no_such_package_here/m.stl";
    let err = mesh_error(load_in(dir.path(), &urdf_with_mesh(uri, "", "")));
    match &err {
        MeshLoadError::UnknownPackage {
            link,
            package,
            searched,
            ..
        } => {
            assert_eq!(link, "arm");
            assert_eq!(package, "no_such_package_here");
            assert!(searched.contains(&dir.path().to_path_buf()), "{searched:?}");
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("no_such_package_here"));
}

#[test]
fn a_broken_mesh_is_an_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    // An ASCII STL whose vertex has two coordinates.
    let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 1 2\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid t\n";
    std::fs::write(dir.path().join("short.stl"), stl).expect("w");
    std::fs::write(dir.path().join("bad.dae"), "<COLLADA><unclosed").expect("w");
    for name in ["short.stl", "bad.dae"] {
        match mesh_error(load_in(dir.path(), &urdf_with_mesh(name, "", ""))) {
            MeshLoadError::Broken { link, path, .. } => {
                assert_eq!(link, "arm");
                assert_eq!(path, dir.path().join(name));
            }
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn an_empty_mesh_is_an_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&0u32.to_le_bytes());
    std::fs::write(dir.path().join("empty.stl"), stl).expect("w");
    std::fs::write(dir.path().join("empty.obj"), "# nothing\n").expect("w");
    for name in ["empty.stl", "empty.obj"] {
        let result = load_in(dir.path(), &urdf_with_mesh(name, "", ""));
        match mesh_error(result) {
            MeshLoadError::Empty { link, path } => {
                assert_eq!(link, "arm");
                assert_eq!(path, dir.path().join(name));
            }
            // A parser may call an empty file broken: still a typed error naming the file.
            MeshLoadError::Broken { path, .. } => assert_eq!(path, dir.path().join(name)),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn an_unsupported_extension_is_an_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("m.ply"), "ply\n").expect("w");
    match mesh_error(load_in(dir.path(), &urdf_with_mesh("m.ply", "", ""))) {
        MeshLoadError::UnsupportedExtension {
            link, extension, ..
        } => {
            assert_eq!(link, "arm");
            assert_eq!(extension, "ply");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_non_finite_vertex_or_scale_is_an_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut stl = binary_stl();
    stl[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
    std::fs::write(dir.path().join("nan.stl"), stl).expect("w");
    match mesh_error(load_in(dir.path(), &urdf_with_mesh("nan.stl", "", ""))) {
        MeshLoadError::NonFinite { link, .. } => assert_eq!(link, "arm"),
        other => panic!("{other:?}"),
    }
    std::fs::write(dir.path().join("t.stl"), binary_stl()).expect("w");
    let zero = urdf_with_mesh("t.stl", r#"scale="1 0 1""#, "");
    match mesh_error(load_in(dir.path(), &zero)) {
        MeshLoadError::BadScale { link, scale, .. } => {
            assert_eq!(link, "arm");
            assert_eq!(scale, [1.0, 0.0, 1.0]);
        }
        other => panic!("{other:?}"),
    }
}
