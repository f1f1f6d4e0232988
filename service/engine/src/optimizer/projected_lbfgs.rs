//! A projected L-BFGS method for box constraints, warm-started, with a workspace allocated once.
//!
//! Each iteration: fix the variables at a bound whose gradient pushes outward; take the
//! L-BFGS direction on the free ones; backtrack along the projected path `P(x + a d)` until
//! the Armijo condition holds, each trial step from a safeguarded quadratic interpolation.
//! Curvature pairs with `s.y <= 0` are skipped, and a failed direction falls back to the
//! projected gradient with the memory cleared. Without a Hessian estimate the memory is
//! kept from one call to the next (`keep_memory`): the solver's problems change little from
//! one instant to the next, and its first direction is then already a quasi-Newton one.
//! Given an estimate `B0` ([`BoxOptimizer::set_initial_hessian`]), each call starts from it
//! alone: the two-loop recursion starts from `B0^-1` restricted to the free variables
//! instead of a scaled identity, so that the first step is already a Newton step of the
//! terms `B0` models, and no pair from an earlier problem overrides it.

// Index loops over the several parallel arrays of the method read better than zipped iterators.
#![allow(clippy::needless_range_loop)]

use super::{BoxOptimizer, Budget, OptimizerReport, Termination};
use super::{cholesky_factor, cholesky_substitute};

/// Projected L-BFGS: tolerances, memory size, and the workspace.
#[derive(Debug, Clone)]
pub struct ProjectedLbfgs {
    n: usize,
    memory: usize,
    /// Stop when every component of the projected gradient is below this.
    pub gradient_tolerance: f64,
    /// Stop when no component of the step exceeds this.
    pub step_tolerance: f64,
    /// Largest first step per component, for a direction without curvature information.
    pub initial_step: f64,
    /// Keep the curvature pairs from one call to the next (see [`BoxOptimizer::forget`]).
    /// A sequence of nearby problems (one per instant) then starts each call with the last
    /// one's curvature instead of a gradient step. A call given a Hessian estimate starts
    /// from the estimate alone either way.
    pub keep_memory: bool,
    /// A line search that fails while some projected-gradient component exceeds this
    /// clears the memory and goes on along the projected gradient (below it, the failure is
    /// the rounding of the objective near its minimum, and the method stops).
    pub restart_gradient: f64,
    s: Vec<f64>,
    y: Vec<f64>,
    rho: Vec<f64>,
    alpha: Vec<f64>,
    stored: usize,
    head: usize,
    grad: Vec<f64>,
    dir: Vec<f64>,
    x_trial: Vec<f64>,
    g_trial: Vec<f64>,
    free: Vec<bool>,
    /// `B0`, `n x n` row-major, if one was given; in force in a call while `hessian_on`.
    hessian: Vec<f64>,
    hessian_given: bool,
    hessian_on: bool,
    /// The Cholesky factor of the free block of `B0`, valid for the free set `factor_free`
    /// while `factor_valid` (the free set rarely changes within a call), and the scratch of
    /// its right-hand side.
    factor: Vec<f64>,
    factor_free: Vec<bool>,
    factor_valid: bool,
    rhs: Vec<f64>,
}

impl ProjectedLbfgs {
    /// A workspace for `n` variables keeping `memory` curvature pairs.
    #[must_use]
    pub fn new(n: usize, memory: usize) -> Self {
        let memory = memory.max(1);
        Self {
            n,
            memory,
            gradient_tolerance: 1e-6,
            step_tolerance: 1e-10,
            initial_step: 0.05,
            keep_memory: true,
            restart_gradient: 1e-4,
            s: vec![0.0; n * memory],
            y: vec![0.0; n * memory],
            rho: vec![0.0; memory],
            alpha: vec![0.0; memory],
            stored: 0,
            head: 0,
            grad: vec![0.0; n],
            dir: vec![0.0; n],
            x_trial: vec![0.0; n],
            g_trial: vec![0.0; n],
            free: vec![true; n],
            hessian: vec![0.0; n * n],
            hessian_given: false,
            hessian_on: false,
            factor: vec![0.0; n * n],
            factor_free: vec![false; n],
            factor_valid: false,
            rhs: vec![0.0; n],
        }
    }

    /// Number of variables.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.n
    }

    fn pair(&self, k: usize) -> usize {
        // k = 0 is the newest pair.
        (self.head + self.memory - 1 - k) % self.memory
    }

    /// `dir = -H grad` on the free variables (two-loop recursion), zero on the fixed ones.
    fn direction(&mut self) {
        let n = self.n;
        for i in 0..n {
            self.dir[i] = if self.free[i] { -self.grad[i] } else { 0.0 };
        }
        if self.stored == 0 && !self.hessian_on {
            let gmax = self.dir.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if gmax > 0.0 {
                let scale = (self.initial_step / gmax).min(1.0);
                self.dir.iter_mut().for_each(|d| *d *= scale);
            }
            return;
        }
        for k in 0..self.stored {
            let p = self.pair(k);
            let (s, y) = (&self.s[p * n..(p + 1) * n], &self.y[p * n..(p + 1) * n]);
            let a = self.rho[p] * dot_free(s, &self.dir, &self.free);
            self.alpha[p] = a;
            for i in 0..n {
                if self.free[i] {
                    self.dir[i] -= a * y[i];
                }
            }
        }
        if !(self.hessian_on && self.apply_initial_hessian()) {
            if self.stored == 0 {
                // The estimate failed to factor and there is no curvature: a gradient step.
                self.hessian_on = false;
                return self.direction();
            }
            let p0 = self.pair(0);
            let (s0, y0) = (&self.s[p0 * n..(p0 + 1) * n], &self.y[p0 * n..(p0 + 1) * n]);
            let yy = dot_free(y0, y0, &self.free);
            let sy = dot_free(s0, y0, &self.free);
            let gamma = if yy > 0.0 && sy > 0.0 { sy / yy } else { 1.0 };
            self.dir.iter_mut().for_each(|d| *d *= gamma);
        }
        for k in (0..self.stored).rev() {
            let p = self.pair(k);
            let (s, y) = (&self.s[p * n..(p + 1) * n], &self.y[p * n..(p + 1) * n]);
            let b = self.rho[p] * dot_free(y, &self.dir, &self.free);
            let a = self.alpha[p];
            for i in 0..n {
                if self.free[i] {
                    self.dir[i] += (a - b) * s[i];
                }
            }
        }
    }

    /// `dir = B0_ff^-1 dir` on the free variables `f` (the fixed ones stay zero); `false`,
    /// with `dir` untouched, if that block is not positive definite.
    fn apply_initial_hessian(&mut self) -> bool {
        let n = self.n;
        let m = self.free.iter().filter(|f| **f).count();
        if m == 0 {
            return false;
        }
        if !(self.factor_valid && self.factor_free == self.free) {
            self.factor_free.copy_from_slice(&self.free);
            self.factor_valid = self.factor_free_block(m);
        }
        if !self.factor_valid {
            return false;
        }
        let mut r = 0;
        for i in 0..n {
            if self.free[i] {
                self.rhs[r] = self.dir[i];
                r += 1;
            }
        }
        cholesky_substitute(&self.factor[..m * m], &mut self.rhs[..m], m);
        let mut r = 0;
        for i in 0..n {
            if self.free[i] {
                self.dir[i] = self.rhs[r];
                r += 1;
            }
        }
        true
    }

    /// Packs the `m x m` free block of `B0` into `factor` and factors it; `false` if it is
    /// not positive definite.
    fn factor_free_block(&mut self, m: usize) -> bool {
        let n = self.n;
        let mut trace = 0.0;
        let mut r = 0;
        for i in 0..n {
            if !self.free[i] {
                continue;
            }
            let mut c = 0;
            for j in 0..=i {
                if self.free[j] {
                    self.factor[r * m + c] = self.hessian[i * n + j];
                    c += 1;
                }
            }
            trace += self.hessian[i * n + i];
            r += 1;
        }
        if trace.is_nan() || trace <= 0.0 {
            return false;
        }
        cholesky_factor(&mut self.factor[..m * m], m, 1e-12 * trace)
    }

    /// Records the pair `s = x_trial - x_old`, `y = g_trial - grad` if its curvature is positive.
    fn push_pair(&mut self, x_old: &[f64]) {
        let n = self.n;
        let p = self.head;
        let mut sy = 0.0;
        let mut yy = 0.0;
        for i in 0..n {
            let s = self.x_trial[i] - x_old[i];
            let y = self.g_trial[i] - self.grad[i];
            self.s[p * n + i] = s;
            self.y[p * n + i] = y;
            sy += s * y;
            yy += y * y;
        }
        if sy > 1e-12 * yy.max(1e-300) && sy > 0.0 {
            self.rho[p] = 1.0 / sy;
            self.head = (self.head + 1) % self.memory;
            self.stored = (self.stored + 1).min(self.memory);
        }
    }
}

/// The next trial step after `step` failed: the minimiser of the quadratic through the
/// value at 0, the slope there (`decrease / step`, exact along an unprojected path) and
/// the failed `trial` value, kept within `[0.1, 0.5] * step`; halving when `trial` is not
/// finite. Near an obstacle the collision cost's curvature grows like `1 / d^4`, so a
/// quasi-Newton step may overshoot by far more than a factor of two.
fn backtrack(step: f64, value: f64, decrease: f64, trial: f64) -> f64 {
    if !trial.is_finite() {
        return 0.5 * step;
    }
    // phi(t) = value + slope t + c t^2 through phi(step) = trial.
    let slope = decrease / step;
    let curvature = (trial - value - decrease) / (step * step);
    let t = if curvature > 0.0 {
        -slope / (2.0 * curvature)
    } else {
        0.5 * step
    };
    t.clamp(0.1 * step, 0.5 * step)
}

fn dot_free(a: &[f64], b: &[f64], free: &[bool]) -> f64 {
    a.iter()
        .zip(b)
        .zip(free)
        .map(|((a, b), f)| if *f { a * b } else { 0.0 })
        .sum()
}

impl BoxOptimizer for ProjectedLbfgs {
    fn set_initial_hessian(&mut self, hessian: Option<&[f64]>) {
        match hessian {
            Some(h) => {
                assert_eq!(h.len(), self.n * self.n, "an n x n matrix");
                self.hessian.copy_from_slice(h);
                self.hessian_given = true;
                self.factor_valid = false;
            }
            None => self.hessian_given = false,
        }
    }

    fn forget(&mut self) {
        self.stored = 0;
        self.head = 0;
    }

    fn minimize<F>(
        &mut self,
        mut f: F,
        x: &mut [f64],
        lower: &[f64],
        upper: &[f64],
        budget: Budget,
    ) -> OptimizerReport
    where
        F: FnMut(&[f64], &mut [f64]) -> f64,
    {
        assert!(x.len() == self.n && lower.len() == self.n && upper.len() == self.n);
        for i in 0..self.n {
            x[i] = x[i].clamp(lower[i], upper[i]);
        }
        if !self.keep_memory || self.hessian_given {
            // A fresh estimate of this problem's curvature beats pairs from earlier ones.
            self.forget();
        }
        self.hessian_on = self.hessian_given;
        let mut value = f(x, &mut self.grad);
        let mut evaluations = 1;
        let mut iterations = 0;
        let termination = loop {
            // Projected gradient and the free set.
            let mut pg_max = 0.0f64;
            for i in 0..self.n {
                let g = self.grad[i];
                let at_lower = x[i] <= lower[i] && g > 0.0;
                let at_upper = x[i] >= upper[i] && g < 0.0;
                self.free[i] = !(at_lower || at_upper);
                if self.free[i] {
                    pg_max = pg_max.max(g.abs());
                }
            }
            if !value.is_finite() {
                break Termination::Converged;
            }
            if pg_max <= self.gradient_tolerance {
                break Termination::Converged;
            }
            if iterations >= budget.max_iterations {
                break Termination::IterationCap;
            }
            if let Some(cap) = budget.max_time
                && budget.started.elapsed() >= cap
            {
                break Termination::TimeCap;
            }
            iterations += 1;

            self.direction();
            let mut slope = dot_free(&self.grad, &self.dir, &self.free);
            if slope >= 0.0 {
                // Not a descent direction: forget the curvature, use the gradient.
                self.stored = 0;
                self.direction();
                slope = dot_free(&self.grad, &self.dir, &self.free);
            }
            if slope >= 0.0 {
                break Termination::Converged;
            }

            // Backtracking along the projected path.
            let mut step = 1.0;
            let mut accepted = false;
            let mut moved = 0.0f64;
            for _ in 0..30 {
                let mut decrease = 0.0;
                moved = 0.0;
                for i in 0..self.n {
                    let xi = (x[i] + step * self.dir[i]).clamp(lower[i], upper[i]);
                    self.x_trial[i] = xi;
                    decrease += self.grad[i] * (xi - x[i]);
                    moved = moved.max((xi - x[i]).abs());
                }
                if moved <= self.step_tolerance {
                    break;
                }
                let trial = f(&self.x_trial, &mut self.g_trial);
                evaluations += 1;
                if trial.is_finite() && trial <= value + 1e-4 * decrease {
                    value = trial;
                    accepted = true;
                    break;
                }
                step = backtrack(step, value, decrease, trial);
            }
            if !accepted {
                if (self.stored > 0 || self.hessian_on) && pg_max > self.restart_gradient {
                    // The quasi-Newton direction (perhaps from an earlier call's curvature)
                    // found no decrease far from a stationary point: retry along the
                    // projected gradient before stopping, rather than stop there.
                    self.forget();
                    self.hessian_on = false;
                    continue;
                }
                break Termination::Converged;
            }
            // x_trial is the new point: record the curvature pair, then move it in.
            self.push_pair(x);
            x.copy_from_slice(&self.x_trial);
            std::mem::swap(&mut self.grad, &mut self.g_trial);
            if moved <= self.step_tolerance {
                break Termination::Converged;
            }
        };
        OptimizerReport {
            termination,
            iterations,
            evaluations,
            value,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    fn budget(iters: usize) -> Budget {
        Budget {
            max_iterations: iters,
            max_time: None,
            started: Instant::now(),
        }
    }

    #[test]
    fn minimises_a_rosenbrock_valley_inside_a_box() {
        let rosen = |x: &[f64], g: &mut [f64]| {
            let (a, b) = (x[0], x[1]);
            g[0] = -2.0 * (1.0 - a) - 400.0 * a * (b - a * a);
            g[1] = 200.0 * (b - a * a);
            (1.0 - a).powi(2) + 100.0 * (b - a * a).powi(2)
        };
        let mut opt = ProjectedLbfgs::new(2, 6);
        let mut x = [-1.2, 1.0];
        let r = opt.minimize(rosen, &mut x, &[-2.0, -2.0], &[2.0, 2.0], budget(500));
        assert_eq!(r.termination, Termination::Converged, "{r:?}");
        assert!(
            (x[0] - 1.0).abs() < 1e-5 && (x[1] - 1.0).abs() < 1e-5,
            "{x:?}"
        );
        // With the optimum outside the box, the answer is on the boundary.
        let mut x = [0.0, 0.0];
        let _ = opt.minimize(rosen, &mut x, &[-2.0, -2.0], &[0.5, 2.0], budget(500));
        assert!(
            (x[0] - 0.5).abs() < 1e-9 && (x[1] - 0.25).abs() < 1e-4,
            "{x:?}"
        );
    }

    /// `0.5 x^T A x - b^T x` with an ill-conditioned `A`.
    const A: [f64; 9] = [100.0, 9.0, 0.0, 9.0, 1.0, 0.0, 0.0, 0.0, 0.05];
    fn quadratic(x: &[f64], g: &mut [f64]) -> f64 {
        let b = [1.0, -1.0, 0.5];
        let mut v = 0.0;
        for i in 0..3 {
            let ax: f64 = (0..3).map(|k| A[i * 3 + k] * x[k]).sum();
            g[i] = ax - b[i];
            v += 0.5 * x[i] * ax - b[i] * x[i];
        }
        v
    }

    #[test]
    fn an_exact_initial_hessian_gives_a_newton_step() {
        let (lo, hi) = ([-1e3; 3], [1e3; 3]);
        let mut plain = ProjectedLbfgs::new(3, 6);
        let mut x_plain = [0.0; 3];
        let r_plain = plain.minimize(quadratic, &mut x_plain, &lo, &hi, budget(200));
        let mut newton = ProjectedLbfgs::new(3, 6);
        newton.set_initial_hessian(Some(&A));
        let mut x = [0.0; 3];
        let r = newton.minimize(quadratic, &mut x, &lo, &hi, budget(200));
        assert_eq!(r.termination, Termination::Converged, "{r:?}");
        // One Newton step lands on the minimum; the next iteration only confirms it.
        assert!(r.iterations <= 2, "{r:?}");
        assert!(r_plain.iterations > r.iterations, "{r_plain:?} vs {r:?}");
        let mut g = [0.0; 3];
        let _ = quadratic(&x, &mut g);
        assert!(g.iter().all(|g| g.abs() < 1e-6), "{g:?}");
        for (a, b) in x.iter().zip(&x_plain) {
            assert!((a - b).abs() < 1e-4, "{x:?} vs {x_plain:?}");
        }
    }

    #[test]
    fn an_initial_hessian_respects_the_box_and_a_useless_one_is_survived() {
        // Unconstrained minimum at x2 = 10: the bound at 2 holds it.
        let (lo, hi) = ([-1e3, -1e3, -2.0], [1e3, 1e3, 2.0]);
        let mut reference = ProjectedLbfgs::new(3, 6);
        let mut x_ref = [0.0; 3];
        let _ = reference.minimize(quadratic, &mut x_ref, &lo, &hi, budget(500));
        for hessian in [A, [0.0; 9], [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0]] {
            let mut opt = ProjectedLbfgs::new(3, 6);
            opt.set_initial_hessian(Some(&hessian));
            let mut x = [0.0; 3];
            let r = opt.minimize(quadratic, &mut x, &lo, &hi, budget(500));
            assert_eq!(r.termination, Termination::Converged, "{hessian:?}: {r:?}");
            assert!(x[2] <= 2.0, "{x:?}");
            for (a, b) in x.iter().zip(&x_ref) {
                assert!((a - b).abs() < 1e-4, "{hessian:?}: {x:?} vs {x_ref:?}");
            }
        }
    }

    #[test]
    fn iteration_cap_is_reported() {
        let f = |x: &[f64], g: &mut [f64]| {
            g[0] = 2.0 * x[0];
            x[0] * x[0] + (x[0] * 10.0).sin()
        };
        let mut opt = ProjectedLbfgs::new(1, 3);
        opt.gradient_tolerance = 0.0;
        let mut x = [3.0];
        let r = opt.minimize(f, &mut x, &[-5.0], &[5.0], budget(1));
        assert!(r.iterations <= 1);
        assert!(matches!(
            r.termination,
            Termination::IterationCap | Termination::Converged
        ));
    }

    #[test]
    fn an_estimate_far_too_flat_costs_few_backtracks() {
        // The estimate is 100 times too flat, as the Gauss-Newton one can be next to an
        // obstacle: the first step overshoots a hundredfold. Halving needs 7 trials to get
        // below 1/50 of it; interpolating on the quadratic lands on the minimum in 2-3.
        let (lo, hi) = ([-1e3; 3], [1e3; 3]);
        let flat: Vec<f64> = A.iter().map(|a| a / 100.0).collect();
        let mut opt = ProjectedLbfgs::new(3, 6);
        opt.set_initial_hessian(Some(&flat));
        let mut x = [0.0; 3];
        let r = opt.minimize(quadratic, &mut x, &lo, &hi, budget(1));
        assert!(r.evaluations <= 4, "{r:?}");
        let mut start_g = [0.0; 3];
        let start = quadratic(&[0.0; 3], &mut start_g);
        assert!(r.value < start, "{r:?}");
        // And the step rule itself: a quadratic's minimiser, within [0.1, 0.5] of the step.
        let (value, slope) = (1.0, -2.0);
        for curvature in [0.5, 5.0, 50.0, 500.0] {
            let trial = value + slope + curvature;
            let t = backtrack(1.0, value, slope, trial);
            let exact = -slope / (2.0 * curvature);
            assert!(
                (t - exact.clamp(0.1, 0.5)).abs() < 1e-12,
                "{curvature}: {t}"
            );
        }
        assert_eq!(backtrack(1.0, value, slope, f64::NAN), 0.5);
    }

    #[test]
    fn a_given_estimate_is_not_overridden_by_earlier_pairs() {
        // Pairs from an unrelated problem (an isotropic bowl centred elsewhere) stay in
        // memory; with the exact estimate of the next problem, its first step is still
        // the Newton step.
        let bowl = |x: &[f64], g: &mut [f64]| {
            let mut v = 0.0;
            for i in 0..3 {
                g[i] = 1e3 * (x[i] - 5.0);
                v += 0.5e3 * (x[i] - 5.0).powi(2);
            }
            v
        };
        let (lo, hi) = ([-1e3; 3], [1e3; 3]);
        let mut opt = ProjectedLbfgs::new(3, 6);
        let mut x = [0.0; 3];
        let _ = opt.minimize(bowl, &mut x, &lo, &hi, budget(50));
        assert!(opt.stored > 0);
        opt.set_initial_hessian(Some(&A));
        let mut x = [0.0; 3];
        let r = opt.minimize(quadratic, &mut x, &lo, &hi, budget(1));
        let mut g = [0.0; 3];
        let _ = quadratic(&x, &mut g);
        assert!(g.iter().all(|g| g.abs() < 1e-7), "{r:?}: {g:?}");
    }
}
