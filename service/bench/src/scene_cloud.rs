//! `cik-bench scene-cloud`: segmentation of synthetic depth-camera clouds (a table with
//! boxes, cylinders and balls on it, seen from a camera above its front edge, with depth
//! noise): build time, parts, every point inside a part, and free space wrongly covered.

use cik_engine::glam::{DQuat, DVec3};
use cik_engine::{SceneCloud, SceneCloudBuilder, SceneCloudSettings};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;

use crate::stats::{Summary, cpu_model};
use cik_rt::thread_cpu_ns;

/// Arguments of `cik-bench scene-cloud`.
#[derive(Debug, clap::Args)]
pub struct SceneCloudArgs {
    /// Clouds to generate and segment (each a new scene).
    #[arg(long, default_value_t = 50)]
    clouds: usize,
    /// Points per cloud.
    #[arg(long, default_value_t = 300_000)]
    points: usize,
    /// Fewest objects on the table.
    #[arg(long, default_value_t = 5)]
    min_objects: usize,
    /// Most objects on the table.
    #[arg(long, default_value_t = 10)]
    max_objects: usize,
    /// Depth noise of the camera, one standard deviation along each ray (mm).
    #[arg(long, default_value_t = 1.5)]
    noise_mm: f64,
    /// Seed of the scenes.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Voxel edge (m).
    #[arg(long, default_value_t = SceneCloudSettings::default().voxel_m)]
    voxel_m: f64,
    /// Cluster tolerance (m).
    #[arg(long, default_value_t = SceneCloudSettings::default().cluster_tolerance_m)]
    cluster_tolerance_m: f64,
    /// Support-plane tolerance (m).
    #[arg(long, default_value_t = SceneCloudSettings::default().plane_tolerance_m)]
    plane_tolerance_m: f64,
    /// Builds of each cloud, each timed (the builder is kept, as the service's worker keeps
    /// it between a camera's clouds).
    #[arg(long, default_value_t = 1)]
    repeats: usize,
    /// Spacing of the grid of free points above the table (m).
    #[arg(long, default_value_t = 0.01)]
    grid_m: f64,
    /// Print JSON (the only format).
    #[arg(long)]
    json: bool,
}

/// The table top: 1.2 x 0.8 m, 4 cm thick, its top surface at z = 0 (table frame).
const TABLE_HALF_M: DVec3 = DVec3::new(0.6, 0.4, 0.02);

/// Height of the free space checked above the table (m).
const FREE_HEIGHT_M: f64 = 0.3;

/// A shape of the synthetic scene, table frame.
#[derive(Debug, Clone, Copy)]
enum Shape {
    /// Centre, half extents, yaw about z.
    Box(DVec3, DVec3, f64),
    /// Upright: centre, radius, half height.
    Cylinder(DVec3, f64, f64),
    /// Centre, radius.
    Ball(DVec3, f64),
}

impl Shape {
    /// Signed distance from `p` (negative inside).
    fn distance(&self, p: DVec3) -> f64 {
        match *self {
            Self::Box(c, h, yaw) => {
                let q = (DQuat::from_rotation_z(-yaw) * (p - c)).abs() - h;
                q.max(DVec3::ZERO).length() + q.max_element().min(0.0)
            }
            Self::Cylinder(c, r, hh) => {
                let d = p - c;
                let q = (d.truncate().length() - r, d.z.abs() - hh);
                let out = q.0.max(0.0).hypot(q.1.max(0.0));
                out + q.0.max(q.1).min(0.0)
            }
            Self::Ball(c, r) => p.distance(c) - r,
        }
    }

    /// Ray parameter of the first hit of `o + t d` (|d| = 1), by sphere tracing the exact
    /// distance (to 1e-7 m).
    fn hit(&self, o: DVec3, d: DVec3, t_max: f64) -> Option<f64> {
        let mut t = 0.0;
        for _ in 0..256 {
            let s = self.distance(o + d * t);
            if s < 1e-7 {
                return Some(t);
            }
            t += s;
            if t > t_max {
                return None;
            }
        }
        None
    }

    /// Radius of its footprint on the table (m).
    fn footprint_m(&self) -> f64 {
        match *self {
            Self::Box(_, h, _) => h.truncate().length(),
            Self::Cylinder(_, r, _) | Self::Ball(_, r) => r,
        }
    }
}

/// One synthetic scene: its shapes (the table first) and the camera's cloud.
struct Scene {
    shapes: Vec<Shape>,
    points: Vec<[f64; 3]>,
}

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random_range(f64::EPSILON..1.0);
    let v: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

fn scene(rng: &mut ChaCha8Rng, args: &SceneCloudArgs) -> Scene {
    let mut shapes = vec![Shape::Box(
        DVec3::new(0.0, 0.0, -TABLE_HALF_M.z),
        TABLE_HALF_M,
        0.0,
    )];
    let want = rng.random_range(args.min_objects..=args.max_objects.max(args.min_objects));
    let mut tries = 0;
    while shapes.len() < want + 1 && tries < 10_000 {
        tries += 1;
        let at = DVec3::new(
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.3..0.3),
            0.0,
        );
        let shape = match rng.random_range(0..3) {
            0 => {
                let h = DVec3::new(
                    rng.random_range(0.02..0.06),
                    rng.random_range(0.02..0.06),
                    rng.random_range(0.02..0.1),
                );
                Shape::Box(
                    at.with_z(h.z),
                    h,
                    rng.random_range(0.0..std::f64::consts::PI),
                )
            }
            1 => {
                let (r, hh) = (rng.random_range(0.02..0.05), rng.random_range(0.03..0.1));
                Shape::Cylinder(at.with_z(hh), r, hh)
            }
            _ => {
                let r = rng.random_range(0.02..0.05);
                Shape::Ball(at.with_z(r), r)
            }
        };
        // Objects stand apart (5 cm between footprints), so each is a part of its own.
        let apart = shapes[1..].iter().all(|s| {
            let c = match *s {
                Shape::Box(c, ..) | Shape::Cylinder(c, ..) | Shape::Ball(c, _) => c,
            };
            c.truncate().distance(at.truncate()) > s.footprint_m() + shape.footprint_m() + 0.05
        });
        if apart {
            shapes.push(shape);
        }
    }
    // The camera: above the table's front edge, looking at its middle; a row-major image
    // (as a depth camera streams it) of the rays that hit something.
    let eye = DVec3::new(0.0, -0.55, 0.75);
    let forward = (DVec3::new(0.0, 0.05, 0.0) - eye).normalize();
    let right = forward.cross(DVec3::Z).normalize();
    let up = right.cross(forward);
    let (tan_h, tan_v) = ((29.0f64).to_radians().tan(), (22.0f64).to_radians().tan());
    let noise_m = args.noise_mm * 1e-3;
    let cast = |u: f64, v: f64| {
        let d = (forward + right * (u * tan_h) + up * (v * tan_v)).normalize();
        shapes
            .iter()
            .filter_map(|s| s.hit(eye, d, 5.0))
            .min_by(f64::total_cmp)
            .map(|t| (d, t))
    };
    // Resolution for the asked point count, from the share of rays that hit at 4:3.
    let probe = 40;
    let hits = (0..probe * probe)
        .filter(|k| {
            let (i, j) = (k % probe, k / probe);
            let u = 2.0 * (i as f64 + 0.5) / probe as f64 - 1.0;
            let v = 1.0 - 2.0 * (j as f64 + 0.5) / probe as f64;
            cast(u, v).is_some()
        })
        .count()
        .max(1);
    let rays = args.points as f64 * (probe * probe) as f64 / hits as f64 * 1.02;
    let width = (rays * 4.0 / 3.0).sqrt().ceil() as usize;
    let height = (rays / width as f64).ceil() as usize;
    let mut points = Vec::with_capacity(args.points);
    'rows: for j in 0..height {
        for i in 0..width {
            let u = 2.0 * (i as f64 + 0.5) / width as f64 - 1.0;
            let v = 1.0 - 2.0 * (j as f64 + 0.5) / height as f64;
            if let Some((d, t)) = cast(u, v) {
                let p = eye + d * (t + noise_m * gaussian(rng));
                points.push(p.to_array());
                if points.len() == args.points {
                    break 'rows;
                }
            }
        }
    }
    Scene { shapes, points }
}

fn inside_part(cloud: &SceneCloud, p: DVec3) -> bool {
    cloud
        .parts
        .iter()
        .any(|h| h.planes().iter().all(|(n, o)| n.dot(p) <= *o))
}

pub fn run(args: &SceneCloudArgs) -> anyhow::Result<()> {
    let settings = SceneCloudSettings {
        voxel_m: args.voxel_m,
        cluster_tolerance_m: args.cluster_tolerance_m,
        plane_tolerance_m: args.plane_tolerance_m,
        ..SceneCloudSettings::default()
    };
    settings.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let mut builder = SceneCloudBuilder::new();
    let (mut build_ms, mut cpu_ms) = (vec![], vec![]);
    let (mut parts, mut objects, mut slab_mm) = (vec![], vec![], vec![]);
    let (mut points_total, mut points_outside) = (0usize, 0usize);
    let (mut free, mut free_covered, mut clear, mut clear_covered) = (0usize, 0, 0, 0);
    let mut per_cloud = Vec::new();
    for _ in 0..args.clouds.max(1) {
        let scene = scene(&mut rng, args);
        let mut timed = || {
            let cpu = thread_cpu_ns();
            let cloud = builder.build(&scene.points, &settings);
            cpu_ms.push((thread_cpu_ns() - cpu) as f64 * 1e-6);
            cloud
        };
        let mut cloud = timed()?;
        build_ms.push(cloud.build_time_s * 1e3);
        for _ in 1..args.repeats {
            cloud = timed()?;
            build_ms.push(cloud.build_time_s * 1e3);
        }
        parts.push(cloud.parts.len() as f64);
        objects.push((scene.shapes.len() - 1) as f64);
        slab_mm.push(cloud.slab_thickness_m * 1e3);
        points_total += scene.points.len();
        points_outside += scene
            .points
            .iter()
            .filter(|p| !inside_part(&cloud, DVec3::from_array(**p)))
            .count();
        // Free points: a grid over the table, up to FREE_HEIGHT_M above it, outside every
        // object (strictly, and 1 cm or more away).
        let n = |extent: f64| (extent / args.grid_m).floor() as usize;
        let (nx, ny, nz) = (
            n(2.0 * TABLE_HALF_M.x),
            n(2.0 * TABLE_HALF_M.y),
            n(FREE_HEIGHT_M),
        );
        let (mut f, mut fc, mut c, mut cc) = (0usize, 0usize, 0usize, 0usize);
        for i in 0..nx {
            for j in 0..ny {
                for k in 1..=nz {
                    let p = DVec3::new(
                        -TABLE_HALF_M.x + (i as f64 + 0.5) * args.grid_m,
                        -TABLE_HALF_M.y + (j as f64 + 0.5) * args.grid_m,
                        k as f64 * args.grid_m,
                    );
                    let gap = scene
                        .shapes
                        .iter()
                        .map(|s| s.distance(p))
                        .fold(f64::INFINITY, f64::min);
                    if gap <= 0.0 {
                        continue;
                    }
                    let covered = inside_part(&cloud, p);
                    f += 1;
                    fc += usize::from(covered);
                    if gap >= 0.01 {
                        c += 1;
                        cc += usize::from(covered);
                    }
                }
            }
        }
        free += f;
        free_covered += fc;
        clear += c;
        clear_covered += cc;
        per_cloud.push(json!({
            "objects": scene.shapes.len() - 1,
            "points": scene.points.len(),
            "voxels": cloud.voxels,
            "clusters": cloud.clusters,
            "parts": cloud.parts.len(),
            "build_ms": cloud.build_time_s * 1e3,
            "free_covered_fraction": fc as f64 / f.max(1) as f64,
        }));
    }
    let share = |a: usize, b: usize| a as f64 / b.max(1) as f64;
    let out = json!({
        "clouds": args.clouds.max(1),
        "builds_per_cloud": args.repeats.max(1),
        "points_per_cloud": args.points,
        "noise_mm": args.noise_mm,
        "settings": {
            "voxel_m": settings.voxel_m,
            "cluster_tolerance_m": settings.cluster_tolerance_m,
            "plane_tolerance_m": settings.plane_tolerance_m,
            "max_parts": settings.max_parts,
            "part_max_vertices": settings.part_max_vertices,
        },
        "build_ms": Summary::of(&mut build_ms),
        "build_thread_cpu_ms": Summary::of(&mut cpu_ms),
        "objects": Summary::of(&mut objects),
        "parts": Summary::of(&mut parts),
        "slab_thickness_mm": Summary::of(&mut slab_mm),
        "points_inside_fraction": 1.0 - share(points_outside, points_total),
        "points_outside": points_outside,
        "free_grid": {
            "spacing_m": args.grid_m,
            "height_m": FREE_HEIGHT_M,
            "free_points": free,
            "covered_fraction": share(free_covered, free),
            "clear_1cm_points": clear,
            "clear_1cm_covered_fraction": share(clear_covered, clear),
        },
        "per_cloud": per_cloud,
        "cpu": cpu_model(),
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    if points_outside > 0 {
        anyhow::bail!("{points_outside} input points lie outside every part");
    }
    Ok(())
}
