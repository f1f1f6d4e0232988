//! Convex hulls of point clouds (QuickHull), simplified conservatively to a bounded error.
//!
//! Points strictly inside the hull of a few dozen support points are dropped first
//! (Akl-Toussaint); a small remainder gets its exact hull (parry's QuickHull), kept when it
//! fits the vertex budget `K`. Otherwise the hull is replaced by a bounding polytope: the
//! intersection of supporting half-spaces, first in `K/2 + 2` directions spread over the
//! sphere, then refined by cutting planes until no vertex of the polytope lies farther than
//! the error bound from an inner polytope (the exact hull when it is small, else the hull of
//! support points, which it grows as it goes). Every half-space holds every input point, so
//! the polytope contains the cloud and distances to it never overstate clearance. Its
//! farthest point from the exact hull is one of its vertices (distance to a convex set is
//! convex), and the exact hull holds the inner polytope, so the largest vertex distance from
//! the inner polytope bounds the true error from above: it is reported as
//! [`ConvexHull::excess_m`]. A vertex beyond the bound is cut off by the supporting plane
//! normal to its gap, so the budget grows only where the shape needs it. The polytope's
//! vertices are found through the dual: the hull of the points `d_i / h_i`, each of whose
//! faces is a vertex where three planes meet.

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Instant;

use glam::DVec3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{ConvexPolyhedron, SupportMap};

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
    #[error(
        "hull settings out of range: max_vertices >= 8 and <= vertex_cap, error bounds finite and >= 0"
    )]
    Settings,
}

/// How hulls are built: the vertex budget and the error bound of the simplification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullSettings {
    /// Vertex budget: an exact hull with at most this many vertices is kept as it is, and a
    /// simplification starts from about this many vertices.
    pub max_vertices: usize,
    /// Error bound, absolute part (m): the simplified hull reaches at most
    /// `max(max_error_m, max_error_fraction * size)` beyond the exact hull, where `size` is
    /// the object's smallest width (so a thin plate or a can is held to its own scale).
    pub max_error_m: f64,
    /// Error bound, relative part: a fraction of the object's smallest width.
    pub max_error_fraction: f64,
    /// Most vertices the budget may grow to while meeting the bound; if the cap is reached
    /// first, the hull is still conservative and its [`ConvexHull::excess_m`] says how far
    /// it reaches.
    pub vertex_cap: usize,
}

impl Default for HullSettings {
    fn default() -> Self {
        Self {
            max_vertices: 64,
            max_error_m: 0.002,
            max_error_fraction: 0.05,
            vertex_cap: 1024,
        }
    }
}

impl HullSettings {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`HullBuildError::Settings`] for a budget below 8 or above the cap, or an error bound
    /// that is negative or not finite.
    pub fn validate(&self) -> Result<(), HullBuildError> {
        let bound = |v: f64| v.is_finite() && v >= 0.0;
        let ok = self.max_vertices >= 8
            && self.vertex_cap >= self.max_vertices
            && bound(self.max_error_m)
            && bound(self.max_error_fraction);
        if ok {
            Ok(())
        } else {
            Err(HullBuildError::Settings)
        }
    }

    /// The error bound for an object whose smallest width is `size_m` (m).
    #[must_use]
    pub fn tolerance_m(&self, size_m: f64) -> f64 {
        self.max_error_m.max(self.max_error_fraction * size_m)
    }
}

/// Candidate sets up to this many points get their exact hull (QuickHull), kept if it fits
/// the budget.
const EXACT_LIMIT: usize = 2048;

/// Exact hulls up to this many vertices are the inner polytope themselves (the error is then
/// measured exactly); larger ones are stood for by the hull of their supports.
const INNER_EXACT_LIMIT: usize = 256;

/// Directions whose support points form the inner polytope.
const INNER_DIRECTIONS: usize = 128;

/// Clouds above this many points are first thinned to those not strictly inside the hull of
/// their support points (Akl-Toussaint), which QuickHull then sees.
const PREFILTER_ABOVE: usize = 2048;

/// Support directions of that inner hull.
const PREFILTER_DIRECTIONS: usize = 48;

/// Most refinement rounds (each cuts every vertex beyond the bound).
const MAX_ROUNDS: usize = 48;

/// The support function of a polytope by hill climbing over its vertex graph, from where the
/// last query ended: a vertex that no neighbour beats in a direction is the polytope's
/// farthest one in it (a linear function on a polytope has no other local maximum), and the
/// successive directions of one distance query are close, so a query costs a few dot
/// products whatever the vertex count, where a scan costs one per vertex. Lock-free: the
/// warm start is a relaxed atomic, any value of which gives the right answer.
#[derive(Debug)]
pub(super) struct ClimbSupport {
    points: Vec<DVec3>,
    /// `adjacent[offsets[i]..offsets[i + 1]]` are the neighbours of vertex `i`.
    offsets: Vec<u32>,
    adjacent: Vec<u32>,
    start: AtomicU32,
}

impl ClimbSupport {
    fn new(poly: &ConvexPolyhedron) -> Self {
        let points = poly.points().to_vec();
        let mut lists = vec![Vec::new(); points.len()];
        for e in poly.edges() {
            let [a, b] = e.vertices;
            lists[a as usize].push(b);
            lists[b as usize].push(a);
        }
        let mut offsets = Vec::with_capacity(points.len() + 1);
        let mut adjacent = Vec::new();
        offsets.push(0);
        for mut l in lists {
            l.sort_unstable();
            l.dedup();
            adjacent.extend(l);
            offsets.push(adjacent.len() as u32);
        }
        Self {
            points,
            offsets,
            adjacent,
            start: AtomicU32::new(0),
        }
    }
}

impl Clone for ClimbSupport {
    fn clone(&self) -> Self {
        Self {
            points: self.points.clone(),
            offsets: self.offsets.clone(),
            adjacent: self.adjacent.clone(),
            start: AtomicU32::new(self.start.load(Ordering::Relaxed)),
        }
    }
}

impl SupportMap for ClimbSupport {
    #[inline]
    fn local_support_point(&self, dir: DVec3) -> DVec3 {
        let n = self.points.len();
        let mut i = (self.start.load(Ordering::Relaxed) as usize).min(n - 1);
        let mut best = self.points[i].dot(dir);
        loop {
            let (from, to) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
            let mut next = i;
            for &j in &self.adjacent[from..to] {
                let d = self.points[j as usize].dot(dir);
                if d > best {
                    best = d;
                    next = j as usize;
                }
            }
            if next == i {
                break;
            }
            i = next;
        }
        self.start.store(i as u32, Ordering::Relaxed);
        self.points[i]
    }
}

/// A convex obstacle: a polytope and its face planes.
#[derive(Debug, Clone)]
pub struct ConvexHull {
    core: ConvexPolyhedron,
    climb: ClimbSupport,
    /// Outward unit normals and offsets of the core's faces, `n . x <= offset` inside.
    planes: Vec<(DVec3, f64)>,
    /// Vertices of the exact hull, when it was computed (clouds with few candidates).
    pub exact_vertices: Option<usize>,
    /// Whether the hull is the exact one (else the bounding polytope).
    pub is_exact: bool,
    /// Points given.
    pub input_points: usize,
    /// How far the hull may reach beyond the exact hull of the points (m): an upper bound of
    /// the largest distance of a vertex from it (equal to it when the exact hull was small
    /// enough to measure against); 0 for an exact hull.
    pub excess_m: f64,
    /// The error bound this hull was built to (m), from the settings and the object's size.
    pub tolerance_m: f64,
    /// The object's smallest width (m), over the directions the hull was built from.
    pub size_m: f64,
    /// Wall time of the build, validation to simplification (s).
    pub build_time_s: f64,
}

impl ConvexHull {
    /// Builds the simplified hull of `points` (obstacle frame, m).
    ///
    /// # Errors
    /// [`HullBuildError`] for too few, non-finite, coincident, collinear or coplanar points,
    /// or settings out of range.
    pub fn build(points: &[DVec3], settings: &HullSettings) -> Result<Self, HullBuildError> {
        let started = Instant::now();
        settings.validate()?;
        check_points(points)?;
        let mut candidates = if points.len() > PREFILTER_ABOVE {
            prefilter(points)
        } else {
            points.to_vec()
        };
        let mut exact_vertices = None;
        let mut exact = None;
        if candidates.len() <= EXACT_LIMIT {
            let (vertices, triangles) = parry3d_f64::transformation::try_convex_hull(&candidates)
                .map_err(|_| HullBuildError::Failed)?;
            exact_vertices = Some(vertices.len());
            exact = Some(
                ConvexPolyhedron::from_convex_mesh(vertices.clone(), &triangles)
                    .ok_or(HullBuildError::Failed)?,
            );
            candidates = vertices;
        }
        let outer: Vec<DVec3> = sphere_directions(settings.max_vertices / 2 + 2).collect();
        let inner: Vec<DVec3> = sphere_directions(INNER_DIRECTIONS).collect();
        let all: Vec<DVec3> = outer.iter().chain(&inner).copied().collect();
        let supports = supports(&candidates, &all);
        // The inner polytope: the exact hull when it is small, else the hull of the supports.
        let inner_points: Vec<DVec3> = if candidates.len() <= INNER_EXACT_LIMIT {
            candidates.clone()
        } else {
            let mut s: Vec<DVec3> = supports.iter().map(|(_, p)| *p).collect();
            s.sort_by(|a, b| {
                a.to_array()
                    .partial_cmp(&b.to_array())
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            s.dedup();
            s
        };
        // The smallest width lies along a face normal or close to one: the spread directions
        // and the inner polytope's face normals, measured on the inner polytope (never wider
        // than the object, so the bound is never looser than asked).
        let inner_poly = ConvexPolyhedron::from_convex_hull(&inner_points);
        let widths: Vec<DVec3> = all
            .iter()
            .copied()
            .chain(
                inner_poly
                    .iter()
                    .flat_map(|p| p.faces().iter().map(|f| f.normal)),
            )
            .collect();
        let size_m = smallest_width(&inner_points, &widths);
        let tolerance_m = settings.tolerance_m(size_m);
        let exact_small = exact_vertices.is_some_and(|n| n <= settings.max_vertices);
        let (core, excess_m, is_exact) = match (exact, exact_small) {
            (Some(e), true) => (e, 0.0, true),
            (exact, _) => {
                let heights = supports[..outer.len()].iter().map(|(h, _)| *h).collect();
                let refined = Refinement {
                    candidates: &candidates,
                    inner: inner_points,
                    vertex_cap: settings.vertex_cap,
                    tolerance_m,
                }
                .run(outer, heights);
                match (refined, exact) {
                    (Some((core, excess)), _) => (core, excess, false),
                    // The simplification failed numerically: the exact hull is always safe.
                    (None, Some(e)) => (e, 0.0, true),
                    (None, None) => {
                        let (v, t) = parry3d_f64::transformation::try_convex_hull(&candidates)
                            .map_err(|_| HullBuildError::Failed)?;
                        let e = ConvexPolyhedron::from_convex_mesh(v, &t)
                            .ok_or(HullBuildError::Failed)?;
                        (e, 0.0, true)
                    }
                }
            }
        };
        let planes = face_planes(&core);
        Ok(Self {
            climb: ClimbSupport::new(&core),
            core,
            planes,
            exact_vertices,
            is_exact,
            input_points: points.len(),
            excess_m,
            tolerance_m,
            size_m,
            build_time_s: started.elapsed().as_secs_f64(),
        })
    }

    /// The hull of points that are already the vertices of the convex polytope wanted (a
    /// k-DOP's corners): exact, one QuickHull and no simplification, for the scene cloud's
    /// parts, which are built many to a camera frame.
    ///
    /// # Errors
    /// [`HullBuildError`] as [`ConvexHull::build`] for points it refuses.
    pub(super) fn of_polytope(vertices: &[DVec3]) -> Result<Self, HullBuildError> {
        let started = Instant::now();
        check_points(vertices)?;
        let (v, t) = parry3d_f64::transformation::try_convex_hull(vertices)
            .map_err(|_| HullBuildError::Failed)?;
        let exact_vertices = v.len();
        let core = ConvexPolyhedron::from_convex_mesh(v, &t).ok_or(HullBuildError::Failed)?;
        let planes = face_planes(&core);
        let normals: Vec<DVec3> = planes.iter().map(|(n, _)| *n).collect();
        let size_m = smallest_width(core.points(), &normals);
        Ok(Self {
            climb: ClimbSupport::new(&core),
            core,
            planes,
            exact_vertices: Some(exact_vertices),
            is_exact: true,
            input_points: vertices.len(),
            excess_m: 0.0,
            tolerance_m: 0.0,
            size_m,
            build_time_s: started.elapsed().as_secs_f64(),
        })
    }

    /// The polytope core (obstacle frame).
    #[must_use]
    pub fn core(&self) -> &ConvexPolyhedron {
        &self.core
    }

    /// The core's support function for the narrow phase (hill climbing, see
    /// [`ClimbSupport`]).
    pub(super) fn support(&self) -> &ClimbSupport {
        &self.climb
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

/// Rejects too few points, a point not finite or too far, and clouds without volume.
fn check_points(points: &[DVec3]) -> Result<(), HullBuildError> {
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
    check_volume(points)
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

/// The points not strictly inside the hull of their supports in a few directions: every
/// vertex of the cloud's hull is among them.
fn prefilter(points: &[DVec3]) -> Vec<DVec3> {
    let dirs: Vec<DVec3> = sphere_directions(PREFILTER_DIRECTIONS).collect();
    let supports: Vec<DVec3> = supports(points, &dirs).iter().map(|(_, s)| *s).collect();
    let Ok((sv, st)) = parry3d_f64::transformation::try_convex_hull(&supports) else {
        return points.to_vec();
    };
    let scale = sv.iter().map(|v| v.abs().max_element()).fold(0.0, f64::max);
    let tol = 1e-9 * scale.max(1e-12);
    let planes: Vec<(DVec3, f64)> = st
        .iter()
        .filter_map(|t| {
            let [a, b, c] = t.map(|i| sv[i as usize]);
            let n = (b - a).cross(c - a).try_normalize()?;
            Some((n, n.dot(a) - tol))
        })
        .collect();
    if planes.len() < 4 {
        return points.to_vec();
    }
    points
        .iter()
        .copied()
        .filter(|p| planes.iter().any(|(n, o)| n.dot(*p) >= *o))
        .collect()
}

/// The object's smallest width over `dirs` (m).
fn smallest_width(vertices: &[DVec3], dirs: &[DVec3]) -> f64 {
    dirs.iter()
        .map(|d| {
            let (lo, hi) = vertices
                .iter()
                .map(|v| d.dot(*v))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x), hi.max(x))
                });
            hi - lo
        })
        .fold(f64::INFINITY, f64::min)
}

/// For each direction, the largest `d . p` over `points` and the point that attains it.
fn supports(points: &[DVec3], dirs: &[DVec3]) -> Vec<(f64, DVec3)> {
    let mut best = vec![(f64::NEG_INFINITY, DVec3::ZERO); dirs.len()];
    for p in points {
        for ((h, s), d) in best.iter_mut().zip(dirs) {
            let v = d.dot(*p);
            if v > *h {
                *h = v;
                *s = *p;
            }
        }
    }
    best
}

/// Cutting-plane refinement of a bounding polytope between two bounds of the cloud's hull:
/// the outer polytope (supporting half-spaces, always containing the cloud) and an inner one
/// (the hull of some of its points, contained in the exact hull). A vertex's distance from
/// the inner polytope bounds its distance from the exact hull from above, so the error
/// reported is never below the true one. A vertex farther than the bound is cut by the
/// supporting plane normal to its gap, and that plane's support point joins the inner
/// polytope, so both close in where the shape needs it.
struct Refinement<'a> {
    /// Points that hold the hull's vertices (m).
    candidates: &'a [DVec3],
    /// Points of the inner polytope (m).
    inner: Vec<DVec3>,
    /// Most vertices of the outer polytope.
    vertex_cap: usize,
    /// Error bound (m).
    tolerance_m: f64,
}

impl Refinement<'_> {
    /// The outer polytope from `dirs` (unit) and their support `heights`, refined; and its
    /// error bound (m). `None` if the polytope cannot be formed.
    fn run(
        mut self,
        mut dirs: Vec<DVec3>,
        mut heights: Vec<f64>,
    ) -> Option<(ConvexPolyhedron, f64)> {
        let centre = self.inner.iter().copied().sum::<DVec3>() / self.inner.len() as f64;
        let mut best: Option<(ConvexPolyhedron, f64)> = None;
        for _ in 0..MAX_ROUNDS {
            let inner = ConvexPolyhedron::from_convex_hull(&self.inner)?;
            let relative: Vec<f64> = dirs
                .iter()
                .zip(&heights)
                .map(|(d, h)| h - d.dot(centre))
                .collect();
            let corners = polytope_vertices(&dirs, &relative, centre)?;
            let mut excess = 0.0f64;
            let mut gaps = Vec::new();
            for v in &corners {
                let proj = inner.project_local_point(*v, true);
                let gap = *v - proj.point;
                let e = if proj.is_inside { 0.0 } else { gap.length() };
                excess = excess.max(e);
                if e > self.tolerance_m {
                    gaps.push(gap / e);
                }
            }
            let done = gaps.is_empty() || corners.len() >= self.vertex_cap;
            best = Some((ConvexPolyhedron::from_convex_hull(&corners)?, excess));
            if done {
                break;
            }
            // Cuts nearly parallel to a plane already there add nothing but slivers.
            gaps.retain(|n| !dirs.iter().any(|d| d.dot(*n) > 1.0 - 1e-9));
            if gaps.is_empty() {
                break;
            }
            for (n, (h, s)) in gaps.iter().zip(supports(self.candidates, &gaps)) {
                dirs.push(*n);
                heights.push(h);
                self.inner.push(s);
            }
        }
        // Round-off in a sliver of the dual could pull a corner inward: the polytope must
        // still hold every candidate, else the caller keeps the exact hull.
        let (core, excess) = best?;
        let scale = core
            .points()
            .iter()
            .map(|c| c.distance(centre))
            .fold(0.0, f64::max);
        let planes = face_planes(&core);
        let holds = self
            .candidates
            .iter()
            .all(|v| planes.iter().all(|(n, o)| n.dot(*v) <= o + 1e-9 * scale));
        holds.then_some((core, excess))
    }
}

/// Vertices of `{x : d_i . (x - centre) <= h_i}` (all `h_i > 0`), found as the faces of the
/// hull of the dual points `d_i / h_i`, nudged outward by a rounding hair so that no point of
/// the hull falls outside by round-off.
fn polytope_vertices(dirs: &[DVec3], heights: &[f64], centre: DVec3) -> Option<Vec<DVec3>> {
    if heights.iter().any(|h| *h <= 0.0) {
        return None;
    }
    let dual: Vec<DVec3> = dirs.iter().zip(heights).map(|(d, h)| *d / *h).collect();
    let (dv, faces) = parry3d_f64::transformation::try_convex_hull(&dual).ok()?;
    let scale = heights.iter().copied().fold(0.0, f64::max);
    let mut out: Vec<DVec3> = Vec::with_capacity(faces.len());
    for f in &faces {
        let [q0, q1, q2] = f.map(|k| dv[k as usize]);
        // The face's plane is {x : v . x = 1}: v is its normal over its offset.
        let n = (q1 - q0).cross(q2 - q0);
        let offset = n.dot(q0);
        if offset.abs() < 1e-300 || !n.is_finite() {
            continue;
        }
        let v = n / offset;
        if !v.is_finite() {
            return None;
        }
        if !out.iter().any(|w| w.distance(v) <= 1e-9 * scale) {
            out.push(v);
        }
    }
    let grow = 1.0 + 1e-9;
    let out: Vec<DVec3> = out.into_iter().map(|v| centre + v * grow).collect();
    // Every plane must hold every vertex (up to round-off), else the construction failed.
    let ok = out.iter().all(|v| {
        dirs.iter()
            .zip(heights)
            .all(|(d, h)| d.dot(*v - centre) <= *h * (1.0 + 1e-6) + 1e-12)
    });
    (ok && out.len() >= 4).then_some(out)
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
