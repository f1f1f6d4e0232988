//! Link capsules from URDF primitives: a lone cylinder keeps its own capsule, a box and
//! several elements go through the fit (one capsule, or one per element when one would be
//! loose), and every capsule contains its geometry.

use cik_engine::{
    CapsuleSource, ChainSpec, LinkCapsule, RobotModel, SPLIT_VOLUME_RATIO, capsule_volume_m3,
    closest_on_segment, fit_link_capsules,
};
use glam::DVec3;

/// A two-link robot whose `arm` link has these collision elements (URDF XML).
fn arm_with(collision: &str) -> Vec<LinkCapsule> {
    let urdf = format!(
        r#"<robot name="p"><link name="base"/><link name="arm">{collision}</link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
    );
    let model =
        RobotModel::from_urdf_str(&urdf, &[ChainSpec::new("base", "arm")], None).expect("urdf");
    fit_link_capsules(&model, |_| 0.05, |_| None)
        .into_iter()
        .filter(|c| c.link == 1)
        .collect()
}

fn element(origin: &str, geometry: &str) -> String {
    format!(r#"<collision><origin xyz="{origin}"/><geometry>{geometry}</geometry></collision>"#)
}

fn inside(c: &LinkCapsule, p: DVec3) -> bool {
    closest_on_segment(c.a, c.b, p).1.distance(p) <= c.radius_m
}

#[test]
fn a_lone_cylinder_keeps_its_axis_and_radius() {
    let caps = arm_with(&element(
        "0 0 0.2",
        r#"<cylinder radius="0.05" length="0.4"/>"#,
    ));
    assert_eq!(caps.len(), 1);
    assert_eq!(caps[0].source, CapsuleSource::Primitive);
    assert_eq!(
        (caps[0].a, caps[0].b, caps[0].radius_m),
        (DVec3::ZERO, DVec3::new(0.0, 0.0, 0.4), 0.05)
    );
}

#[test]
fn a_box_gets_a_fitted_capsule_containing_its_corners_no_larger_than_the_axis_capsule() {
    let (hx, hy, hz) = (0.2, 0.05, 0.03);
    let caps = arm_with(&element("0.1 0 0", r#"<box size="0.4 0.1 0.06"/>"#));
    assert_eq!(caps.len(), 1);
    assert_eq!(caps[0].source, CapsuleSource::Primitive);
    for k in 0..8 {
        let s = |bit: i32| if k & bit == 0 { -1.0 } else { 1.0 };
        let corner = DVec3::new(0.1 + s(1) * hx, s(2) * hy, s(4) * hz);
        assert!(
            inside(&caps[0], corner),
            "corner {corner} outside {:?}",
            caps[0]
        );
    }
    // The former rule: along the longest axis with the half-diagonal of the others.
    let former = capsule_volume_m3(2.0 * hx, f64::hypot(hy, hz));
    let fitted = capsule_volume_m3(caps[0].a.distance(caps[0].b), caps[0].radius_m);
    assert!(fitted <= former * (1.0 + 1e-6), "{fitted} > {former}");
}

#[test]
fn neighbouring_elements_share_one_capsule_and_distant_ones_get_one_each() {
    let sphere = r#"<sphere radius="0.05"/>"#;
    let near = arm_with(&(element("0 0 0", sphere) + &element("0 0 0.08", sphere)));
    assert_eq!(near.len(), 1, "{near:?}");
    assert_eq!(near[0].element, None);
    for z in [-0.05, 0.13] {
        assert!(inside(&near[0], DVec3::new(0.0, 0.0, z)));
    }
    // Two small spheres 1 m apart: one capsule would be far above the sum of two spheres.
    let far = arm_with(&(element("0 0 0", sphere) + &element("1 0 0", sphere)));
    let one = capsule_volume_m3(1.0, 0.05);
    assert!(one > SPLIT_VOLUME_RATIO * 2.0 * capsule_volume_m3(0.0, 0.05));
    assert_eq!(far.len(), 2, "{far:?}");
    assert_eq!((far[0].element, far[1].element), (Some(0), Some(1)));
    for (c, x) in far.iter().zip([0.0, 1.0]) {
        assert!((c.radius_m - 0.05).abs() < 1e-6 && c.a.distance(DVec3::new(x, 0.0, 0.0)) < 1e-6);
    }
}
