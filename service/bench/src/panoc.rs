//! PANOC (optimization_engine, the paper's optimizer) behind the engine's `BoxOptimizer`
//! interface, so that `cik-bench solve --optimizer panoc` measures it against our projected
//! L-BFGS on the same problems.

use std::cell::RefCell;

use cik_engine::{BoxOptimizer, Budget, OptimizerReport, Termination};
use optimization_engine::Problem;
use optimization_engine::constraints::Rectangle;
use optimization_engine::core::ExitStatus;
use optimization_engine::panoc::{PANOCCache, PANOCOptimizer};

/// PANOC with its cache allocated once.
#[derive(Debug)]
pub struct Panoc {
    cache: PANOCCache,
    scratch: RefCell<Vec<f64>>,
}

impl Panoc {
    /// A PANOC workspace for `n` variables.
    pub fn new(n: usize, tolerance: f64, lbfgs_memory: usize) -> Self {
        Self {
            cache: PANOCCache::new(n, tolerance, lbfgs_memory),
            scratch: RefCell::new(vec![0.0; n]),
        }
    }
}

impl BoxOptimizer for Panoc {
    fn minimize<F>(
        &mut self,
        f: F,
        x: &mut [f64],
        lower: &[f64],
        upper: &[f64],
        budget: Budget,
    ) -> OptimizerReport
    where
        F: FnMut(&[f64], &mut [f64]) -> f64,
    {
        for i in 0..x.len() {
            x[i] = x[i].clamp(lower[i], upper[i]);
        }
        let f = RefCell::new(f);
        let evaluations = RefCell::new(0usize);
        // PANOC asks for the cost and the gradient separately: each is one evaluation of our
        // objective (which always computes both).
        let cost = |u: &[f64], c: &mut f64| {
            let mut g = self.scratch.borrow_mut();
            *c = (f.borrow_mut())(u, &mut g);
            *evaluations.borrow_mut() += 1;
            Ok(())
        };
        let grad = |u: &[f64], g: &mut [f64]| {
            let _ = (f.borrow_mut())(u, g);
            *evaluations.borrow_mut() += 1;
            Ok(())
        };
        let bounds = Rectangle::new(Some(lower), Some(upper));
        let problem = Problem::new(&bounds, grad, cost);
        let mut optimizer =
            PANOCOptimizer::new(problem, &mut self.cache).with_max_iter(budget.max_iterations);
        if let Some(cap) = budget.max_time {
            optimizer = optimizer.with_max_duration(cap.saturating_sub(budget.started.elapsed()));
        }
        let (termination, iterations, value) = match optimizer.solve(x) {
            Ok(status) => (
                match status.exit_status() {
                    ExitStatus::Converged => Termination::Converged,
                    ExitStatus::NotConvergedOutOfTime => Termination::TimeCap,
                    _ => Termination::IterationCap,
                },
                status.iterations(),
                status.cost_value(),
            ),
            Err(_) => (Termination::IterationCap, 0, f64::NAN),
        };
        let evaluations = *evaluations.borrow();
        OptimizerReport {
            termination,
            iterations,
            evaluations,
            value,
        }
    }
}
