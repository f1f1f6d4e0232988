//! Triangle-mesh obstacles: a checked mesh (vertices and index triples), and its convex
//! parts: one conservative hull of the whole mesh, or a convex decomposition.

use glam::DVec3;

use super::decomposition::{DecomposeSettings, decompose_mesh};
use super::hull::{ConvexHull, HullBuildError, HullSettings, MAX_COORDINATE_M};

/// Why a triangle mesh was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MeshBuildError {
    /// No vertex or no triangle.
    #[error("the mesh has no vertex or no triangle")]
    Empty,
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {index} is not finite")]
    NotFinite {
        /// The first bad vertex.
        index: usize,
    },
    /// A vertex coordinate is beyond [`MAX_COORDINATE_M`].
    #[error("vertex {index} is farther than 1e6 m from the origin")]
    OutOfRange {
        /// The first bad vertex.
        index: usize,
    },
    /// A triangle names a vertex that does not exist (or, on the wire, an index that is not a
    /// whole number).
    #[error("triangle {triangle} names a vertex out of range")]
    IndexOutOfRange {
        /// The first bad triangle.
        triangle: usize,
    },
    /// A triangle has (nearly) zero area: a repeated index or three points on a line.
    #[error("triangle {triangle} has zero area")]
    DegenerateTriangle {
        /// The first bad triangle.
        triangle: usize,
    },
    /// The mesh's hull (or a part's) could not be built, e.g. a flat mesh.
    #[error("the mesh's hull failed: {0}")]
    Hull(#[from] HullBuildError),
    /// The convex decomposition produced no part.
    #[error("the convex decomposition found no part")]
    NoParts,
}

/// A triangle mesh that passed [`TriangleMesh::new`]'s checks (obstacle frame, m).
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleMesh {
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
}

/// A triangle's area is zero when twice it is at most this fraction of its longest edge
/// squared: a relative test, so that a small but proper triangle passes.
const DEGENERATE_AREA_RATIO: f64 = 1e-9;

impl TriangleMesh {
    /// Checks a mesh: at least one vertex and one triangle, finite vertices within
    /// [`MAX_COORDINATE_M`], indices in range, no triangle of zero area. Vertices that no
    /// triangle names are kept (they still bound the obstacle).
    ///
    /// # Errors
    /// [`MeshBuildError`] naming the first bad vertex or triangle.
    pub fn new(vertices: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshBuildError> {
        if vertices.is_empty() || triangles.is_empty() {
            return Err(MeshBuildError::Empty);
        }
        if let Some(index) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(MeshBuildError::NotFinite { index });
        }
        let far = |v: &DVec3| v.abs().max_element() > MAX_COORDINATE_M;
        if let Some(index) = vertices.iter().position(far) {
            return Err(MeshBuildError::OutOfRange { index });
        }
        let n = vertices.len();
        if let Some(triangle) = triangles
            .iter()
            .position(|t| t.iter().any(|&i| i as usize >= n))
        {
            return Err(MeshBuildError::IndexOutOfRange { triangle });
        }
        let degenerate = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let longest = (b - a)
                .length_squared()
                .max((c - b).length_squared())
                .max((a - c).length_squared());
            let twice_area = (b - a).cross(c - a).length();
            longest == 0.0 || twice_area <= DEGENERATE_AREA_RATIO * longest
        };
        if let Some(triangle) = triangles.iter().position(degenerate) {
            return Err(MeshBuildError::DegenerateTriangle { triangle });
        }
        Ok(Self {
            vertices,
            triangles,
        })
    }

    /// The vertices (m).
    #[must_use]
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// The triangles, as indices into [`TriangleMesh::vertices`].
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// One conservative hull of the whole mesh: the simplified hull of its vertices, which
    /// holds every triangle (a convex set holding a triangle's corners holds the triangle).
    ///
    /// # Errors
    /// [`MeshBuildError::Hull`] for a flat mesh or bad settings.
    pub fn hull(&self, settings: &HullSettings) -> Result<ConvexHull, MeshBuildError> {
        Ok(ConvexHull::build(&self.vertices, settings)?)
    }

    /// Convex parts by decomposition (VHACD), each a conservative hull; every triangle lies
    /// wholly inside one part, so the parts together hold the whole surface.
    /// Costs far more than a hull (a voxelisation, a hull per part): off the real-time path.
    ///
    /// # Errors
    /// [`MeshBuildError`] for a part whose hull fails or bad settings.
    pub fn convex_parts(
        &self,
        settings: &DecomposeSettings,
    ) -> Result<Vec<ConvexHull>, MeshBuildError> {
        let parts = decompose_mesh(&self.vertices, &self.triangles, settings)?;
        if parts.is_empty() {
            return Err(MeshBuildError::NoParts);
        }
        Ok(parts)
    }
}
