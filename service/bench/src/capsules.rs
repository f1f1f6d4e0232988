//! `cik-bench capsules`: how tight the fitted link capsules are: per link, the capsules'
//! volume against the convex hull volume of its mesh vertices, and the worst vertex excess.

use std::path::PathBuf;

use cik_engine::glam::DVec3;
use cik_engine::{LinkCapsule, LinkGeometry, Robot, capsule_volume_m3, closest_on_segment};
use serde_json::json;

/// Arguments of `cik-bench capsules`.
#[derive(Debug, clap::Args)]
pub struct CapsulesArgs {
    /// A bare URDF file (its meshes resolved like the service does).
    #[arg(long)]
    urdf: PathBuf,
    /// Base link of the chain (default: the URDF's root).
    #[arg(long)]
    base: Option<String>,
    /// Tip link of the chain (default: its only leaf).
    #[arg(long)]
    tip: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// One link's figures.
struct LinkRow {
    name: String,
    capsules: usize,
    source: &'static str,
    capsule_m3: f64,
    hull_m3: f64,
    worst_outside_m: f64,
}

pub fn run(args: &CapsulesArgs) -> anyhow::Result<()> {
    let robot = Robot::from_urdf(&args.urdf, args.base.as_deref(), args.tip.as_deref())?;
    let config = &robot.config;
    let capsules = robot.link_capsules();
    let mut rows = Vec::new();
    for (id, link) in robot.model.links().iter().enumerate() {
        let vertices: Vec<DVec3> = link
            .collision
            .iter()
            .filter_map(|c| match &c.geometry {
                LinkGeometry::Mesh { vertices_m, .. } => Some(vertices_m.iter().copied()),
                _ => None,
            })
            .flatten()
            .collect();
        if vertices.is_empty() {
            continue;
        }
        let mine: Vec<&LinkCapsule> = capsules.iter().filter(|c| c.link == id).collect();
        let worst_outside_m = vertices
            .iter()
            .map(|v| {
                mine.iter()
                    .map(|c| closest_on_segment(c.a, c.b, *v).1.distance(*v) - c.radius_m)
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(f64::NEG_INFINITY, f64::max);
        rows.push(LinkRow {
            name: link.name.clone(),
            capsules: mine.len(),
            source: mine.first().map_or("none", |c| c.source.name()),
            capsule_m3: mine
                .iter()
                .map(|c| capsule_volume_m3(c.a.distance(c.b), c.radius_m))
                .sum(),
            hull_m3: hull_volume_m3(&vertices),
            worst_outside_m,
        });
    }
    if args.json {
        let links: Vec<_> = rows
            .iter()
            .map(|r| {
                json!({
                    "link": r.name,
                    "capsules": r.capsules,
                    "source": r.source,
                    "capsule_volume_m3": r.capsule_m3,
                    "hull_volume_m3": r.hull_m3,
                    "ratio": r.capsule_m3 / r.hull_m3,
                    "max_vertex_outside_m": r.worst_outside_m,
                })
            })
            .collect();
        let out = json!({ "urdf": args.urdf, "robot": config.name, "links": links });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "{:<20} {:>3} {:<9} {:>12} {:>12} {:>7} {:>14}",
        "link", "n", "source", "capsule dm3", "hull dm3", "ratio", "max out (m)"
    );
    for r in &rows {
        println!(
            "{:<20} {:>3} {:<9} {:>12.3} {:>12.3} {:>7.2} {:>14.2e}",
            r.name,
            r.capsules,
            r.source,
            r.capsule_m3 * 1e3,
            r.hull_m3 * 1e3,
            r.capsule_m3 / r.hull_m3,
            r.worst_outside_m
        );
    }
    Ok(())
}

/// Volume of the convex hull of `points` (parry3d-f64's hull, summed over the tetrahedra of
/// its faces and an inner point); zero when no hull can be built (flat or tiny sets).
fn hull_volume_m3(points: &[DVec3]) -> f64 {
    let Ok((vertices, triangles)) = parry3d_f64::transformation::try_convex_hull(points) else {
        return 0.0;
    };
    if vertices.is_empty() {
        return 0.0;
    }
    let inner = vertices.iter().copied().sum::<DVec3>() / vertices.len() as f64;
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize] - inner);
            a.dot(b.cross(c)).abs() / 6.0
        })
        .sum()
}
