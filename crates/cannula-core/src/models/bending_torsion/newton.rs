//! Newton on the tip angles: α(ψ_tip) = α with a backtracking line search, and the solution at
//! its root — the full equilibrium (shape, energy, stability) or the tip alone.

use super::predictor::Linearisation;
use super::shooting::{Pass, ShootingSolver, Shot, TipPose};
use crate::equilibrium::{Convergence, Equilibrium, Stability};
use crate::math::max_abs_diff;
use crate::math::newton::{Damped, Evaluated};
use crate::models::{Method, ModelKind};
use crate::problem::Problem;
use crate::robot::Configuration;
use crate::tolerance::{NEAR_CANDIDATE, QUADRATIC_REGION};
use nalgebra::{DMatrix, DVector};

/// A shot and the actuator angles it should reach: F = α(ψ_tip) − α.
struct Aimed<'t> {
    shot: Shot,
    target: &'t DVector<f64>,
}

impl Evaluated for Aimed<'_> {
    fn residual(&self) -> DVector<f64> {
        DVector::from_column_slice(&self.shot.alpha) - self.target
    }

    fn jacobian(&self) -> &DMatrix<f64> {
        &self.shot.jacobian
    }
}

/// A solution without the shape: the tip, energy, stability and the Jacobians a warm start
/// needs (what a study of many configurations keeps).
#[derive(Debug, Clone, PartialEq)]
pub struct TipSolution {
    /// Tip pose in the plate (world) frame.
    pub tip: TipPose,
    /// ψ_i at each tube's own tip \[rad\].
    pub tip_angles: Vec<f64>,
    /// Stored elastic energy \[J\], transmissions included.
    pub energy: f64,
    /// Stability (conjugate-point test, as for [`Equilibrium`]).
    pub stability: Stability,
    /// Convergence.
    pub convergence: Convergence,
    /// ∂α/∂ψ_tip, row-major.
    pub dalpha_dtip: Vec<f64>,
    /// ∂α/∂β at fixed tip angles, row-major [rad/m].
    pub dalpha_dbeta: Vec<f64>,
}

impl TipSolution {
    /// Its linearisation, for [`Linearisation::predict`].
    pub fn linearisation(&self) -> Linearisation<'_> {
        Linearisation { tip_angles: &self.tip_angles, dalpha_dtip: &self.dalpha_dtip, dalpha_dbeta: &self.dalpha_dbeta }
    }

    /// Tip angles predicted at `new` from this solution at `old`.
    pub fn predict(&self, old: &Configuration, new: &Configuration) -> Vec<f64> {
        self.linearisation().predict(old, new)
    }
}

impl From<&Equilibrium> for TipSolution {
    /// The tip solution of a full equilibrium of the shooting solver (its shape's tip).
    fn from(eq: &Equilibrium) -> TipSolution {
        TipSolution {
            tip: TipPose { position: eq.shape.tip_position(), frame: eq.shape.tip_frame() },
            tip_angles: eq.tip_angles.clone(),
            energy: eq.energy,
            stability: eq.stability,
            convergence: eq.convergence,
            dalpha_dtip: eq.dalpha_dtip.clone(),
            dalpha_dbeta: eq.dalpha_dbeta.clone(),
        }
    }
}

/// Stability from a tip or shape pass: det ∂α/∂ψ_tip > 0 and det V(s) > 0 along the whole
/// backbone and the transmissions (no conjugate point).
fn stability(shot: &Shot) -> Stability {
    let det = shot.jacobian.determinant();
    Stability { stable: det > 0.0 && shot.min_det > 0.0, measure: det, min_measure: shot.min_det.min(det) }
}

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

impl ShootingSolver {
    /// Newton from a guess of the tip angles, then the full equilibrium. Always returns an
    /// equilibrium; check `convergence.converged` and `stability.stable` (the caller decides
    /// what to do with an unconverged or unstable one).
    pub fn solve_from(&self, prob: &Problem, guess: &[f64]) -> Equilibrium {
        let (x, convergence, shot) = self.newton_shots(prob, guess, Pass::Shape, &[]);
        self.equilibrium_from(prob, &x, convergence, shot)
    }

    /// Newton from a guess, then the tip pass only (no shape nodes): the same tip, energy and
    /// stability as [`Self::solve_from`] at a fraction of the cost, with ∂α/∂β for the predictor.
    pub fn solve_tip_linearised(&self, prob: &Problem, guess: &[f64]) -> TipSolution {
        self.solve_tip_pass(prob, guess, Pass::TipLinearised)
    }

    /// [`Self::solve_tip_linearised`] without ∂α/∂β (its `dalpha_dbeta` is empty): for callers that warm
    /// start from their own guesses.
    pub fn solve_tip(&self, prob: &Problem, guess: &[f64]) -> TipSolution {
        self.solve_tip_pass(prob, guess, Pass::Tip)
    }

    fn solve_tip_pass(&self, prob: &Problem, guess: &[f64], pass: Pass) -> TipSolution {
        let (x, convergence, shot) = self.newton_shots(prob, guess, pass, &[]);
        let shot = if shot.tip.is_some() { shot } else { self.shoot(prob, &x, pass) };
        let stability = stability(&shot);
        TipSolution {
            tip: shot.tip.unwrap_or_else(|| unreachable!("a tip pass carries the tip")),
            tip_angles: x,
            energy: shot.energy,
            stability,
            convergence,
            dalpha_dtip: row_major(&shot.jacobian),
            dalpha_dbeta: shot.dalpha_dbeta.as_ref().map(row_major).unwrap_or_default(),
        }
    }

    /// Damped Newton on α(ψ_tip) = α; returns the last iterate and its convergence report.
    pub fn newton(&self, prob: &Problem, guess: &[f64]) -> (Vec<f64>, Convergence) {
        let (x, c, _) = self.newton_shots(prob, guess, Pass::Newton, &[]);
        (x, c)
    }

    /// Newton with line search. Full steps taken inside the quadratic region run `last` (the
    /// converging shot doubles as the tip or shape pass). Iterates that come within
    /// [`NEAR_CANDIDATE`] of one of `known` stop early (unconverged: the search already has that
    /// equilibrium). Returns the iterate, the report and the shot at the iterate.
    pub(super) fn newton_shots(
        &self,
        prob: &Problem,
        guess: &[f64],
        last: Pass,
        known: &[Vec<f64>],
    ) -> (Vec<f64>, Convergence, Shot) {
        let target = DVector::from_column_slice(&prob.cfg.alpha);
        let at = |x: &DVector<f64>, pass: Pass| Aimed { shot: self.shoot(prob, x.as_slice(), pass), target: &target };
        let x0 = DVector::from_column_slice(guess);
        let e0 = at(&x0, Pass::Newton);
        let damped = Damped { tolerance: self.tolerance, max_iterations: self.max_iterations };
        let (x, e, convergence) = damped.solve(
            (x0, e0),
            |x, step, lambda, res| {
                let xn = x - step * lambda;
                // Near the root the full step's shot is the final pass too.
                let pass = if res < QUADRATIC_REGION && lambda == 1.0 { last } else { Pass::Newton };
                let en = at(&xn, pass);
                (xn, en)
            },
            |x| known.iter().any(|k| max_abs_diff(k, x.as_slice()) < NEAR_CANDIDATE),
        );
        (x.as_slice().to_vec(), convergence, e.shot)
    }

    /// The full equilibrium (shape, energy, stability) at tip angles `x`, with the convergence
    /// report of the Newton run that produced them.
    pub fn equilibrium(&self, prob: &Problem, x: &[f64], convergence: Convergence) -> Equilibrium {
        self.equilibrium_from(prob, x, convergence, self.shoot(prob, x, Pass::Shape))
    }

    /// [`Self::equilibrium`] reusing a shot at `x` if it carries the shape.
    fn equilibrium_from(&self, prob: &Problem, x: &[f64], convergence: Convergence, shot: Shot) -> Equilibrium {
        let full = if shot.shape.is_some() { shot } else { self.shoot(prob, x, Pass::Shape) };
        let stability = stability(&full);
        Equilibrium {
            model: ModelKind::BendingTorsion,
            method: Method::Shooting,
            shape: full.shape.unwrap_or_else(|| unreachable!("a shot with the shape carries one")),
            energy: full.energy,
            tip_angles: x.to_vec(),
            base_twist_rate: full.dpsi0,
            stability,
            convergence,
            dalpha_dtip: row_major(&full.jacobian),
            dalpha_dbeta: full.dalpha_dbeta.as_ref().map(row_major).unwrap_or_default(),
        }
    }
}
