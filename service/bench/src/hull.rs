//! `cik-bench hull`: time to build and simplify the convex hull of a point cloud (a file, or a
//! synthetic can), and how far the simplified hull reaches beyond the exact one.

use std::path::PathBuf;

use cik_engine::{ConvexHull, HullSettings};
use serde_json::json;

use crate::cloud::read_cloud;
use crate::stats::{Summary, cpu_model};

/// Arguments of `cik-bench hull`.
#[derive(Debug, clap::Args)]
pub struct HullArgs {
    /// Point cloud file (one x,y,z per line).
    #[arg(long, required_unless_present = "can")]
    cloud: Option<PathBuf>,
    /// Instead of a file: a can (radius 30 mm, height 120 mm), 20,000 points on its surface.
    #[arg(long, conflicts_with = "cloud")]
    can: bool,
    /// Scale applied to the points.
    #[arg(long, default_value_t = 2.0)]
    scale: f64,
    /// Vertex budget the simplification starts from.
    #[arg(long, default_value_t = 64)]
    max_vertices: usize,
    /// Error bound, absolute part (m).
    #[arg(long, default_value_t = 0.002)]
    max_error_m: f64,
    /// Error bound, fraction of the object's smallest width.
    #[arg(long, default_value_t = 0.05)]
    max_error_fraction: f64,
    /// Builds to time.
    #[arg(long, default_value_t = 20)]
    repeats: usize,
    /// Print JSON (the only format).
    #[arg(long)]
    json: bool,
}

pub fn run(args: &HullArgs) -> anyhow::Result<()> {
    let (points, name) = match &args.cloud {
        Some(path) => (read_cloud(path, args.scale)?, path.display().to_string()),
        None => (can_cloud(), "synthetic can r 0.03 m, h 0.12 m".to_owned()),
    };
    let settings = HullSettings {
        max_vertices: args.max_vertices,
        max_error_m: args.max_error_m,
        max_error_fraction: args.max_error_fraction,
        ..HullSettings::default()
    };
    let mut times_ms = Vec::with_capacity(args.repeats);
    let mut last = None;
    for _ in 0..args.repeats.max(1) {
        let hull = ConvexHull::build(&points, &settings)?;
        times_ms.push(hull.build_time_s * 1e3);
        last = Some(hull);
    }
    let hull = last.expect("at least one build");
    let t0 = std::time::Instant::now();
    let exact = parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&points);
    let plain_ms = t0.elapsed().as_secs_f64() * 1e3;
    // How far the simplified hull reaches beyond the exact one (its looseness), and a check
    // that it contains every point.
    let overshoot_m = exact.as_ref().map(|e| {
        use parry3d_f64::query::PointQuery;
        hull.vertices()
            .iter()
            .map(|v| e.distance_to_local_point(*v, true))
            .fold(0.0, f64::max)
    });
    let worst_inside_m = points
        .iter()
        .map(|p| hull.distance_to_point(*p))
        .fold(f64::NEG_INFINITY, f64::max);
    let out = json!({
        "cloud": name,
        "points": points.len(),
        "exact_hull_vertices": hull.exact_vertices,
        "simplified_vertices": hull.vertices().len(),
        "is_exact": hull.is_exact,
        "build_ms": Summary::of(&mut times_ms),
        "plain_parry_hull_ms": plain_ms,
        "overshoot_m": overshoot_m,
        "reported_excess_m": hull.excess_m,
        "error_bound_m": hull.tolerance_m,
        "smallest_width_m": hull.size_m,
        "max_point_distance_m": worst_inside_m,
        "cpu": cpu_model(),
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

/// A can of radius 30 mm and height 120 mm: 20,000 points, 70 % on its side, the rest on its
/// two lids (a fixed seed, so every run builds the same cloud).
fn can_cloud() -> Vec<cik_engine::glam::DVec3> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let (r, h) = (0.03, 0.06);
    (0..20_000)
        .map(|_| {
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            let (z, rho) = if rng.random_bool(0.7) {
                (rng.random_range(-h..h), r)
            } else {
                let lid = if rng.random_bool(0.5) { h } else { -h };
                (lid, r * rng.random::<f64>().sqrt())
            };
            cik_engine::glam::DVec3::new(rho * a.cos(), rho * a.sin(), z)
        })
        .collect()
}
