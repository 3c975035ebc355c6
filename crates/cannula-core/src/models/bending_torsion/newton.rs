//! Newton on the tip angles: α(ψ_tip) = α with a backtracking line search, and the full
//! equilibrium (shape, energy, stability) at its root.

use super::problem::Problem;
use super::shooting::{ShootingSolver, Shot};
use crate::equilibrium::{Convergence, Equilibrium, Stability};
use crate::math::max_abs_diff;
use crate::models::{Method, ModelKind};
use crate::tolerance::{NEAR_CANDIDATE, QUADRATIC_REGION};
use nalgebra::DVector;

/// Halvings of the Newton step before a step is given up.
const LINE_SEARCH_HALVINGS: usize = 12;

impl ShootingSolver {
    /// Newton from a guess of the tip angles. Always returns an equilibrium; check
    /// `convergence.converged` and `stability.stable` (the caller decides what to do with an
    /// unconverged or unstable one).
    pub fn solve_from(&self, prob: &Problem, guess: &[f64]) -> Equilibrium {
        let (x, convergence, shot) = self.newton_shots(prob, guess, true, &[]);
        self.equilibrium_from(prob, &x, convergence, shot)
    }

    /// Damped Newton on α(ψ_tip) = α; returns the last iterate and its convergence report.
    pub fn newton(&self, prob: &Problem, guess: &[f64]) -> (Vec<f64>, Convergence) {
        let (x, c, _) = self.newton_shots(prob, guess, false, &[]);
        (x, c)
    }

    /// Newton with line search. With `want_shape`, steps taken inside the quadratic region
    /// integrate the shape too, so the converging shot doubles as the shape/stability pass.
    /// Iterates that come within [`NEAR_CANDIDATE`] of one of `known` stop early (unconverged:
    /// the search already has that equilibrium). Returns the iterate, the report and the shot
    /// at the iterate.
    pub(super) fn newton_shots(
        &self,
        prob: &Problem,
        guess: &[f64],
        want_shape: bool,
        known: &[Vec<f64>],
    ) -> (Vec<f64>, Convergence, Shot) {
        let target = DVector::from_column_slice(&prob.cfg.alpha);
        let mut x = DVector::from_column_slice(guess);
        let mut shot = self.shoot(prob, x.as_slice(), false);
        let mut f = DVector::from_column_slice(&shot.alpha) - &target;
        let mut res = f.amax();
        let mut iterations = 0;
        while res >= self.tolerance && iterations < self.max_iterations && res.is_finite() {
            iterations += 1;
            let Some(step) = shot.jacobian.clone().lu().solve(&f) else { break };
            let mut lambda = 1.0;
            let mut accepted = false;
            for _ in 0..LINE_SEARCH_HALVINGS {
                let xn = &x - &step * lambda;
                let sn = self.shoot(prob, xn.as_slice(), want_shape && res < QUADRATIC_REGION && lambda == 1.0);
                let fnew = DVector::from_column_slice(&sn.alpha) - &target;
                let rn = fnew.amax();
                if rn.is_finite() && rn < res {
                    (x, shot, f, res) = (xn, sn, fnew, rn);
                    accepted = true;
                    break;
                }
                lambda *= 0.5;
            }
            if !accepted || known.iter().any(|k| max_abs_diff(k, x.as_slice()) < NEAR_CANDIDATE) {
                break;
            }
        }
        let convergence = Convergence { converged: res < self.tolerance, residual: res, iterations };
        (x.as_slice().to_vec(), convergence, shot)
    }

    /// The full equilibrium (shape, energy, stability) at tip angles `x`, with the convergence
    /// report of the Newton run that produced them.
    pub fn equilibrium(&self, prob: &Problem, x: &[f64], convergence: Convergence) -> Equilibrium {
        self.equilibrium_from(prob, x, convergence, self.shoot(prob, x, true))
    }

    /// [`Self::equilibrium`] reusing a shot at `x` if it carries the shape. Stable iff
    /// det ∂α/∂ψ_tip > 0 and det V(s) > 0 along the whole backbone (no conjugate point).
    fn equilibrium_from(&self, prob: &Problem, x: &[f64], convergence: Convergence, shot: Shot) -> Equilibrium {
        let full = if shot.shape.is_some() { shot } else { self.shoot(prob, x, true) };
        let det = full.jacobian.determinant();
        let stable = det > 0.0 && full.min_det > 0.0;
        Equilibrium {
            model: ModelKind::BendingTorsion,
            method: Method::Shooting,
            shape: full.shape.unwrap_or_else(|| unreachable!("a shot with the shape carries one")),
            energy: full.energy,
            tip_angles: x.to_vec(),
            base_twist_rate: full.dpsi0,
            stability: Stability { stable, measure: det, min_measure: full.min_det.min(det) },
            convergence,
            jacobian: full.jacobian.transpose().as_slice().to_vec(),
        }
    }
}
