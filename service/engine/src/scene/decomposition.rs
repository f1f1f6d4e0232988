//! Convex decomposition of a non-convex triangle mesh (parry's VHACD) into hulls, so one
//! obstacle may be several convex parts.

use glam::DVec3;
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

/// How finely to decompose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecomposeSettings {
    /// Voxel resolution of VHACD along the longest axis.
    pub resolution: u32,
    /// Largest concavity kept in one part (m, relative to the mesh size as VHACD defines it).
    pub concavity: f64,
    /// Most parts.
    pub max_parts: u32,
    /// Vertex budget of each part's hull.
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

/// Splits a closed triangle mesh (obstacle frame) into convex hulls. Allocates, and costs far
/// more than a solve (a voxelisation and a hull per part): call it off the real-time path.
///
/// # Errors
/// [`DecomposeError`] for a malformed mesh or a degenerate part.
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
    let params = VHACDParameters {
        resolution: settings.resolution,
        concavity: settings.concavity,
        max_convex_hulls: settings.max_parts,
        ..VHACDParameters::default()
    };
    let vhacd = VHACD::decompose(&params, vertices, triangles, true);
    vhacd
        .compute_exact_convex_hulls(vertices, triangles)
        .into_iter()
        .filter(|(points, _)| points.len() >= 4)
        .map(|(points, _)| ConvexHull::build(&points, &settings.hull).map_err(DecomposeError::from))
        .collect()
}
