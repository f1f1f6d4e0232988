//! Link capsules: fitted per link from the URDF's collision geometry, or from the segment
//! between consecutive joint frames with the radius from `cik.toml`.

use glam::DVec3;

use super::capsule_fit::{Ball, FittedCapsule, fit_capsule};
use super::segment::closest_between_segments;
use crate::robot::{Kinematics, LinkCollision, LinkGeometry, LinkId, Pose, RobotModel};

/// Where a link capsule came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CapsuleSource {
    /// Fitted around the vertices of the link's collision mesh(es) (and any primitives with
    /// them).
    MeshFit,
    /// From the URDF's primitive collision elements (cylinder, capsule, sphere, box).
    Primitive,
    /// The joint-to-joint segment of a link without collision geometry, `cik.toml` radius.
    Segment,
    /// Set by `cik.toml`.
    Override,
}

impl CapsuleSource {
    /// The name used by `--describe`: `mesh-fit`, `primitive`, `segment`, `override`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::MeshFit => "mesh-fit",
            Self::Primitive => "primitive",
            Self::Segment => "segment",
            Self::Override => "override",
        }
    }
}

/// A capsule rigidly attached to a link: the segment `[a, b]` (link frame, m) grown by `radius_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkCapsule {
    /// The link carrying it.
    pub link: LinkId,
    /// One end of the core segment, link frame (m).
    pub a: DVec3,
    /// The other end, link frame (m).
    pub b: DVec3,
    /// Radius (m).
    pub radius_m: f64,
    /// Where it came from.
    pub source: CapsuleSource,
    /// The link's collision element it covers, `None` for all of them (or none).
    pub element: Option<usize>,
}

impl LinkCapsule {
    /// The core segment in the base frame, given the link's pose.
    #[inline]
    #[must_use]
    pub fn world_segment(&self, link_pose: &Pose) -> (DVec3, DVec3) {
        (
            link_pose.transform_point(self.a),
            link_pose.transform_point(self.b),
        )
    }

    /// Distance (m) between the surfaces of this capsule and `other` with their links where
    /// `kin` puts them; negative when they overlap.
    #[inline]
    #[must_use]
    pub fn distance_to_m(&self, other: &Self, kin: &Kinematics) -> f64 {
        self.distance_at_m(
            self.world_segment(kin.link_pose(self.link)),
            other,
            other.world_segment(kin.link_pose(other.link)),
        )
    }

    /// As [`LinkCapsule::distance_to_m`], with both core segments already placed in the base
    /// frame (`segment` this capsule's, `other_segment` the other's).
    #[inline]
    #[must_use]
    pub fn distance_at_m(
        &self,
        segment: (DVec3, DVec3),
        other: &Self,
        other_segment: (DVec3, DVec3),
    ) -> f64 {
        let ((a0, a1), (b0, b1)) = (segment, other_segment);
        let (p, r) = closest_between_segments(a0, a1, b0, b1);
        p.distance(r) - self.radius_m - other.radius_m
    }
}

/// Segments shorter than this with no URDF geometry get no capsule (m).
const MIN_SEGMENT_M: f64 = 0.01;

/// A link with several collision elements gets one capsule per element when the single
/// capsule around all of them is larger than this many times their sum.
pub const SPLIT_VOLUME_RATIO: f64 = 1.5;

/// Capsules for every link of `model`.
///
/// A link with URDF collision elements:
/// - one element that is a cylinder, capsule or sphere keeps its axis and radius exactly (a
///   cylinder's caps make it a little larger; a sphere is a zero-length capsule), source
///   [`CapsuleSource::Primitive`];
/// - otherwise (a mesh, a box, several elements) every element becomes balls to enclose
///   (a mesh: its vertices; a box: its 8 corners; a sphere: itself; a capsule: its two end
///   balls, exact; a cylinder: the balls of its end discs' centres with its radius, which
///   contain it) and [`fit_capsule`] finds one capsule around all of them, conservative by
///   construction. If that capsule's volume exceeds [`SPLIT_VOLUME_RATIO`] times the sum of
///   the elements' own capsules (each element fitted alone as above), the link gets those
///   instead. Source [`CapsuleSource::MeshFit`] where a mesh is involved, else `Primitive`.
///
/// A link without geometry gets the segment from its frame to each child joint, if longer
/// than 1 cm, with radius `default_radius_of(link_name)` (source [`CapsuleSource::Segment`]).
/// `override_radius_of(link_name)` replaces the radius of a link with geometry where it
/// returns `Some` (source [`CapsuleSource::Override`]), and that of a segment link.
pub fn fit_link_capsules(
    model: &RobotModel,
    default_radius_of: impl Fn(&str) -> f64,
    override_radius_of: impl Fn(&str) -> Option<f64>,
) -> Vec<LinkCapsule> {
    let mut out = Vec::new();
    for (id, link) in model.links().iter().enumerate() {
        let over = override_radius_of(&link.name);
        if !link.collision.is_empty() {
            for (element, fit, source) in link_fits(&link.collision) {
                out.push(LinkCapsule {
                    link: id,
                    a: fit.a,
                    b: fit.b,
                    radius_m: over.unwrap_or(fit.radius_m),
                    source: if over.is_some() {
                        CapsuleSource::Override
                    } else {
                        source
                    },
                    element,
                });
            }
            continue;
        }
        for child in model.links().iter().filter(|l| l.parent == Some(id)) {
            let end = child.origin.translation;
            if end.length() >= MIN_SEGMENT_M {
                out.push(LinkCapsule {
                    link: id,
                    a: DVec3::ZERO,
                    b: end,
                    radius_m: over.unwrap_or_else(|| default_radius_of(&link.name)),
                    source: CapsuleSource::Segment,
                    element: None,
                });
            }
        }
    }
    out
}

/// The capsules of one link's collision elements, each with the element it covers (`None`:
/// all of them) and its source. See [`fit_link_capsules`].
fn link_fits(elements: &[LinkCollision]) -> Vec<(Option<usize>, FittedCapsule, CapsuleSource)> {
    let source_of = |e: &LinkCollision| match e.geometry {
        LinkGeometry::Mesh { .. } => CapsuleSource::MeshFit,
        _ => CapsuleSource::Primitive,
    };
    if let [only] = elements
        && let Some(exact) = exact_primitive(only)
    {
        return vec![(None, exact, CapsuleSource::Primitive)];
    }
    let singles: Vec<FittedCapsule> = elements
        .iter()
        .filter_map(|e| exact_primitive(e).or_else(|| fit_capsule(&element_balls(e))))
        .collect();
    let all: Vec<Ball> = elements.iter().flat_map(element_balls).collect();
    let source = if elements
        .iter()
        .any(|e| source_of(e) == CapsuleSource::MeshFit)
    {
        CapsuleSource::MeshFit
    } else {
        CapsuleSource::Primitive
    };
    let Some(joint) = fit_capsule(&all) else {
        return Vec::new();
    };
    let sum: f64 = singles.iter().map(FittedCapsule::volume_m3).sum();
    if elements.len() > 1
        && singles.len() == elements.len()
        && joint.volume_m3() > SPLIT_VOLUME_RATIO * sum
    {
        return elements
            .iter()
            .zip(singles)
            .enumerate()
            .map(|(i, (e, fit))| (Some(i), fit, source_of(e)))
            .collect();
    }
    vec![(None, joint, source)]
}

/// The capsule of a lone cylinder, capsule or sphere: its own axis and radius.
fn exact_primitive(c: &LinkCollision) -> Option<FittedCapsule> {
    let (half, radius_m) = match c.geometry {
        LinkGeometry::Sphere { radius_m } => (DVec3::ZERO, radius_m),
        LinkGeometry::Cylinder { radius_m, length_m }
        | LinkGeometry::Capsule { radius_m, length_m } => (DVec3::Z * (length_m * 0.5), radius_m),
        LinkGeometry::Box { .. } | LinkGeometry::Mesh { .. } => return None,
    };
    Some(FittedCapsule {
        a: c.origin.transform_point(-half),
        b: c.origin.transform_point(half),
        radius_m,
    })
}

/// The balls whose enclosing capsule contains the element (link frame).
fn element_balls(c: &LinkCollision) -> Vec<Ball> {
    let point = |center| Ball {
        center,
        radius_m: 0.0,
    };
    match &c.geometry {
        LinkGeometry::Mesh { vertices_m, .. } => vertices_m.iter().copied().map(point).collect(),
        LinkGeometry::Box { half_extents_m: h } => (0..8)
            .map(|k| {
                let s = DVec3::new(
                    if k & 1 == 0 { -1.0 } else { 1.0 },
                    if k & 2 == 0 { -1.0 } else { 1.0 },
                    if k & 4 == 0 { -1.0 } else { 1.0 },
                );
                point(c.origin.transform_point(*h * s))
            })
            .collect(),
        LinkGeometry::Sphere { .. }
        | LinkGeometry::Cylinder { .. }
        | LinkGeometry::Capsule { .. } => {
            let Some(f) = exact_primitive(c) else {
                return Vec::new();
            };
            [f.a, f.b]
                .into_iter()
                .map(|center| Ball {
                    center,
                    radius_m: f.radius_m,
                })
                .collect()
        }
    }
}
