//! Convex hulls of point clouds (QuickHull), simplified conservatively to a vertex budget.
//!
//! Small clouds get their exact hull (parry's QuickHull) when it fits the vertex budget `K`.
//! Otherwise the hull is replaced by a bounding polytope: the intersection of the supporting
//! half-spaces of the cloud in `F = K/2 + 2` directions spread over the sphere. Every input
//! point satisfies every half-space, so the polytope contains the cloud and distances to it
//! never overstate clearance; a simple polytope with `F` faces has at most `2F - 4 = K`
//! vertices. Its vertices are found through the dual: the hull (QuickHull again) of the
//! points `d_i / h_i`, each of whose faces is a vertex where three planes meet. Finding the
//! supports is one pass over the cloud, so a large cloud costs a small fraction of its exact
//! hull (the README has the measured build times).

use std::time::Instant;

use glam::DVec3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::ConvexPolyhedron;

/// Largest accepted coordinate of an obstacle position or a cloud point, m. Hulls check their
/// points against it, and obstacles (which may be hulls) their poses.
pub const MAX_COORDINATE_M: f64 = 1.0e6;

/// Why a point cloud has no hull.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum HullBuildError {
    /// Fewer than four points.
    #[error("a hull needs at least 4 points, got {found}")]
    TooFewPoints {
        /// Points given.
        found: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {index} is not finite")]
    NotFinite {
        /// The first bad point.
        index: usize,
    },
    /// A coordinate is beyond [`MAX_COORDINATE_M`].
    #[error("point {index} is farther than 1e6 m from the origin")]
    OutOfRange {
        /// The first bad point.
        index: usize,
    },
    /// Every point is (nearly) the same.
    #[error("all points coincide")]
    Coincident,
    /// Every point lies (nearly) on one line.
    #[error("the points are collinear")]
    Collinear,
    /// Every point lies (nearly) in one plane: the hull would have no volume.
    #[error("the points are coplanar")]
    Coplanar,
    /// The hull algorithm failed on this input.
    #[error("the convex hull algorithm failed")]
    Failed,
    /// The settings are out of range.
    #[error("max_vertices must be at least 8")]
    Settings,
}

/// How hulls are built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullSettings {
    /// Vertex budget of the simplified hull.
    pub max_vertices: usize,
}

impl Default for HullSettings {
    fn default() -> Self {
        Self { max_vertices: 64 }
    }
}

/// Clouds up to this many points get their exact hull computed first.
const EXACT_LIMIT: usize = 4096;

/// A convex obstacle: a polytope and its face planes.
#[derive(Debug, Clone)]
pub struct ConvexHull {
    core: ConvexPolyhedron,
    /// Outward unit normals and offsets of the core's faces, `n . x <= offset` inside.
    planes: Vec<(DVec3, f64)>,
    /// Vertices of the exact hull, when it was computed (small clouds).
    pub exact_vertices: Option<usize>,
    /// Whether the hull is the exact one (else the bounding polytope).
    pub is_exact: bool,
    /// Points given.
    pub input_points: usize,
    /// Wall time of the build, validation to simplification (s).
    pub build_time_s: f64,
}

impl ConvexHull {
    /// Builds the simplified hull of `points` (obstacle frame, m).
    ///
    /// # Errors
    /// [`HullBuildError`] for too few, non-finite, coincident, collinear or coplanar points.
    pub fn build(points: &[DVec3], settings: &HullSettings) -> Result<Self, HullBuildError> {
        let started = Instant::now();
        if settings.max_vertices < 8 {
            return Err(HullBuildError::Settings);
        }
        if points.len() < 4 {
            return Err(HullBuildError::TooFewPoints {
                found: points.len(),
            });
        }
        if let Some(index) = points.iter().position(|p| !p.is_finite()) {
            return Err(HullBuildError::NotFinite { index });
        }
        let far = |p: &DVec3| p.abs().max_element() > MAX_COORDINATE_M;
        if let Some(index) = points.iter().position(far) {
            return Err(HullBuildError::OutOfRange { index });
        }
        check_volume(points)?;
        let budget_planes = settings.max_vertices / 2 + 2;
        let (core, exact_vertices, is_exact) = if points.len() <= EXACT_LIMIT {
            let (vertices, triangles) = parry3d_f64::transformation::try_convex_hull(points)
                .map_err(|_| HullBuildError::Failed)?;
            let exact = vertices.len();
            if exact <= settings.max_vertices {
                let core = ConvexPolyhedron::from_convex_mesh(vertices, &triangles)
                    .ok_or(HullBuildError::Failed)?;
                (core, Some(exact), true)
            } else {
                (
                    bounding_polytope(&vertices, budget_planes)?,
                    Some(exact),
                    false,
                )
            }
        } else {
            (bounding_polytope(points, budget_planes)?, None, false)
        };
        let planes = face_planes(&core);
        Ok(Self {
            core,
            planes,
            exact_vertices,
            is_exact,
            input_points: points.len(),
            build_time_s: started.elapsed().as_secs_f64(),
        })
    }

    /// The polytope core (obstacle frame).
    #[must_use]
    pub fn core(&self) -> &ConvexPolyhedron {
        &self.core
    }

    /// Vertices of the core (obstacle frame).
    #[must_use]
    pub fn vertices(&self) -> &[DVec3] {
        self.core.points()
    }

    /// Face planes of the core (obstacle frame): outward normal and offset.
    #[must_use]
    pub fn planes(&self) -> &[(DVec3, f64)] {
        &self.planes
    }

    /// Signed distance from a point (obstacle frame) to the hull: negative inside, where
    /// it is the depth below the nearest face.
    #[must_use]
    pub fn distance_to_point(&self, p: DVec3) -> f64 {
        let outside = self.core.distance_to_local_point(p, true);
        if outside > 0.0 {
            outside
        } else {
            self.planes
                .iter()
                .map(|(n, o)| n.dot(p) - o)
                .fold(f64::NEG_INFINITY, f64::max)
        }
    }
}

/// Rejects clouds without volume, relative to their size.
fn check_volume(points: &[DVec3]) -> Result<(), HullBuildError> {
    let (mut lo, mut hi) = (points[0], points[0]);
    for p in points {
        if p.x < lo.x {
            lo = *p;
        }
        if p.x > hi.x {
            hi = *p;
        }
    }
    let far = |from: DVec3| {
        points.iter().copied().fold(from, |best, p| {
            if p.distance_squared(from) > best.distance_squared(from) {
                p
            } else {
                best
            }
        })
    };
    // Two far-apart points: start anywhere, take the farthest, then the farthest from it.
    let a = far(lo.lerp(hi, 0.5));
    let b = far(a);
    let scale = a.distance(b);
    let tol = 1e-9 * scale.max(1e-12);
    if scale <= 1e-12 {
        return Err(HullBuildError::Coincident);
    }
    let axis = (b - a) / scale;
    let off_line = |p: DVec3| (p - a - axis * (p - a).dot(axis)).length();
    let c = points.iter().copied().fold(a, |best, p| {
        if off_line(p) > off_line(best) {
            p
        } else {
            best
        }
    });
    if off_line(c) <= tol {
        return Err(HullBuildError::Collinear);
    }
    let normal = (b - a).cross(c - a).normalize();
    let height = points
        .iter()
        .map(|p| (p - a).dot(normal).abs())
        .fold(0.0, f64::max);
    if height <= tol {
        return Err(HullBuildError::Coplanar);
    }
    Ok(())
}

/// Unit directions spread evenly over the sphere (Fibonacci lattice).
fn sphere_directions(n: usize) -> impl Iterator<Item = DVec3> {
    let golden = std::f64::consts::PI * (3.0 - 5.0f64.sqrt());
    (0..n).map(move |i| {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let r = (1.0 - z * z).sqrt();
        let phi = golden * i as f64;
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

/// The intersection of the supporting half-spaces of `points` in `planes` spread directions.
fn bounding_polytope(points: &[DVec3], planes: usize) -> Result<ConvexPolyhedron, HullBuildError> {
    let centre = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let dirs: Vec<DVec3> = sphere_directions(planes).collect();
    let mut height = vec![f64::NEG_INFINITY; planes];
    for p in points {
        let r = *p - centre;
        for (h, d) in height.iter_mut().zip(&dirs) {
            *h = h.max(d.dot(r));
        }
    }
    if height.iter().any(|h| *h <= 0.0) {
        return Err(HullBuildError::Failed);
    }
    // Dual points; each face of their hull is a vertex of the polytope.
    let dual: Vec<DVec3> = dirs.iter().zip(&height).map(|(d, h)| *d / *h).collect();
    let (dv, faces) =
        parry3d_f64::transformation::try_convex_hull(&dual).map_err(|_| HullBuildError::Failed)?;
    let index_of = |v: DVec3| dual.iter().position(|d| *d == v);
    let scale = height.iter().copied().fold(0.0, f64::max);
    let mut vertices: Vec<DVec3> = Vec::with_capacity(faces.len());
    for f in &faces {
        let ids = [f[0], f[1], f[2]].map(|k| index_of(dv[k as usize]));
        let [Some(i), Some(j), Some(k)] = ids else {
            return Err(HullBuildError::Failed);
        };
        let m = glam::DMat3::from_cols(dirs[i], dirs[j], dirs[k]).transpose();
        if m.determinant().abs() < 1e-12 {
            continue;
        }
        let v = m.inverse() * DVec3::new(height[i], height[j], height[k]);
        if !vertices.iter().any(|w| w.distance(v) <= 1e-9 * scale) {
            vertices.push(v);
        }
    }
    // Nudge outward by a rounding hair so no input point falls outside by round-off.
    let grow = 1.0 + 1e-12;
    let vertices: Vec<DVec3> = vertices.into_iter().map(|v| centre + v * grow).collect();
    ConvexPolyhedron::from_convex_hull(&vertices).ok_or(HullBuildError::Failed)
}

fn face_planes(poly: &ConvexPolyhedron) -> Vec<(DVec3, f64)> {
    let adj = poly.vertices_adj_to_face();
    poly.faces()
        .iter()
        .map(|f| {
            let v = poly.points()[adj[f.first_vertex_or_edge as usize] as usize];
            (f.normal, f.normal.dot(v))
        })
        .collect()
}
