//! Damped Newton: the one iteration of the shooting solvers (unloaded and loaded). Each step
//! solves J δ = F at the iterate and backtracks along −δ, halving the step until the max-norm of
//! the residual decreases.

use crate::equilibrium::Convergence;
use nalgebra::{DMatrix, DVector};

/// Halvings of the Newton step before a step is given up.
pub(crate) const LINE_SEARCH_HALVINGS: usize = 12;

/// Tolerance on the max-norm of the residual and the largest number of Newton steps.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Damped {
    /// Converged when max |F| is below this.
    pub(crate) tolerance: f64,
    /// Newton steps at most.
    pub(crate) max_iterations: usize,
}

/// One evaluation at an iterate: what the residual and its Jacobian are read from.
pub(crate) trait Evaluated {
    /// F at the iterate.
    fn residual(&self) -> DVector<f64>;
    /// ∂F/∂x at the iterate.
    fn jacobian(&self) -> &DMatrix<f64>;
}

/// max_i |v_i|, NaN if any entry is NaN (a residual with a NaN is never accepted).
pub(crate) fn max_abs(v: &DVector<f64>) -> f64 {
    v.iter().fold(0.0, |m: f64, x| if m.is_nan() || x.is_nan() { f64::NAN } else { m.max(x.abs()) })
}

impl Damped {
    /// Iterates from `x` (evaluated as `e`). `trial(x, δ, λ, max|F(x)|)` returns the iterate
    /// x − λδ with its evaluation; `stop(x, e, max|F(x)|)` ends the iteration early after an
    /// accepted step.
    /// Returns the last accepted iterate, its evaluation and the convergence report (converged
    /// when max |F| < tolerance).
    pub(crate) fn solve<X, E: Evaluated>(
        &self,
        (mut x, mut e): (X, E),
        mut trial: impl FnMut(&X, &DVector<f64>, f64, f64) -> (X, E),
        stop: impl Fn(&X, &E, f64) -> bool,
    ) -> (X, E, Convergence) {
        let mut f = e.residual();
        let mut res = max_abs(&f);
        let mut iterations = 0;
        while res >= self.tolerance && iterations < self.max_iterations && res.is_finite() {
            iterations += 1;
            let Some(step) = e.jacobian().clone().lu().solve(&f) else { break };
            let mut lambda = 1.0;
            let mut accepted = false;
            for _ in 0..LINE_SEARCH_HALVINGS {
                let (xn, en) = trial(&x, &step, lambda, res);
                let fnew = en.residual();
                let rn = max_abs(&fnew);
                if rn.is_finite() && rn < res {
                    (x, e, f, res) = (xn, en, fnew, rn);
                    accepted = true;
                    break;
                }
                lambda *= 0.5;
            }
            if !accepted || stop(&x, &e, res) {
                break;
            }
        }
        (x, e, Convergence { converged: res < self.tolerance, residual: res, iterations })
    }
}
