//! Convex decomposition of a non-convex triangle mesh (parry's VHACD) into conservative hulls,
//! so one obstacle may be several convex parts.

use glam::DVec3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::ConvexPolyhedron;
use parry3d_f64::transformation::vhacd::{VHACD, VHACDParameters};

use super::hull::{ConvexHull, HullBuildError, HullSettings};

/// Why a mesh could not be decomposed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DecomposeError {
    /// The mesh has no triangle, or a triangle names a vertex that does not exist.
    #[error("the mesh has no triangle or a triangle index is out of range")]
    BadMesh,
    /// A vertex is not finite.
    #[error("vertex {index} is not finite")]
    NotFinite {
        /// The first bad vertex.
        index: usize,
    },
    /// A part's hull could not be built.
    #[error("a convex part failed: {0}")]
    Part(#[from] HullBuildError),
}

impl From<DecomposeError> for super::mesh::MeshBuildError {
    fn from(e: DecomposeError) -> Self {
        match e {
            DecomposeError::BadMesh => Self::IndexOutOfRange { triangle: 0 },
            DecomposeError::NotFinite { index } => Self::NotFinite { index },
            DecomposeError::Part(h) => Self::Hull(h),
        }
    }
}

/// How finely to decompose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecomposeSettings {
    /// Voxel resolution of VHACD along the longest axis.
    pub resolution: u32,
    /// Largest concavity kept in one part (m, relative to the mesh size as VHACD defines it).
    pub concavity: f64,
    /// Most parts.
    pub max_parts: u32,
    /// How each part's hull is built.
    pub hull: HullSettings,
}

impl Default for DecomposeSettings {
    fn default() -> Self {
        Self {
            resolution: 64,
            concavity: 0.01,
            max_parts: 16,
            hull: HullSettings::default(),
        }
    }
}

/// Splits a closed triangle mesh (obstacle frame) into convex hulls that hold it: VHACD's
/// parts (the hull of the mesh pieces in each part's voxels), then every triangle not wholly
/// inside one part's hull is given, whole, to the part nearest its centroid; a part without
/// volume (flat, or fewer than four points) is thickened by a hair of the mesh's size. So
/// every triangle lies inside one part, whatever VHACD's clipping did. Allocates, and costs
/// far more than a solve: call it off the real-time path.
///
/// # Errors
/// [`DecomposeError`] for a malformed mesh or a part whose hull fails.
pub fn decompose_mesh(
    vertices: &[DVec3],
    triangles: &[[u32; 3]],
    settings: &DecomposeSettings,
) -> Result<Vec<ConvexHull>, DecomposeError> {
    if let Some(index) = vertices.iter().position(|v| !v.is_finite()) {
        return Err(DecomposeError::NotFinite { index });
    }
    if triangles.is_empty()
        || triangles
            .iter()
            .flatten()
            .any(|&i| i as usize >= vertices.len())
    {
        return Err(DecomposeError::BadMesh);
    }
    settings.hull.validate()?;
    let params = VHACDParameters {
        resolution: settings.resolution,
        concavity: settings.concavity,
        max_convex_hulls: settings.max_parts,
        ..VHACDParameters::default()
    };
    let vhacd = VHACD::decompose(&params, vertices, triangles, true);
    let mut parts: Vec<Vec<DVec3>> = vhacd
        .compute_exact_convex_hulls(vertices, triangles)
        .into_iter()
        .map(|(points, _)| points)
        .filter(|points| !points.is_empty())
        .collect();
    if parts.is_empty() {
        // VHACD found nothing (a tiny or open mesh): the whole mesh is one part.
        parts.push(vertices.to_vec());
    }
    let (lo, hi) = vertices
        .iter()
        .fold((vertices[0], vertices[0]), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    let hair = 1e-4 * (hi - lo).max_element().max(1e-9);
    let raw: Vec<Option<ConvexPolyhedron>> = parts
        .iter()
        .map(|p| ConvexPolyhedron::from_convex_hull(p))
        .collect();
    let inside = |hull: &Option<ConvexPolyhedron>, p: DVec3| {
        hull.as_ref()
            .is_some_and(|h| h.distance_to_local_point(p, true) <= 1e-5 * hair)
    };
    let mut extra: Vec<Vec<DVec3>> = vec![Vec::new(); parts.len()];
    for t in triangles {
        let corners = t.map(|i| vertices[i as usize]);
        if raw.iter().any(|h| corners.iter().all(|c| inside(h, *c))) {
            continue;
        }
        let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
        let nearest = parts
            .iter()
            .zip(&raw)
            .map(|(points, hull)| match hull {
                Some(h) => h.distance_to_local_point(centroid, true),
                None => points
                    .iter()
                    .map(|p| p.distance(centroid))
                    .fold(f64::INFINITY, f64::min),
            })
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0, |(i, _)| i);
        extra[nearest].extend_from_slice(&corners);
    }
    parts
        .into_iter()
        .zip(extra)
        .map(|(mut points, more)| {
            points.extend(more);
            match ConvexHull::build(&points, &settings.hull) {
                Err(
                    HullBuildError::TooFewPoints { .. }
                    | HullBuildError::Coincident
                    | HullBuildError::Collinear
                    | HullBuildError::Coplanar,
                ) => ConvexHull::build(&thicken(&points, hair), &settings.hull),
                other => other,
            }
            .map_err(DecomposeError::from)
        })
        .collect()
}

/// The points and their copies moved by `hair` along each axis both ways: a set with volume
/// that holds the points.
fn thicken(points: &[DVec3], hair: f64) -> Vec<DVec3> {
    let steps = [
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Y,
        DVec3::NEG_Y,
        DVec3::Z,
        DVec3::NEG_Z,
    ];
    points
        .iter()
        .flat_map(|p| std::iter::once(*p).chain(steps.iter().map(move |s| *p + *s * hair)))
        .collect()
}
