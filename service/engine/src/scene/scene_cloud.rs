//! Scene clouds: a depth camera's whole cloud (a table with objects on it) segmented into
//! convex parts that together contain every point: a slab for the support plane and one
//! conservative hull per cluster of the rest.
//!
//! Steps, each O(n) in the points or smaller:
//! 1. a strided sample taken (every point is checked, finite and within
//!    [`MAX_COORDINATE_M`], as the grid bins it);
//! 2. the support plane found in the sample by seeded RANSAC and refined by least squares
//!    (its frame: z the normal, x the main in-plane direction of its inliers);
//! 3. the points binned into a hash grid of voxels in that frame, each voxel keeping the
//!    exact bounds of its points;
//! 4. the voxels whose points all lie within the plane tolerance of the plane become the
//!    slab part, as thick as its points spread along the normal and at least a voxel;
//! 5. the other voxels clustered (voxels within `ceil(tolerance / voxel)` cells of each
//!    other in every axis join one cluster, so no two points closer than the tolerance are
//!    split), each cluster a k-DOP (the 26 directions of axes, edges and corners of the
//!    plane frame) around its voxels' point bounds, at least a voxel thick in every axis;
//! 6. beyond `max_parts`, the clusters nearest each other (by the gap between their boxes)
//!    merged.
//!
//! Each part holds the bounds of its voxels' points, so every input point is inside (or on)
//! some part: the arm never sees free space where the camera saw a point.

use std::time::Instant;

use glam::{DMat3, DVec3};

use super::hull::{ConvexHull, HullBuildError, MAX_COORDINATE_M};
use super::kdop::KDop;
use super::support_plane::{PlaneSearch, SplitMix, find_support_plane};
use super::voxel_grid::{VoxelGrid, key_offset};

/// Points the support plane is searched in (a strided sample of the cloud).
const PLANE_SAMPLE: usize = 2048;

/// Largest neighbourhood of the clustering, in cells either side.
const MAX_CLUSTER_CELLS: f64 = 4.0;

/// A cloud whose points all lie within this distance of one plane (or line) spans no
/// volume (m).
pub const SCENE_CLOUD_FLAT_M: f64 = 1e-9;

/// How a scene cloud is segmented. Build it, then [`SceneCloudSettings::validate`] (the
/// builder validates again).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneCloudSettings {
    /// Edge of the voxels the cloud is binned into (m, 1e-4 to 1). Also the least thickness
    /// of every part.
    pub voxel_m: f64,
    /// Points closer than this are always in one cluster (m, > 0, at most 4 voxels).
    pub cluster_tolerance_m: f64,
    /// Points within this distance of the support plane belong to it (m, > 0, at most 0.1).
    pub plane_tolerance_m: f64,
    /// Least share of the (sampled) points a plane must hold to become the slab (0 to 1].
    pub min_plane_fraction: f64,
    /// RANSAC draws of the support-plane search (1 to 100,000).
    pub ransac_iterations: u32,
    /// Seed of the RANSAC draws: the same cloud and seed give the same parts.
    pub seed: u64,
    /// Most parts (1 to 256); nearest clusters are merged beyond it.
    pub max_parts: usize,
    /// Vertex budget of each part's hull (>= 8): 48 or more is a 26-DOP, 32 an 18-DOP, 24 a
    /// 14-DOP, less a box.
    pub part_max_vertices: usize,
}

impl Default for SceneCloudSettings {
    fn default() -> Self {
        Self {
            voxel_m: 0.01,
            cluster_tolerance_m: 0.01,
            plane_tolerance_m: 0.01,
            min_plane_fraction: 0.1,
            ransac_iterations: 100,
            seed: 0x5eed_c10d,
            max_parts: 32,
            part_max_vertices: 48,
        }
    }
}

/// Which setting of [`SceneCloudSettings`] is out of range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum SceneCloudSettingsError {
    /// `voxel_m` not in 1e-4..=1 m.
    #[error("voxel_m must be within 1e-4 and 1 m")]
    VoxelSize,
    /// `cluster_tolerance_m` not positive or beyond four voxels.
    #[error("cluster_tolerance_m must be > 0 and at most 4 voxels")]
    ClusterTolerance,
    /// `plane_tolerance_m` not in (0, 0.1] m.
    #[error("plane_tolerance_m must be > 0 and at most 0.1 m")]
    PlaneTolerance,
    /// `min_plane_fraction` not in (0, 1].
    #[error("min_plane_fraction must be > 0 and at most 1")]
    MinPlaneFraction,
    /// `ransac_iterations` not in 1..=100,000.
    #[error("ransac_iterations must be within 1 and 100000")]
    RansacIterations,
    /// `max_parts` not in 1..=256.
    #[error("max_parts must be within 1 and 256")]
    MaxParts,
    /// `part_max_vertices` below 8.
    #[error("part_max_vertices must be at least 8")]
    PartVertices,
}

impl SceneCloudSettings {
    /// Checks every setting.
    ///
    /// # Errors
    /// [`SceneCloudSettingsError`] naming the first bad one.
    pub fn validate(&self) -> Result<(), SceneCloudSettingsError> {
        let within = |v: f64, lo: f64, hi: f64| v.is_finite() && v >= lo && v <= hi;
        if !within(self.voxel_m, 1e-4, 1.0) {
            return Err(SceneCloudSettingsError::VoxelSize);
        }
        let tol = self.cluster_tolerance_m;
        if !(within(tol, 0.0, MAX_CLUSTER_CELLS * self.voxel_m) && tol > 0.0) {
            return Err(SceneCloudSettingsError::ClusterTolerance);
        }
        if !(within(self.plane_tolerance_m, 0.0, 0.1) && self.plane_tolerance_m > 0.0) {
            return Err(SceneCloudSettingsError::PlaneTolerance);
        }
        if !(within(self.min_plane_fraction, 0.0, 1.0) && self.min_plane_fraction > 0.0) {
            return Err(SceneCloudSettingsError::MinPlaneFraction);
        }
        if !(1..=100_000).contains(&self.ransac_iterations) {
            return Err(SceneCloudSettingsError::RansacIterations);
        }
        if !(1..=256).contains(&self.max_parts) {
            return Err(SceneCloudSettingsError::MaxParts);
        }
        if self.part_max_vertices < 8 {
            return Err(SceneCloudSettingsError::PartVertices);
        }
        Ok(())
    }
}

/// Why a scene cloud was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SceneCloudBuildError {
    /// No point.
    #[error("the scene cloud is empty")]
    Empty,
    /// A point is NaN or infinite (`finite` false), or it is finite but a coordinate is
    /// beyond [`MAX_COORDINATE_M`].
    #[error(
        "point {index} is {}",
        if *finite { "farther than 1e6 m from the origin" } else { "not finite" }
    )]
    BadPoint {
        /// The first bad point.
        index: usize,
        /// Whether it is finite (then it is too far).
        finite: bool,
    },
    /// Every point is the same, to [`SCENE_CLOUD_FLAT_M`].
    #[error("a scene cloud of one point only")]
    Coincident,
    /// Every point lies on one line, to [`SCENE_CLOUD_FLAT_M`].
    #[error("a scene cloud of one line only")]
    Collinear,
    /// Every point lies on one plane, to [`SCENE_CLOUD_FLAT_M`]: it spans no volume.
    #[error("a scene cloud of one plane only")]
    Coplanar,
    /// The cloud spans more than about a million voxels along an axis.
    #[error("the scene cloud spans more than 2^20 voxels along an axis")]
    TooLarge,
    /// The settings are out of range.
    #[error("bad scene cloud settings: {0}")]
    Settings(#[from] SceneCloudSettingsError),
    /// A part's hull could not be built.
    #[error("a part's hull failed: {0}")]
    Part(#[from] HullBuildError),
}

/// A segmented scene cloud: its convex parts and what was found.
#[derive(Debug, Clone)]
pub struct SceneCloud {
    /// The parts (cloud frame); the support plane's slab first if there is one.
    pub parts: Vec<ConvexHull>,
    /// The support plane, if one was found: unit normal and height along it (cloud frame,
    /// `normal . p = height` on the plane).
    pub plane: Option<(DVec3, f64)>,
    /// Thickness of the slab (m): the spread of the plane's points along its normal, at
    /// least a voxel; 0 without a plane.
    pub slab_thickness_m: f64,
    /// Occupied voxels.
    pub voxels: usize,
    /// Clusters found before merging down to `max_parts`.
    pub clusters: usize,
    /// Points given.
    pub input_points: usize,
    /// Wall time of the whole segmentation (s).
    pub build_time_s: f64,
}

/// Builds scene clouds; holds the grid and scratch buffers between builds (a camera sends
/// one cloud after another), so that a build after the first rarely allocates beyond its
/// result.
#[derive(Debug, Clone, Default)]
pub struct SceneCloudBuilder {
    grid: VoxelGrid,
    sample: Vec<DVec3>,
    label: Vec<u32>,
    queue: Vec<u32>,
    members: Vec<u32>,
    vertices: Vec<DVec3>,
    dop: Option<(usize, KDop)>,
}

const UNSET: u32 = u32::MAX;
const SLAB: u32 = u32::MAX - 1;

/// A cluster of voxels on its way to a part.
#[derive(Debug, Clone)]
struct Cluster {
    lo: DVec3,
    hi: DVec3,
    heights: Vec<f64>,
}

impl SceneCloudBuilder {
    /// A builder with empty buffers.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Segments `points` (cloud frame, m) into convex parts. Allocates and takes
    /// milliseconds: call it off the real-time path.
    ///
    /// # Errors
    /// [`SceneCloudBuildError`] for bad settings, an empty cloud, a point that is not
    /// finite or too far, a cloud of one plane (or line, or point) only, or one too wide for
    /// the grid.
    pub fn build<P: Copy + Into<DVec3>>(
        &mut self,
        points: &[P],
        settings: &SceneCloudSettings,
    ) -> Result<SceneCloud, SceneCloudBuildError> {
        let started = Instant::now();
        settings.validate()?;
        if points.is_empty() {
            return Err(SceneCloudBuildError::Empty);
        }
        self.take_sample(points)?;
        let mut rng = SplitMix(settings.seed);
        let search = find_support_plane(
            &self.sample,
            settings.plane_tolerance_m,
            settings.ransac_iterations,
            settings.min_plane_fraction,
            &mut rng,
        );
        let (rotation, plane) = match search {
            PlaneSearch::Found(p) => (p.rotation, Some(p.height_m)),
            PlaneSearch::None => (DMat3::IDENTITY, None),
            PlaneSearch::Degenerate => {
                spans_volume(points)?;
                (DMat3::IDENTITY, None)
            }
        };
        let voxel = settings.voxel_m;
        let origin = rotation * self.sample[0];
        if self.grid.rebuild(points, rotation, origin, voxel).is_err() {
            // A point the grid could not take: a bad one (the first is named), or too far.
            for (index, p) in points.iter().enumerate() {
                point_check(index, (*p).into())?;
            }
            return Err(SceneCloudBuildError::TooLarge);
        }
        let (lo, hi) = self.bounds(|_| true);
        let scale = lo.abs().max(hi.abs()).max_element();
        if plane.is_some() && hi.z - lo.z <= SCENE_CLOUD_FLAT_M + 1e-15 * scale {
            return Err(SceneCloudBuildError::Coplanar);
        }
        let dop = match self.dop.take() {
            Some((budget, dop)) if budget == settings.part_max_vertices => dop,
            _ => KDop::for_budget(settings.part_max_vertices),
        };
        let result = self.segment(settings, &dop, plane, started, points.len());
        self.dop = Some((settings.part_max_vertices, dop));
        result
    }

    /// Takes the strided sample the plane is searched in, each of its points checked (the
    /// grid checks the others).
    fn take_sample<P: Copy + Into<DVec3>>(
        &mut self,
        points: &[P],
    ) -> Result<(), SceneCloudBuildError> {
        let stride = points.len().div_ceil(PLANE_SAMPLE).max(1);
        self.sample.clear();
        for index in (0..points.len()).step_by(stride) {
            let p: DVec3 = points[index].into();
            point_check(index, p)?;
            self.sample.push(p);
        }
        Ok(())
    }

    /// Bounds (grid frame) of the voxels that `keep` selects by index.
    fn bounds(&self, keep: impl Fn(usize) -> bool) -> (DVec3, DVec3) {
        self.grid
            .voxels
            .iter()
            .enumerate()
            .filter(|(i, _)| keep(*i))
            .fold(
                (DVec3::INFINITY, DVec3::NEG_INFINITY),
                |(lo, hi), (_, v)| (lo.min(v.lo), hi.max(v.hi)),
            )
    }

    fn segment(
        &mut self,
        settings: &SceneCloudSettings,
        dop: &KDop,
        plane: Option<f64>,
        started: Instant,
        input_points: usize,
    ) -> Result<SceneCloud, SceneCloudBuildError> {
        let voxel = settings.voxel_m;
        let k = dop.dirs().len();
        self.label.clear();
        self.label.resize(self.grid.voxels.len(), UNSET);
        // The slab: voxels whose points all lie within the tolerance of the plane.
        let mut slab: Option<Cluster> = None;
        if let Some(h) = plane {
            let t = settings.plane_tolerance_m;
            for (label, v) in self.label.iter_mut().zip(&self.grid.voxels) {
                if v.lo.z >= h - t && v.hi.z <= h + t {
                    *label = SLAB;
                }
            }
            let (lo, hi) = self.bounds(|i| self.label[i] == SLAB);
            if lo.x <= hi.x {
                let (lo, hi) = thickened(lo, hi, voxel);
                let mut heights = vec![f64::NEG_INFINITY; k];
                for (label, v) in self.label.iter().zip(&self.grid.voxels) {
                    if *label == SLAB {
                        // The slab is a prism: each voxel spans the slab's whole thickness.
                        dop.add_box(v.lo.with_z(lo.z), v.hi.with_z(hi.z), &mut heights);
                    }
                }
                slab = Some(Cluster { lo, hi, heights });
            }
        }
        let mut clusters = self.cluster(settings, dop);
        let found = clusters.len();
        let room = settings.max_parts - usize::from(slab.is_some());
        if clusters.len() > room.max(1) {
            clusters = merge_nearest(clusters, room.max(1));
        }
        let inv = self.grid.rotation.transpose();
        let mut parts = Vec::with_capacity(clusters.len() + 1);
        let slab_thickness_m = slab.as_ref().map_or(0.0, |s| s.hi.z - s.lo.z);
        for c in slab.iter().chain(&clusters) {
            let scale = c.lo.abs().max(c.hi.abs()).max_element();
            // A rounding hair outward, so no point is outside by round-off.
            let grow = 1e-6 + 1e-12 * scale;
            let heights: Vec<f64> = c.heights.iter().map(|h| h + grow).collect();
            dop.vertices(&heights, 1e-7 + 1e-13 * scale, &mut self.vertices);
            for v in &mut self.vertices {
                *v = inv * *v;
            }
            parts.push(ConvexHull::of_polytope(&self.vertices)?);
        }
        let normal = inv * DVec3::Z;
        Ok(SceneCloud {
            parts,
            plane: plane.filter(|_| slab.is_some()).map(|h| (normal, h)),
            slab_thickness_m,
            voxels: self.grid.voxels.len(),
            clusters: found,
            input_points,
            build_time_s: started.elapsed().as_secs_f64(),
        })
    }

    /// Clusters the voxels not in the slab (breadth first over the cell neighbourhood).
    fn cluster(&mut self, settings: &SceneCloudSettings, dop: &KDop) -> Vec<Cluster> {
        let voxel = settings.voxel_m;
        let r = ((settings.cluster_tolerance_m / voxel) * (1.0 - 1e-12))
            .ceil()
            .clamp(1.0, MAX_CLUSTER_CELLS) as i64;
        let mut offsets = Vec::with_capacity(((2 * r + 1).pow(3)) as usize);
        for di in -r..=r {
            for dj in -r..=r {
                for dk in -r..=r {
                    if (di, dj, dk) != (0, 0, 0) {
                        offsets.push(key_offset(di, dj, dk));
                    }
                }
            }
        }
        let mut clusters = Vec::new();
        for seed in 0..self.grid.voxels.len() {
            if self.label[seed] != UNSET {
                continue;
            }
            let id = clusters.len() as u32;
            self.label[seed] = id;
            self.queue.clear();
            self.queue.push(seed as u32);
            self.members.clear();
            while let Some(v) = self.queue.pop() {
                self.members.push(v);
                let key = self.grid.voxels[v as usize].key;
                for off in &offsets {
                    if let Some(n) = self.grid.find(key.wrapping_add(*off))
                        && self.label[n as usize] == UNSET
                    {
                        self.label[n as usize] = id;
                        self.queue.push(n);
                    }
                }
            }
            let (lo, hi) =
                self.members
                    .iter()
                    .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &m| {
                        let v = &self.grid.voxels[m as usize];
                        (lo.min(v.lo), hi.max(v.hi))
                    });
            let (tlo, thi) = thickened(lo, hi, voxel);
            // Along an axis where the cluster is thinner than a voxel, every voxel spans the
            // thickened extent (the part gets volume without leaning).
            let thin = (hi - lo).cmplt(DVec3::splat(voxel));
            let mut heights = vec![f64::NEG_INFINITY; dop.dirs().len()];
            for &m in &self.members {
                let v = &self.grid.voxels[m as usize];
                dop.add_box(
                    DVec3::select(thin, tlo, v.lo),
                    DVec3::select(thin, thi, v.hi),
                    &mut heights,
                );
            }
            clusters.push(Cluster {
                lo: tlo,
                hi: thi,
                heights,
            });
        }
        clusters
    }
}

/// A point that is not finite, or beyond [`MAX_COORDINATE_M`], refused by its index.
fn point_check(index: usize, p: DVec3) -> Result<(), SceneCloudBuildError> {
    let finite = p.is_finite();
    if finite && p.abs().max_element() <= MAX_COORDINATE_M {
        Ok(())
    } else {
        Err(SceneCloudBuildError::BadPoint { index, finite })
    }
}

/// `[lo, hi]` widened about its middle to at least `min_m` along every axis.
fn thickened(lo: DVec3, hi: DVec3, min_m: f64) -> (DVec3, DVec3) {
    let mid = (lo + hi) * 0.5;
    let half = ((hi - lo) * 0.5).max(DVec3::splat(min_m * 0.5));
    ((mid - half).min(lo), (mid + half).max(hi))
}

/// Merges clusters, the pair with the smallest gap between their boxes first, until `most`
/// remain (single linkage). A merged part is the k-DOP of both: the larger height per
/// direction.
fn merge_nearest(clusters: Vec<Cluster>, most: usize) -> Vec<Cluster> {
    let n = clusters.len();
    let gap = |a: &Cluster, b: &Cluster| {
        (a.lo - b.hi)
            .max(b.lo - a.hi)
            .max(DVec3::ZERO)
            .length_squared()
    };
    let mut pairs: Vec<(f64, u32, u32)> = Vec::with_capacity(n * (n - 1) / 2);
    for i in 0..n {
        for j in i + 1..n {
            pairs.push((gap(&clusters[i], &clusters[j]), i as u32, j as u32));
        }
    }
    pairs.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut groups = n;
    for (_, i, j) in pairs {
        if groups <= most {
            break;
        }
        let (a, b) = (root(&mut parent, i as usize), root(&mut parent, j as usize));
        if a != b {
            parent[b] = a;
            groups -= 1;
        }
    }
    let mut merged: Vec<Option<Cluster>> = vec![None; n];
    for (i, c) in clusters.into_iter().enumerate() {
        let r = root(&mut parent, i);
        match &mut merged[r] {
            Some(m) => {
                m.lo = m.lo.min(c.lo);
                m.hi = m.hi.max(c.hi);
                for (h, o) in m.heights.iter_mut().zip(&c.heights) {
                    *h = h.max(*o);
                }
            }
            slot @ None => *slot = Some(c),
        }
    }
    merged.into_iter().flatten().collect()
}

/// Refuses a cloud that spans no volume, checked exactly over all points: the line through
/// two far-apart points, the plane through the point farthest off it.
fn spans_volume<P: Copy + Into<DVec3>>(points: &[P]) -> Result<(), SceneCloudBuildError> {
    let at = |i: usize| -> DVec3 { points[i].into() };
    let farthest = |from: DVec3| {
        (0..points.len()).map(at).fold(from, |best, p| {
            if p.distance_squared(from) > best.distance_squared(from) {
                p
            } else {
                best
            }
        })
    };
    let a = farthest(at(0));
    let b = farthest(a);
    let length = a.distance(b);
    let scale = a.abs().max(b.abs()).max_element();
    let tol = SCENE_CLOUD_FLAT_M + 1e-15 * scale;
    if length <= tol {
        return Err(SceneCloudBuildError::Coincident);
    }
    let axis = (b - a) / length;
    let off_line = |p: DVec3| (p - a - axis * (p - a).dot(axis)).length();
    let c = (0..points.len()).map(at).fold(a, |best, p| {
        if off_line(p) > off_line(best) {
            p
        } else {
            best
        }
    });
    if off_line(c) <= tol {
        return Err(SceneCloudBuildError::Collinear);
    }
    let normal = axis.cross(c - a).normalize();
    if (0..points.len()).all(|i| (at(i) - a).dot(normal).abs() <= tol) {
        return Err(SceneCloudBuildError::Coplanar);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A table top (z = 0, 1.2 x 0.8 m) with two boxes and a ball on it, sampled from above
    /// with `noise_m` of uniform noise, seen in the frame `to_cloud` maps the table into.
    struct Table {
        points: Vec<DVec3>,
        /// Objects as (centre, half extents) boxes, table frame; the ball as its box.
        objects: Vec<(DVec3, DVec3)>,
    }

    fn table(noise_m: f64, to_cloud: impl Fn(DVec3) -> DVec3) -> Table {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut points = Vec::new();
        let objects = vec![
            (DVec3::new(-0.3, 0.1, 0.05), DVec3::new(0.05, 0.04, 0.05)),
            (DVec3::new(0.2, -0.15, 0.1), DVec3::new(0.03, 0.06, 0.1)),
            (DVec3::new(0.3, 0.2, 0.04), DVec3::splat(0.04)),
        ];
        let noise = |rng: &mut ChaCha8Rng| {
            DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ) * noise_m
        };
        for _ in 0..20_000 {
            let p = DVec3::new(
                rng.random_range(-0.6..0.6),
                rng.random_range(-0.4..0.4),
                0.0,
            );
            if objects
                .iter()
                .all(|(c, h)| ((p - *c).abs() - *h).max_element() > 0.0)
            {
                points.push(p + noise(&mut rng));
            }
        }
        for (i, (c, h)) in objects.iter().enumerate() {
            for _ in 0..3000 {
                let p = if i == 2 {
                    // The ball: its upper surface.
                    let d = DVec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(0.0..1.0),
                    )
                    .normalize();
                    *c + d * h.x
                } else {
                    // The boxes: top and two sides facing the camera.
                    let u = DVec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    );
                    let face = rng.random_range(0..3);
                    let mut q = u;
                    q[if face == 0 { 2 } else { face - 1 }] = if face == 2 { -1.0 } else { 1.0 };
                    *c + q * *h
                };
                points.push(p + noise(&mut rng));
            }
        }
        let points = points.into_iter().map(to_cloud).collect();
        Table { points, objects }
    }

    fn inside_some_part(cloud: &SceneCloud, p: DVec3) -> bool {
        cloud.parts.iter().any(|h| h.distance_to_point(p) <= 0.0)
    }

    #[test]
    fn every_point_is_inside_a_part_and_the_space_above_the_table_mostly_free() {
        // The table tilted and moved, as a camera frame would see it.
        let rot = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.4, -0.3, 1.1);
        let shift = DVec3::new(0.2, -0.5, 1.3);
        let to_cloud = |p: DVec3| rot * p + shift;
        let scene = table(0.002, to_cloud);
        let mut builder = SceneCloudBuilder::new();
        let cloud = builder
            .build(&scene.points, &SceneCloudSettings::default())
            .expect("a table with objects segments");
        let outside = scene
            .points
            .iter()
            .filter(|p| !inside_some_part(&cloud, **p))
            .count();
        assert_eq!(outside, 0, "points outside every part");
        // The slab and one part per object (they stand apart).
        assert_eq!(cloud.parts.len(), 4, "{cloud:?}");
        let (normal, _) = cloud.plane.expect("the table is found");
        assert!(normal.dot(rot * DVec3::Z).abs() > 0.999, "{normal}");
        assert!(
            (0.01..0.02).contains(&cloud.slab_thickness_m),
            "{}",
            cloud.slab_thickness_m
        );
        // Free points 2 cm or more from every object and the table top, up to 25 cm above
        // it, on a grid: few are covered.
        let (mut free, mut covered) = (0, 0);
        for i in 0..60 {
            for j in 0..40 {
                for k in 0..25 {
                    let p = DVec3::new(
                        -0.59 + f64::from(i) * 0.02,
                        -0.39 + f64::from(j) * 0.02,
                        0.005 + f64::from(k) * 0.01,
                    );
                    let clear = p.z >= 0.02
                        && scene
                            .objects
                            .iter()
                            .all(|(c, h)| ((p - *c).abs() - *h).max(DVec3::ZERO).length() >= 0.02);
                    if clear {
                        free += 1;
                        covered += usize::from(inside_some_part(&cloud, to_cloud(p)));
                    }
                }
            }
        }
        let share = covered as f64 / f64::from(free);
        assert!(share < 0.01, "{covered} of {free} free points covered");
        // The same cloud and seed give the same parts.
        let again = builder
            .build(&scene.points, &SceneCloudSettings::default())
            .expect("builds again");
        let verts = |c: &SceneCloud| -> Vec<Vec<DVec3>> {
            c.parts.iter().map(|p| p.vertices().to_vec()).collect()
        };
        assert_eq!(verts(&cloud), verts(&again));
    }

    #[test]
    fn without_noise_flat_clusters_still_get_volume_and_hold_their_points() {
        let scene = table(0.0, |p| p);
        let cloud = SceneCloudBuilder::new()
            .build(&scene.points, &SceneCloudSettings::default())
            .expect("an exact table segments");
        assert!(scene.points.iter().all(|p| inside_some_part(&cloud, *p)));
        assert!(
            (cloud.slab_thickness_m - 0.01).abs() < 1e-9,
            "{}",
            cloud.slab_thickness_m
        );
    }

    #[test]
    fn beyond_max_parts_the_nearest_clusters_merge_and_still_hold_every_point() {
        // Six balls apart from each other; a plane through their equators holds a fifth of
        // the points, less than the plane share asked for here.
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let centres: Vec<DVec3> = (0..6)
            .map(|i| DVec3::new(f64::from(i) * 0.3, f64::from(i % 2) * 0.05, 0.0))
            .collect();
        let points: Vec<DVec3> = (0..18_000)
            .map(|i| {
                let d = DVec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
                .normalize_or(DVec3::X);
                centres[i % 6] + d * 0.05
            })
            .collect();
        let settings = SceneCloudSettings {
            max_parts: 3,
            min_plane_fraction: 0.5,
            ..SceneCloudSettings::default()
        };
        let cloud = SceneCloudBuilder::new()
            .build(&points, &settings)
            .expect("balls segment");
        assert_eq!(cloud.clusters, 6);
        assert_eq!(cloud.parts.len(), 3);
        assert!(cloud.plane.is_none());
        assert!(points.iter().all(|p| inside_some_part(&cloud, *p)));
    }

    #[test]
    fn bad_clouds_and_settings_are_refused_by_name() {
        let mut b = SceneCloudBuilder::new();
        let s = SceneCloudSettings::default();
        let none: [DVec3; 0] = [];
        assert_eq!(b.build(&none, &s).unwrap_err(), SceneCloudBuildError::Empty);
        let scene = table(0.002, |p| p);
        let mut bad = scene.points.clone();
        bad[777].y = f64::NAN;
        assert_eq!(
            b.build(&bad, &s).unwrap_err(),
            SceneCloudBuildError::BadPoint {
                index: 777,
                finite: false
            }
        );
        bad[777] = DVec3::new(0.0, 2.0e6, 0.0);
        assert_eq!(
            b.build(&bad, &s).unwrap_err(),
            SceneCloudBuildError::BadPoint {
                index: 777,
                finite: true
            }
        );
        // One plane only: flat in the table frame, and tilted.
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let flat: Vec<DVec3> = (0..5000)
            .map(|_| {
                DVec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    0.3,
                )
            })
            .collect();
        let err = b.build(&flat, &s).unwrap_err();
        assert_eq!(err, SceneCloudBuildError::Coplanar);
        assert_eq!(err.to_string(), "a scene cloud of one plane only");
        let tilt = glam::DQuat::from_rotation_x(0.7);
        let tilted: Vec<DVec3> = flat.iter().map(|p| tilt * *p).collect();
        assert_eq!(
            b.build(&tilted, &s).unwrap_err(),
            SceneCloudBuildError::Coplanar
        );
        let line: Vec<DVec3> = (0..500)
            .map(|i| DVec3::splat(f64::from(i) * 0.01))
            .collect();
        assert_eq!(
            b.build(&line, &s).unwrap_err(),
            SceneCloudBuildError::Collinear
        );
        let point = [DVec3::ONE; 10];
        assert_eq!(
            b.build(&point, &s).unwrap_err(),
            SceneCloudBuildError::Coincident
        );
        let far = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(5.0e4, 0.0, 1.0)];
        assert_eq!(
            b.build(
                &far,
                &SceneCloudSettings {
                    voxel_m: 1e-3,
                    cluster_tolerance_m: 1e-3,
                    ..s
                }
            )
            .unwrap_err(),
            SceneCloudBuildError::TooLarge
        );
        // Settings, each by name.
        let cases = [
            (
                SceneCloudSettings { voxel_m: 0.0, ..s },
                SceneCloudSettingsError::VoxelSize,
            ),
            (
                SceneCloudSettings {
                    voxel_m: f64::NAN,
                    ..s
                },
                SceneCloudSettingsError::VoxelSize,
            ),
            (
                SceneCloudSettings {
                    cluster_tolerance_m: 0.05,
                    ..s
                },
                SceneCloudSettingsError::ClusterTolerance,
            ),
            (
                SceneCloudSettings {
                    plane_tolerance_m: -1.0,
                    ..s
                },
                SceneCloudSettingsError::PlaneTolerance,
            ),
            (
                SceneCloudSettings {
                    min_plane_fraction: 1.5,
                    ..s
                },
                SceneCloudSettingsError::MinPlaneFraction,
            ),
            (
                SceneCloudSettings {
                    ransac_iterations: 0,
                    ..s
                },
                SceneCloudSettingsError::RansacIterations,
            ),
            (
                SceneCloudSettings { max_parts: 0, ..s },
                SceneCloudSettingsError::MaxParts,
            ),
            (
                SceneCloudSettings {
                    part_max_vertices: 4,
                    ..s
                },
                SceneCloudSettingsError::PartVertices,
            ),
        ];
        for (bad, want) in cases {
            assert_eq!(bad.validate(), Err(want));
            assert_eq!(
                b.build(&scene.points, &bad).unwrap_err(),
                SceneCloudBuildError::Settings(want)
            );
        }
        // The builder still works after every refusal.
        assert!(b.build(&scene.points, &s).is_ok());
    }
}
