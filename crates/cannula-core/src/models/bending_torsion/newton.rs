//! Newton on the tip angles: α(ψ_tip) = α with a backtracking line search, and the solution at
//! its root — the full equilibrium (shape, energy, stability) or the tip alone (linearised one
//! short Newton step before the root, where the last pass needs the frame but no columns).

use super::predictor::Linearisation;
use super::shooting::{Pass, ShootingSolver, Shot, TipPose};
use crate::equilibrium::{Convergence, Equilibrium, Stability};
use crate::math::max_abs_diff;
use crate::math::newton::{max_abs, Damped, Evaluated};
use crate::models::{Method, ModelKind};
use crate::problem::Problem;
use crate::robot::Configuration;
use crate::tolerance::{LINEARISED_OFFSET, LINEARISE_REGION, NEAR_CANDIDATE, QUADRATIC_REGION, STABILITY_GUARD};
use nalgebra::{DMatrix, DVector};

/// A full Newton step from residual r lands near c r² on the catalogue's walks, with c ≈ 0.05 in
/// the median (0.5 at most seen): a tip solve expects its next iterate to converge below
/// √(tolerance / c).
const TYPICAL_CONTRACTION: f64 = 0.05;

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
    /// Where the two Jacobians and the stability were evaluated: max |ψ_tip there − `tip_angles`|
    /// \[rad\]. 0 at the root itself; a tip solve evaluates them one Newton step before the
    /// root (at most [`LINEARISED_OFFSET`]; the tip, energy and residual are at the root), which
    /// saves the columns of the final pass.
    pub linearised_offset: f64,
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
            linearised_offset: 0.0,
        }
    }
}

/// Stability from a tip or shape pass: det ∂α/∂ψ_tip > 0 and det V(s) > 0 along the whole
/// backbone and the transmissions (no conjugate point).
fn stability(shot: &Shot) -> Stability {
    let det = shot.jacobian.determinant();
    Stability { stable: det > 0.0 && shot.min_det > 0.0, measure: det, min_measure: shot.min_det.min(det) }
}

/// The tip solution at `x`: tip and energy from shot `at` there, the Jacobians and the stability
/// from shot `lin` (the same shot, or one taken `offset` rad away).
fn assemble(x: &[f64], convergence: Convergence, at: &Shot, lin: &Shot, offset: f64) -> TipSolution {
    TipSolution {
        tip: at.tip.unwrap_or_else(|| unreachable!("a tip or pose pass carries the tip")),
        tip_angles: x.to_vec(),
        energy: at.energy,
        stability: stability(lin),
        convergence,
        dalpha_dtip: row_major(&lin.jacobian),
        dalpha_dbeta: lin.dalpha_dbeta.as_ref().map(row_major).unwrap_or_default(),
        linearised_offset: offset,
    }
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

    /// Newton from a guess, then the tip pass only (no shape nodes): the same tip and energy as
    /// [`Self::solve_from`] at a fraction of the cost, with ∂α/∂β for the predictor. The
    /// Jacobians and the stability come from the pass one Newton step before the root, where
    /// that step is short ([`TipSolution::linearised_offset`]); the tip pass at the root then
    /// needs no columns.
    pub fn solve_tip_linearised(&self, prob: &Problem, guess: &[f64]) -> TipSolution {
        self.solve_tip_pass(prob, guess, Pass::TipLinearised)
    }

    /// [`Self::solve_tip_linearised`] without ∂α/∂β (its `dalpha_dbeta` is empty): for callers that warm
    /// start from their own guesses.
    pub fn solve_tip(&self, prob: &Problem, guess: &[f64]) -> TipSolution {
        self.solve_tip_pass(prob, guess, Pass::Tip)
    }

    /// Newton from `guess`, the pass before the root carrying `pass`'s columns and test without
    /// the frame, and the root's pass its tip alone ([`Self::lagged_tip`]); where that does not
    /// apply, `pass` itself at the root.
    fn solve_tip_pass(&self, prob: &Problem, guess: &[f64], pass: Pass) -> TipSolution {
        let split = pass.without_frame().unwrap_or_else(|| unreachable!("a tip pass"));
        // Where the next iterate is likely to converge its pass is the whole tip pass; if it
        // does not, that pass carries the linearisation too and the step after it is a pose.
        let converging = (self.tolerance / TYPICAL_CONTRACTION).sqrt();
        let choose = |res: f64| match res {
            r if r < converging => pass,
            r if r < LINEARISE_REGION => split,
            _ => Pass::Newton,
        };
        let (x, convergence, shot) = self.newton_until(prob, guess, choose, &[split, pass], &[]);
        if shot.pass == split || (shot.pass == pass && !convergence.converged) {
            match self.lagged_tip(prob, &x, convergence, shot) {
                Ok(sol) => return sol,
                Err((x, iterations)) => {
                    let (x, c, shot) = self.newton_shots(prob, &x, pass, &[]);
                    let c = Convergence { iterations: c.iterations + iterations, ..c };
                    return self.tip_solution(prob, x, c, shot, pass);
                }
            }
        }
        self.tip_solution(prob, x, convergence, shot, pass)
    }

    /// The solution at `x` from a shot there (`pass` again if it has no tip).
    fn tip_solution(
        &self,
        prob: &Problem,
        x: Vec<f64>,
        convergence: Convergence,
        shot: Shot,
        pass: Pass,
    ) -> TipSolution {
        let shot = if shot.tip.is_some() { shot } else { self.shoot(prob, &x, pass) };
        assemble(&x, convergence, &shot, &shot, 0.0)
    }

    /// From iterate `x` whose shot `lin` carries the Jacobians and the stability (its residual
    /// below [`QUADRATIC_REGION`]; a split pass, or a whole tip pass that did not converge):
    /// steps x − J⁻¹F with lin's Jacobian, each on a pass with the tip alone ([`Pass::Pose`]),
    /// until the residual is below the tolerance. The solution keeps lin's Jacobians and
    /// stability (`linearised_offset` says how far they were taken).
    /// `Err((iterate, steps))` where the step would go beyond [`LINEARISED_OFFSET`], a stability
    /// measure is within [`STABILITY_GUARD`] of zero, or the residual does not fall: the caller
    /// finishes with the full pass there.
    fn lagged_tip(
        &self,
        prob: &Problem,
        x: &[f64],
        convergence: Convergence,
        lin: Shot,
    ) -> std::result::Result<TipSolution, (Vec<f64>, usize)> {
        let stab = stability(&lin);
        let mut iterations = convergence.iterations;
        if convergence.converged {
            return Ok(assemble(x, convergence, &self.shoot(prob, x, Pass::Pose), &lin, 0.0));
        }
        let near_fold = stab.measure.abs().min(stab.min_measure.abs()) < STABILITY_GUARD;
        let Some(lu) = (!near_fold).then(|| lin.jacobian.clone().lu()) else { return Err((x.to_vec(), iterations)) };
        let target = DVector::from_column_slice(&prob.cfg.alpha);
        let x0 = DVector::from_column_slice(x);
        let (mut xk, mut f, mut res) =
            (x0.clone(), DVector::from_column_slice(&lin.alpha) - &target, convergence.residual);
        // Two chord steps at most: each contracts by about the Newton step's size.
        for _ in 0..2 {
            let Some(step) = lu.solve(&f) else { break };
            let xn = &xk - step;
            let offset = (&xn - &x0).amax();
            let short = offset <= LINEARISED_OFFSET; // false for NaN
            if !short {
                break;
            }
            let pose = self.shoot(prob, xn.as_slice(), Pass::Pose);
            let fnew = DVector::from_column_slice(&pose.alpha) - &target;
            let rn = max_abs(&fnew);
            let falls = rn < res; // false for NaN
            if !falls {
                break;
            }
            iterations += 1;
            (xk, f, res) = (xn, fnew, rn);
            if res < self.tolerance {
                let c = Convergence { converged: true, residual: res, iterations };
                return Ok(assemble(xk.as_slice(), c, &pose, &lin, offset));
            }
        }
        Err((xk.as_slice().to_vec(), iterations))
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
        let choose = |res: f64| if res < QUADRATIC_REGION { last } else { Pass::Newton };
        self.newton_until(prob, guess, choose, &[], known)
    }

    /// [`Self::newton_shots`] with the pass of a full step taken from residual r given by
    /// `choose(r)` (Newton's after a shortened step), ending early also at an accepted shot of
    /// one of the passes `stop_at` whose residual is within [`QUADRATIC_REGION`].
    fn newton_until(
        &self,
        prob: &Problem,
        guess: &[f64],
        choose: impl Fn(f64) -> Pass,
        stop_at: &[Pass],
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
                let pass = if lambda == 1.0 { choose(res) } else { Pass::Newton };
                let en = at(&xn, pass);
                (xn, en)
            },
            |x, e, res| {
                (stop_at.contains(&e.shot.pass) && res < QUADRATIC_REGION)
                    || known.iter().any(|k| max_abs_diff(k, x.as_slice()) < NEAR_CANDIDATE)
            },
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalogue::three_tube;

    /// A whole tip pass that did not converge serves as the linearisation: from 1e-7 rad off the
    /// root, one step on a pose pass lands on the root's tip, and the Jacobians and stability
    /// are the whole pass's there (`linearised_offset` is that step).
    #[test]
    fn an_unconverged_tip_pass_linearises_the_last_step() {
        let (robot, cfg) = three_tube();
        let prob = Problem::new(&robot, &cfg).unwrap();
        let s = ShootingSolver::default();
        let root = s.solve_from(&prob, &cfg.alpha);
        assert!(root.convergence.converged);
        let off: Vec<f64> = root.tip_angles.iter().enumerate().map(|(i, t)| t + 1e-7 * (i as f64 - 0.5)).collect();
        for pass in [Pass::TipLinearised, Pass::Tip] {
            let lin = s.shoot(&prob, &off, pass);
            let residual = max_abs(&(DVector::from_column_slice(&lin.alpha) - DVector::from_column_slice(&cfg.alpha)));
            assert!(residual > s.tolerance && residual < QUADRATIC_REGION, "{residual:e}");
            let start = Convergence { converged: false, residual, iterations: 0 };
            let sol = s.lagged_tip(&prob, &off, start, lin).unwrap_or_else(|_| panic!("{pass:?}: not lagged"));
            assert!(sol.convergence.converged && sol.convergence.iterations >= 1);
            assert!((sol.tip.position - root.shape.tip_position()).amax() < 1e-15);
            assert!(sol.linearised_offset > 5e-8 && sol.linearised_offset < 2e-7, "{}", sol.linearised_offset);
            assert_eq!(sol.stability.stable, root.stability.stable);
            let bound = 10.0 * sol.linearised_offset;
            assert!((sol.stability.measure - root.stability.measure).abs() < bound);
            for (a, b) in root.dalpha_dtip.iter().zip(&sol.dalpha_dtip) {
                assert!((a - b).abs() < bound);
            }
            assert_eq!(sol.dalpha_dbeta.is_empty(), pass == Pass::Tip);
        }
    }
}
