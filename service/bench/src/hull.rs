//! `cik-bench hull`: time to build and simplify the convex hull of a point cloud.

use std::path::PathBuf;

use cik_engine::{ConvexHull, HullSettings};
use serde_json::json;

use crate::cloud::read_cloud;
use crate::stats::{Summary, cpu_model};

/// Arguments of `cik-bench hull`.
#[derive(Debug, clap::Args)]
pub struct HullArgs {
    /// Point cloud file (one x,y,z per line).
    #[arg(long)]
    cloud: PathBuf,
    /// Scale applied to the points.
    #[arg(long, default_value_t = 2.0)]
    scale: f64,
    /// Vertex budget of the simplified hull.
    #[arg(long, default_value_t = 64)]
    max_vertices: usize,
    /// Builds to time.
    #[arg(long, default_value_t = 20)]
    repeats: usize,
    /// Print JSON (the only format).
    #[arg(long)]
    json: bool,
}

pub fn run(args: &HullArgs) -> anyhow::Result<()> {
    let points = read_cloud(&args.cloud, args.scale)?;
    let settings = HullSettings {
        max_vertices: args.max_vertices,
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
        "cloud": args.cloud.display().to_string(),
        "points": points.len(),
        "exact_hull_vertices": hull.exact_vertices,
        "simplified_vertices": hull.vertices().len(),
        "is_exact": hull.is_exact,
        "build_ms": Summary::of(&mut times_ms),
        "plain_parry_hull_ms": plain_ms,
        "overshoot_m": overshoot_m,
        "max_point_distance_m": worst_inside_m,
        "cpu": cpu_model(),
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
