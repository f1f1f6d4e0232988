//! `SelfCollision`: keeps non-adjacent link capsules apart, with exact capsule distances.

use glam::DVec3;

use crate::robot::{Kinematics, LinkId, RobotModel};
use crate::scene::{LinkCapsule, closest_between_segments};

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

/// A checked pair close enough to be scored: its closest points (`p` on the first capsule's
/// core, `r` on the second's), the unit normal from `r` to `p`, its distance, and the
/// threshold and scale it is scored with (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct NearPair {
    pub p: DVec3,
    pub r: DVec3,
    pub normal: DVec3,
    pub dis_m: f64,
    pub zero_at_m: f64,
    pub scale_m: f64,
}

impl SelfCollision {
    /// A pair's threshold and scale (m): it costs `((zero_at - dis) / scale)^2` below
    /// `zero_at`; `floor` is its floor (`+inf` for none).
    #[inline]
    #[must_use]
    pub fn threshold(&self, floor: f64) -> (f64, f64) {
        if floor < self.margin_m {
            (floor, floor.max(self.floor_band_m))
        } else {
            (self.margin_m, self.margin_m)
        }
    }

    /// Pair `(i, j)` at the last evaluation if its distance lies below its threshold plus
    /// `beyond_m` (0: the pairs the term scores).
    #[inline]
    pub(super) fn near_pair(
        &self,
        ctx: &SelfPairs<'_>,
        (i, j): (usize, usize),
        floor: f64,
        beyond_m: f64,
    ) -> Option<NearPair> {
        let ((a0, a1), (b0, b1)) = (ctx.capsule_world[i], ctx.capsule_world[j]);
        // Bounding spheres first: most pairs are far apart and need no segment query. A floor
        // only lowers the pair's threshold, so the margin keeps this test safe.
        let reach = ctx.capsule_bound_m[i] + ctx.capsule_bound_m[j] + self.margin_m + beyond_m;
        if (a0 + a1).distance_squared(b0 + b1) >= 4.0 * reach * reach {
            return None;
        }
        let (p, r) = closest_between_segments(a0, a1, b0, b1);
        let v = p - r;
        let len = v.length();
        let (zero_at_m, scale_m) = self.threshold(floor);
        let dis_m = len - ctx.capsules[i].radius_m - ctx.capsules[j].radius_m;
        if dis_m >= zero_at_m + beyond_m || len < 1e-12 {
            return None;
        }
        Some(NearPair {
            p,
            r,
            normal: v / len,
            dis_m,
            zero_at_m,
            scale_m,
        })
    }
}

/// What [`SelfCollision::near_pair`] reads: the capsules and their segments and bounding radii
/// at the last evaluation.
#[derive(Debug, Clone, Copy)]
pub(super) struct SelfPairs<'a> {
    pub capsules: &'a [LinkCapsule],
    pub capsule_world: &'a [(DVec3, DVec3)],
    pub capsule_bound_m: &'a [f64],
}

/// Calls `each(dof, d dis / d q_dof)` for the distance of `pair` between capsules of links
/// `link_i` and `link_j`: `normal . (J_i(p) - J_j(r))`, a dof on both paths called twice.
#[inline]
pub(super) fn for_each_distance_partial(
    model: &RobotModel,
    kin: &Kinematics,
    (link_i, link_j): (LinkId, LinkId),
    pair: &NearPair,
    mut each: impl FnMut(usize, f64),
) {
    let n = pair.normal;
    for &dof in model.dof_path(link_i) {
        let c = kin.jacobian_column(model, dof, pair.p);
        each(dof, n.x * c[0] + n.y * c[1] + n.z * c[2]);
    }
    for &dof in model.dof_path(link_j) {
        let c = kin.jacobian_column(model, dof, pair.r);
        each(dof, -(n.x * c[0] + n.y * c[1] + n.z * c[2]));
    }
}

impl ObjectiveTerm for SelfCollision {
    fn build(_: &TermBuild<'_>) -> Self {
        Self::default()
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let pairs = SelfPairs {
            capsules: ctx.capsules,
            capsule_world: ctx.capsule_world,
            capsule_bound_m: ctx.capsule_bound_m,
        };
        let mut value = 0.0;
        for (&(i, j), &floor) in ctx.self_pairs.iter().zip(ctx.self_floors_m) {
            let Some(pair) = self.near_pair(&pairs, (i, j), floor, 0.0) else {
                continue;
            };
            let u = (pair.zero_at_m - pair.dis_m) / pair.scale_m;
            value += u * u;
            // d value / d dis = -2 u / scale.
            let s = weight * -2.0 * u / pair.scale_m;
            let links = (ctx.capsules[i].link, ctx.capsules[j].link);
            for_each_distance_partial(ctx.model, ctx.kin, links, &pair, |dof, d| {
                grad[dof] += s * d;
            });
        }
        value
    }
}
