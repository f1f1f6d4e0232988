//! `EnvCollision`: the paper's environment term over the active (link, obstacle) pairs.

use crate::groove::Groove;
use crate::scene::pair_cost;

use super::context::{EvalContext, ObjectiveTerm, TermBuild};

/// `groove(chi_c)`, `chi_c = sum over active pairs of share (5 eps)^2 / dis^2` (continued
/// linearly through contact, see [`pair_cost`](crate::pair_cost); `share` the pair's
/// obstacle's part in the active set, see [`EnvPair::share`](crate::EnvPair::share)), with
/// the paper's groove `n = 1, s = 0, c = 2.5, r = 0.0035`.
///
/// During a solve each pair is its witness model: `dis(q) = n . (p(q) - o) - radii`, with
/// `p` the witness point fixed on the link, `o` the witness point on the obstacle and `n`
/// the normal, all from the exact distance at the solve's warm start. It equals the exact
/// distance there with the exact gradient (`n . J(p)`), and never exceeds the exact
/// distance to a convex obstacle while the plane supports it.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvCollision {
    /// Groove over `chi_c`.
    pub groove: Groove,
    scratch: Vec<f64>,
}

impl EnvCollision {
    /// The term for `dof` joints.
    #[must_use]
    pub fn new(dof: usize) -> Self {
        Self {
            groove: Groove::ENV_COLLISION,
            scratch: vec![0.0; dof],
        }
    }
}

impl ObjectiveTerm for EnvCollision {
    fn build(build: &TermBuild<'_>) -> Self {
        Self::new(build.dof)
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        if ctx.env_pairs.is_empty() {
            return 0.0;
        }
        self.scratch.fill(0.0);
        let mut chi = 0.0;
        for pair in ctx.env_pairs {
            let p = ctx
                .kin
                .link_pose(pair.link)
                .transform_point(pair.local_point);
            let dis = pair.normal.dot(p - pair.obstacle_point) - pair.radius_sum_m;
            let (c, dc) = pair_cost(dis);
            let (c, dc) = (pair.share * c, pair.share * dc);
            chi += c;
            for &dof in ctx.model.dof_path(pair.link) {
                let col = ctx.kin.jacobian_column(ctx.model, dof, p);
                let n = pair.normal;
                self.scratch[dof] += dc * (n.x * col[0] + n.y * col[1] + n.z * col[2]);
            }
        }
        let (value, dg) = self.groove.value_and_derivative(chi);
        let s = weight * dg;
        for (g, d) in grad.iter_mut().zip(&self.scratch) {
            *g += s * d;
        }
        value
    }
}
