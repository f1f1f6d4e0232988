//! `SelfCollision`: keeps non-adjacent link capsules apart, with exact capsule distances.

use glam::DVec3;

use crate::scene::closest_between_segments;

use super::context::{EvalContext, ObjectiveTerm, TermBuild};

/// `sum over checked pairs of u^2`, `u = max(0, margin - dis) / margin`, where `dis` is the
/// exact distance between the two capsules at each evaluation. Zero while every pair is
/// farther than `margin_m`, 1 per pair at contact, rising further inside.
///
/// A pair that overlaps at the last rebase
/// ([`crate::Objective::rebase_self_collision`], at the start configuration) has a floor:
/// that distance, raised by each solve to the pair's distance at its output when farther
/// ([`crate::Objective::raise_self_floors`]), until it leaves the margin. It scores `u = max(0, floor - dis) / max(floor, floor_band_m)`: nothing at
/// that distance (it never pushes the arm away), and as much as a pair at contact once it is
/// at contact (a pair apart at the start) or `floor_band_m` closer (a pair that overlaps, or
/// nearly): it may only not get closer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelfCollision {
    /// Distance below which a pair starts to cost (m).
    pub margin_m: f64,
    /// How much closer than its floor a floored pair costs as much as a pair at contact (m).
    pub floor_band_m: f64,
}

impl Default for SelfCollision {
    fn default() -> Self {
        Self {
            margin_m: 0.03,
            floor_band_m: 0.003,
        }
    }
}

impl ObjectiveTerm for SelfCollision {
    fn build(_: &TermBuild<'_>) -> Self {
        Self::default()
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let mut value = 0.0;
        for (&(i, j), &floor) in ctx.self_pairs.iter().zip(ctx.self_floors_m) {
            let (ci, cj) = (&ctx.capsules[i], &ctx.capsules[j]);
            let ((a0, a1), (b0, b1)) = (ctx.capsule_world[i], ctx.capsule_world[j]);
            // Bounding spheres first: most pairs are far apart and need no segment query.
            let reach = ctx.capsule_bound_m[i] + ctx.capsule_bound_m[j] + self.margin_m;
            if (a0 + a1).distance_squared(b0 + b1) >= 4.0 * reach * reach {
                continue;
            }
            let (p, r) = closest_between_segments(a0, a1, b0, b1);
            let v = p - r;
            let len = v.length();
            // A floor only lowers the pair's threshold, so the bounding test above stays safe.
            let (zero_at, scale) = if floor < self.margin_m {
                (floor, floor.max(self.floor_band_m))
            } else {
                (self.margin_m, self.margin_m)
            };
            let dis = len - ci.radius_m - cj.radius_m;
            if dis >= zero_at || len < 1e-12 {
                continue;
            }
            let u = (zero_at - dis) / scale;
            value += u * u;
            // d dis / dq = n . (J_i(p) - J_j(r)); d value / d dis = -2 u / scale.
            let n: DVec3 = v / len;
            let s = weight * -2.0 * u / scale;
            for &dof in ctx.model.dof_path(ci.link) {
                let c = ctx.kin.jacobian_column(ctx.model, dof, p);
                grad[dof] += s * (n.x * c[0] + n.y * c[1] + n.z * c[2]);
            }
            for &dof in ctx.model.dof_path(cj.link) {
                let c = ctx.kin.jacobian_column(ctx.model, dof, r);
                grad[dof] -= s * (n.x * c[0] + n.y * c[1] + n.z * c[2]);
            }
        }
        value
    }
}
