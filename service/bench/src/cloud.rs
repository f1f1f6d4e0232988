//! Point clouds from files: one `x,y,z` (or `x y z`) per line, as the original demo data,
//! optionally after a first line holding the point count.

use std::path::Path;

use anyhow::{Context, bail};
use cik_engine::glam::DVec3;

/// Reads a point cloud and scales it by `scale`.
pub fn read_cloud(path: &Path, scale: f64) -> anyhow::Result<Vec<DVec3>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut points = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let v: Vec<f64> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|s| !s.is_empty())
            .map(str::parse)
            .collect::<Result<_, _>>()
            .with_context(|| format!("{}:{}: not numbers", path.display(), n + 1))?;
        if v.len() == 1 && points.is_empty() {
            continue; // the point-count header
        }
        if v.len() != 3 {
            bail!("{}:{}: expected x,y,z", path.display(), n + 1);
        }
        points.push(DVec3::new(v[0], v[1], v[2]) * scale);
    }
    Ok(points)
}
