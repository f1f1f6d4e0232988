//! Discrete oriented polytopes (k-DOPs): the intersection of supporting half-spaces in a fixed
//! set of directions (axes, then cube edges, then cube corners), their supports over boxes,
//! and their vertices.
//!
//! A k-DOP of boxes contains every box, so it contains every point the boxes hold; its
//! vertices are the points where three of its planes meet and no plane cuts them off.

use glam::{DMat3, DVec3};

/// A set of `k` directions with, for every independent triple of them, the inverse of the
/// matrix whose rows they are (so a vertex is one product away).
#[derive(Debug, Clone)]
pub(super) struct KDop {
    dirs: Vec<DVec3>,
    triples: Vec<([usize; 3], DMat3)>,
}

impl KDop {
    /// The richest k-DOP whose vertex count (at most `2k - 4`) fits `max_vertices` (>= 8):
    /// 26 directions (48 vertices), 18 (32), 14 (24) or the 6 axes (a box, 8).
    pub fn for_budget(max_vertices: usize) -> Self {
        let axes = [DVec3::X, DVec3::Y, DVec3::Z];
        let mut dirs: Vec<DVec3> = axes.iter().flat_map(|a| [*a, -*a]).collect();
        let edges = || {
            [(0, 1), (0, 2), (1, 2)]
                .into_iter()
                .flat_map(move |(a, b)| {
                    [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
                        .map(|(s, t)| (axes[a] * s + axes[b] * t).normalize())
                })
        };
        let corners = || {
            (0..8).map(|m| {
                let s = |bit: i32| if m & (1 << bit) == 0 { 1.0 } else { -1.0 };
                DVec3::new(s(0), s(1), s(2)).normalize()
            })
        };
        if max_vertices >= 48 {
            dirs.extend(edges());
            dirs.extend(corners());
        } else if max_vertices >= 32 {
            dirs.extend(edges());
        } else if max_vertices >= 24 {
            dirs.extend(corners());
        }
        let n = dirs.len();
        let mut triples = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                for k in j + 1..n {
                    let m = DMat3::from_cols(dirs[i], dirs[j], dirs[k]).transpose();
                    if m.determinant().abs() > 1e-6 {
                        triples.push(([i, j, k], m.inverse()));
                    }
                }
            }
        }
        Self { dirs, triples }
    }

    /// The directions (unit vectors).
    pub fn dirs(&self) -> &[DVec3] {
        &self.dirs
    }

    /// Raises `heights[i]` to the support of the box `[lo, hi]` in direction `i`.
    pub fn add_box(&self, lo: DVec3, hi: DVec3, heights: &mut [f64]) {
        let (c, e) = ((lo + hi) * 0.5, (hi - lo) * 0.5);
        for (h, d) in heights.iter_mut().zip(&self.dirs) {
            *h = h.max(d.dot(c) + d.abs().dot(e));
        }
    }

    /// The vertices of `{x : d_i . x <= heights[i]}`, merged within `tol_m` of each other.
    /// The polytope must be bounded and have volume (every height pair of opposite axes
    /// apart).
    pub fn vertices(&self, heights: &[f64], tol_m: f64, out: &mut Vec<DVec3>) {
        out.clear();
        for ([i, j, k], inv) in &self.triples {
            let v = *inv * DVec3::new(heights[*i], heights[*j], heights[*k]);
            let inside = self
                .dirs
                .iter()
                .zip(heights)
                .all(|(d, h)| d.dot(v) <= h + tol_m);
            if inside && !out.iter().any(|w| w.distance(v) <= tol_m) {
                out.push(v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_dop_of_a_box_has_its_eight_corners() {
        let dop = KDop::for_budget(8);
        assert_eq!(dop.dirs().len(), 6);
        let mut h = vec![f64::NEG_INFINITY; 6];
        dop.add_box(
            DVec3::new(-1.0, 0.0, 2.0),
            DVec3::new(1.0, 0.5, 3.0),
            &mut h,
        );
        let mut v = Vec::new();
        dop.vertices(&h, 1e-9, &mut v);
        assert_eq!(v.len(), 8);
        assert!(v.contains(&DVec3::new(1.0, 0.5, 3.0)));
        assert!(v.contains(&DVec3::new(-1.0, 0.0, 2.0)));
    }

    #[test]
    fn every_budget_contains_its_boxes_and_stays_within_its_vertex_count() {
        let boxes = [
            (DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.01, 0.01, 0.01)),
            (DVec3::new(0.1, 0.03, -0.02), DVec3::new(0.11, 0.04, -0.01)),
            (DVec3::new(0.05, 0.08, 0.06), DVec3::new(0.06, 0.09, 0.07)),
        ];
        for (budget, k) in [(8, 6), (24, 14), (32, 18), (48, 26), (64, 26)] {
            let dop = KDop::for_budget(budget);
            assert_eq!(dop.dirs().len(), k);
            let mut h = vec![f64::NEG_INFINITY; k];
            for (lo, hi) in boxes {
                dop.add_box(lo, hi, &mut h);
            }
            let mut v = Vec::new();
            dop.vertices(&h, 1e-9, &mut v);
            assert!(
                (8..=budget.min(48)).contains(&v.len()),
                "{budget}: {}",
                v.len()
            );
            // Every box corner satisfies every plane: the polytope holds the boxes.
            for (lo, hi) in boxes {
                for m in 0..8 {
                    let c = DVec3::new(
                        if m & 1 == 0 { lo.x } else { hi.x },
                        if m & 2 == 0 { lo.y } else { hi.y },
                        if m & 4 == 0 { lo.z } else { hi.z },
                    );
                    for (d, hd) in dop.dirs().iter().zip(&h) {
                        assert!(d.dot(c) <= hd + 1e-12);
                    }
                }
            }
        }
    }
}
