//! Newton on the loaded model's unknowns (tip frame and tip angles), the equilibrium with its
//! stability, and a continuation in the load when a direct start does not converge.

use super::loads::Loads;
use super::sensitivity::{Sensitivities, TipSensitivity};
use super::shooting::{self, shoot, LoadedShot, Pass};
use crate::equilibrium::{Convergence, Equilibrium, Stability};
use crate::error::Result;
use crate::math::newton::{max_abs, Damped, Evaluated};
use crate::models::bending_torsion::{Problem, ShootingSolver};
use crate::models::{Method, ModelKind};
use crate::rod::SectionLoad;
use crate::tolerance::QUADRATIC_REGION;

/// Quasi-Newton (chord and Broyden) steps at most before Newton's, each a pass without tangents:
/// from a first-order prediction along a list, four to six reach the tolerance.
const CHORD_STEPS: usize = 6;
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};

/// Smallest load increment of [`LoadedSolver::solve_ramped`] (fraction of the load).
const MIN_LOAD_STEP: f64 = 1.0 / 1024.0;

/// Most solves one [`LoadedSolver::solve_ramped`] continuation may take (accepted or not).
const MAX_RAMP_SOLVES: usize = 48;

/// The unknowns of the loaded model: the world tip frame R(ℓ) (the Bishop frame at the distal
/// tip) and each tube's angle ψ_i at its own tip \[rad\]. Also the warm start of the next solve.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedStart {
    /// R(ℓ), columns x, y, tangent in the world (plate) frame.
    pub tip_frame: Matrix3<f64>,
    /// ψ_i(tip_i) \[rad\].
    pub tip_angles: Vec<f64>,
    /// ∂residual/∂(w, ψ_tip) of the equilibrium this start was predicted from
    /// ([`TipSensitivity::predict`]): the solve first takes quasi-Newton steps from it on passes
    /// without tangents, and Newton's steps where they do not settle. `None`: Newton's steps.
    pub chord: Option<DMatrix<f64>>,
}

impl LoadedStart {
    /// The unknowns of an unloaded equilibrium (any model with a shape).
    pub fn from_equilibrium(eq: &Equilibrium) -> LoadedStart {
        LoadedStart { tip_frame: eq.shape.tip_frame(), tip_angles: eq.tip_angles.clone(), chord: None }
    }

    /// This start moved by a Newton-space step δ = (w, δψ_tip): R(ℓ) exp(ŵ), ψ_tip + δψ_tip.
    pub fn moved(&self, delta: &[f64]) -> LoadedStart {
        let w = Vector3::new(delta[0], delta[1], delta[2]);
        let tip_frame = self.tip_frame * Rotation3::new(w).into_inner();
        let tip_angles = self.tip_angles.iter().zip(&delta[3..]).map(|(a, d)| a + d).collect();
        LoadedStart { tip_frame, tip_angles, chord: None }
    }
}

/// An equilibrium of the loaded model.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedEquilibrium {
    /// Shape (world frame), elastic energy, stability (det D, conjugate-point test), convergence
    /// (max residual \[rad\]).
    pub equilibrium: Equilibrium,
    /// The solved unknowns (warm start of a neighbouring solve).
    pub start: LoadedStart,
    /// Force the plate exerts on the robot \[N\] (world); −(F + ∫f) by the force balance.
    pub base_force: Vector3<f64>,
    /// Moment the plate exerts on the robot about the plate's origin [N·m] (world).
    pub base_moment: Vector3<f64>,
    /// The loads it was solved for.
    pub loads: Loads,
    /// Tip Jacobian, compliance and the unknowns' sensitivities.
    pub sensitivity: TipSensitivity,
}

/// The loaded model's solver: the step, integrator (RK6, RK4 or RK8), tolerance and iteration limit
/// of a [`ShootingSolver`] (residuals in rad: rotation at the plate and actuator angles), and
/// what its equilibria's sensitivities carry.
///
/// ```
/// use cannula_core::models::loaded::LoadedStart;
/// use cannula_core::prelude::*;
///
/// let (robot, cfg) = cannula_core::catalogue::three_tube();
/// let prob = Problem::new(&robot, &cfg)?;
/// let free = ShootingSolver::default().solve_from(&prob, &cfg.alpha);
/// // 0.1 N along +x at the tip [N], from the unloaded equilibrium.
/// let push = Loads::tip_force(3, nalgebra::Vector3::new(0.1, 0.0, 0.0));
/// let start = LoadedStart::from_equilibrium(&free);
/// let e = LoadedSolver::default().solve_ramped(&prob, &push, (&Loads::none(3), &start))?;
/// assert!(e.equilibrium.convergence.converged && e.equilibrium.stability.stable);
/// assert!(e.equilibrium.shape.tip_position().x > free.shape.tip_position().x);
/// // ∂(tip position)/∂F [m/N] is symmetric positive definite at a stable equilibrium.
/// let c = e.sensitivity.position_compliance().expect("asked for by default");
/// assert!((c - c.transpose()).amax() < 1e-6 * c.amax() && c[(0, 0)] > 0.0);
/// # Ok::<(), cannula_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoadedSolver {
    /// Step, tolerance and iteration limit.
    pub shooting: ShootingSolver,
    /// The tip Jacobian and the compliance (default), or the Jacobian alone.
    pub sensitivities: Sensitivities,
}

impl LoadedSolver {
    /// One pass at `start`.
    fn shot(&self, prob: &Problem, secs: &[SectionLoad], loads: &Loads, x: &LoadedStart, pass: Pass) -> LoadedShot {
        shoot(prob, secs, loads, &self.shooting, (&x.tip_frame, &x.tip_angles), pass)
    }

    /// The solver of `shooting` with the default (full) sensitivities.
    pub fn of(shooting: ShootingSolver) -> LoadedSolver {
        LoadedSolver { shooting, sensitivities: Sensitivities::default() }
    }

    /// This solver with `sensitivities`.
    pub fn returning(self, sensitivities: Sensitivities) -> LoadedSolver {
        LoadedSolver { sensitivities, ..self }
    }

    /// Damped Newton from `start` for `loads` (validated here). Always returns an equilibrium
    /// when the inputs are valid; check `convergence.converged` and `stability.stable`.
    pub fn solve(&self, prob: &Problem, loads: &Loads, start: &LoadedStart) -> Result<LoadedEquilibrium> {
        loads.validate(prob.robot)?;
        let secs = SectionLoad::all(&prob.sections, prob.robot.len(), loads);
        let (x, shot, convergence) = self.newton(prob, &secs, loads, start, self.shooting.max_iterations, true);
        Ok(self.equilibrium(prob, &secs, loads, x, convergence, shot))
    }

    /// Newton only, at most `max_iterations` steps (no shape, stability or sensitivities): the
    /// screening pass of a search. `Some` with the unknowns if it converged.
    pub fn converge(
        &self,
        prob: &Problem,
        loads: &Loads,
        start: &LoadedStart,
        max_iterations: usize,
    ) -> Result<Option<LoadedStart>> {
        loads.validate(prob.robot)?;
        let secs = SectionLoad::all(&prob.sections, prob.robot.len(), loads);
        let (x, _, c) = self.newton(prob, &secs, loads, start, max_iterations, false);
        Ok(c.converged.then_some(x))
    }

    /// Damped Newton with a backtracking line search on the max-norm of the plate residuals.
    /// With `full`, a full step inside the quadratic region runs the equilibrium's pass (the
    /// sensitivities and the shape): the converging pass doubles as the final one, as in the
    /// unloaded solver. Returns the iterate, the pass there and the report.
    fn newton(
        &self,
        prob: &Problem,
        secs: &[SectionLoad],
        loads: &Loads,
        start: &LoadedStart,
        max_iterations: usize,
        full: bool,
    ) -> (LoadedStart, LoadedShot, Convergence) {
        let newton = |x: &LoadedStart| self.shot(prob, secs, loads, x, Pass::Newton);
        let last = Pass::Equilibrium(self.sensitivities);
        let tolerance = self.shooting.tolerance;
        // A predicted start: chord steps first; settled, the equilibrium pass there is the last.
        let (begin, chords) = match full.then(|| self.chord(prob, secs, loads, start)).flatten() {
            Some((x, k, true)) => {
                let shot = self.shot(prob, secs, loads, &x, last);
                let residual = max_abs(&shot.residual());
                if residual < tolerance && trace_positive(&x, &shot) {
                    return (x, shot, Convergence { converged: true, residual, iterations: k });
                }
                ((x, shot), k)
            }
            Some((x, k, false)) => {
                let shot = newton(&x);
                ((x, shot), k)
            }
            None => ((start.clone(), newton(start)), 0),
        };
        let damped = Damped { tolerance, max_iterations: max_iterations.saturating_sub(chords) };
        let (x, shot, c) = damped.solve(
            begin,
            |x, step, lambda, res| {
                let xn = x.moved((-step * lambda).as_slice());
                let sn = if full && res < QUADRATIC_REGION && lambda == 1.0 {
                    self.shot(prob, secs, loads, &xn, last)
                } else {
                    newton(&xn)
                };
                (xn, sn)
            },
            |_, _, _| false,
        );
        // A rotation residual also vanishes at R(0) = a half turn: not a solution.
        let upright = shot.residual.len() >= 3 && trace_positive(&x, &shot);
        (x, shot, Convergence { converged: c.converged && upright, iterations: c.iterations + chords, ..c })
    }

    /// Quasi-Newton steps from a start that carries the Newton matrix of the equilibrium it was
    /// predicted from: each step solves with the matrix, each pass carries the state alone, and
    /// Broyden's update corrects the matrix by the residual change the step met (the rate of
    /// convergence becomes superlinear where a fixed chord matrix would contract by a constant
    /// factor), as long as the residual at least halves (at most [`CHORD_STEPS`]). Returns the
    /// last iterate, the steps taken and whether its residual is below the tolerance; `None`
    /// without a matrix.
    fn chord(
        &self,
        prob: &Problem,
        secs: &[SectionLoad],
        loads: &Loads,
        start: &LoadedStart,
    ) -> Option<(LoadedStart, usize, bool)> {
        let mut j = start.chord.as_ref().filter(|j| j.nrows() == 3 + start.tip_angles.len())?.clone();
        let residual = |x: &LoadedStart| {
            DVector::from_vec(shooting::residual(prob, secs, loads, &self.shooting, (&x.tip_frame, &x.tip_angles)))
        };
        // (The iterates, and the equilibrium's start, carry no matrix: the next prediction sets it.)
        let mut x = LoadedStart { chord: None, ..start.clone() };
        let mut r = residual(&x);
        let mut res = max_abs(&r);
        for k in 0..CHORD_STEPS {
            if res < self.shooting.tolerance {
                return Some((x, k, true));
            }
            let Some(step) = j.clone().lu().solve(&r) else { return Some((x, k, false)) };
            let xn = x.moved((-&step).as_slice());
            let rn = residual(&xn);
            let resn = max_abs(&rn);
            // (A NaN residual is no progress either.)
            if resn.is_nan() || resn > 0.5 * res {
                return Some((x, k, false));
            }
            // Broyden: J += (Δr − J Δx) Δxᵀ / |Δx|², Δx = −step (J Δx = −r, so Δr − J Δx = rn).
            let dx2 = step.norm_squared();
            if dx2 > 0.0 {
                j -= &rn * step.transpose() / dx2;
            }
            (x, r, res) = (xn, rn, resn);
        }
        Some((x, CHORD_STEPS, res < self.shooting.tolerance))
    }

    /// The equilibrium at converged unknowns `x`: shape, stability and sensitivities (from
    /// `shot`, the pass at `x`, where it carries them).
    fn equilibrium(
        &self,
        prob: &Problem,
        secs: &[SectionLoad],
        loads: &Loads,
        x: LoadedStart,
        convergence: Convergence,
        shot: LoadedShot,
    ) -> LoadedEquilibrium {
        let full = if shot.shape.is_some() {
            shot
        } else {
            self.shot(prob, secs, loads, &x, Pass::Equilibrium(self.sensitivities))
        };
        let det = full.jacobian.determinant();
        let stable = det > 0.0 && full.min_det > 0.0;
        let sensitivity = TipSensitivity::new(&full, prob.robot.len());
        let shape = full.shape.unwrap_or_else(|| unreachable!("a pass with the shape carries one"));
        LoadedEquilibrium {
            equilibrium: Equilibrium {
                model: ModelKind::BendingTorsion,
                method: Method::LoadedShooting,
                shape,
                energy: full.energy,
                tip_angles: x.tip_angles.clone(),
                base_twist_rate: full.dpsi0,
                stability: Stability { stable, measure: det, min_measure: full.min_det.min(det) },
                convergence,
                dalpha_dtip: Vec::new(),
                dalpha_dbeta: Vec::new(),
            },
            start: x,
            base_force: -full.base_wrench.0,
            base_moment: -full.base_wrench.1,
            loads: loads.clone(),
            sensitivity,
        }
    }

    /// Solves for `loads` starting from `start`, a solution for `from` (e.g. the unloaded
    /// equilibrium with `from` = no load): a direct start first, else a continuation in the load
    /// parameter t ∈ [0, 1] (loads = from + t (loads − from)) with the tangent predictor and
    /// adaptive steps (at most 48 solves). Returns the last
    /// equilibrium reached (unconverged if the continuation stalled: check
    /// `convergence.converged`). The continuation's predictor is the compliance, so its
    /// equilibria carry it whatever the solver's [`Sensitivities`].
    pub fn solve_ramped(
        &self,
        prob: &Problem,
        loads: &Loads,
        from: (&Loads, &LoadedStart),
    ) -> Result<LoadedEquilibrium> {
        let direct = self.solve(prob, loads, from.1)?;
        if direct.equilibrium.convergence.converged {
            return Ok(direct);
        }
        let blend = |t: f64| -> Loads {
            let d = |a: &Vector3<f64>, b: &Vector3<f64>| a + (b - a) * t;
            Loads {
                tip_force: d(&from.0.tip_force, &loads.tip_force),
                tip_moment: d(&from.0.tip_moment, &loads.tip_moment),
                distributed: from.0.distributed.iter().zip(&loads.distributed).map(|(a, b)| d(a, b)).collect(),
            }
        };
        let full = self.returning(Sensitivities::Full);
        let mut current = full.solve(prob, from.0, from.1)?;
        if !current.equilibrium.convergence.converged {
            return Ok(direct);
        }
        let (mut t, mut dt): (f64, f64) = (0.0, 0.25);
        let mut solves = 0;
        while t < 1.0 {
            solves += 1;
            let tn = (t + dt).min(1.0);
            let target = blend(tn);
            let guess = current.sensitivity.predict_loads(&current.start, &current.loads, &target);
            let next = full.solve(prob, &target, &guess)?;
            if next.equilibrium.convergence.converged {
                (t, current) = (tn, next);
                dt *= 1.5;
            } else if dt > MIN_LOAD_STEP && solves < MAX_RAMP_SOLVES {
                dt *= 0.5;
            } else {
                return Ok(next);
            }
        }
        Ok(current)
    }
}

impl Evaluated for LoadedShot {
    fn residual(&self) -> DVector<f64> {
        DVector::from_column_slice(&self.residual)
    }

    fn jacobian(&self) -> &DMatrix<f64> {
        &self.jacobian
    }
}

/// R(0) is near the identity rather than a half turn (tr R(0) > 0): the pass carries R(0) only
/// implicitly, so it is recovered from the tip frame and the tip frame relative to the plate.
fn trace_positive(x: &LoadedStart, shot: &LoadedShot) -> bool {
    // tip_frame (plate frame) = R(0)ᵀ R(ℓ) ⇒ R(0) = R(ℓ) tip_frameᵀ.
    (x.tip_frame * shot.tip_frame.transpose()).trace() > 0.0
}

impl LoadedEquilibrium {
    /// Work of the tip force and the distributed forces from the straight, unloaded reference
    /// (p = 0 at the plate): F·p(ℓ) + ∫ f(s)·p(s) ds \[J\] (trapezoid on the shape's nodes). The
    /// tip moment is left out: a dead moment has no potential.
    pub fn load_work(&self) -> f64 {
        let sh = &self.equilibrium.shape;
        let mut w = self.loads.tip_force.dot(&sh.tip_position());
        for k in 1..sh.s.len() {
            let h = sh.s[k] - sh.s[k - 1];
            let f = self.loads.line_force(&sh.tube_tips, 0.5 * (sh.s[k] + sh.s[k - 1]));
            w += 0.5 * h * f.dot(&(sh.position[k] + sh.position[k - 1]));
        }
        w
    }

    /// Total potential energy: stored elastic energy − [`Self::load_work`] \[J\].
    pub fn potential_energy(&self) -> f64 {
        self.equilibrium.energy - self.load_work()
    }
}
