//! Path dependence: quasi-static sweeps of one actuator input with branch continuation,
//! fold detection, snapping and hysteresis (bending-and-torsion model, any number of tubes).
//!
//! Each step predicts the tip angles from the previous equilibrium (δψ_tip = J⁻¹ δα), corrects
//! with Newton and accepts the result if it converged, is stable and lies on the same branch
//! (within `branch_jump` of the prediction). Otherwise the fold is bracketed and bisected on the
//! input to `fold_tolerance`; the robot then snaps to the stable equilibrium just past the fold
//! that is nearest (max-norm of tip angles) to the state at the fold, and the sweep goes on
//! from there. Each snap is reported with the energy released.

use super::config::Configuration;
use super::equilibrium::Equilibrium;
use super::torsion::{Problem, SearchRange, TorsionSolver};
use super::tube::Robot;
use crate::error::{Error, Result};
use crate::math::max_abs_diff;

/// The actuator input a sweep drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "tube")]
pub enum Input {
    /// Rotation α_i of tube i [rad].
    Alpha(usize),
    /// Base position β_i of tube i [m].
    Beta(usize),
}

impl Input {
    /// The configuration with this input set to `v`.
    pub fn apply(&self, base: &Configuration, v: f64) -> Configuration {
        let mut c = base.clone();
        match *self {
            Input::Alpha(i) => c.alpha[i] = v,
            Input::Beta(i) => c.beta[i] = v,
        }
        c
    }

    /// The input's current value in `cfg`.
    pub fn value(&self, cfg: &Configuration) -> f64 {
        match *self {
            Input::Alpha(i) => cfg.alpha[i],
            Input::Beta(i) => cfg.beta[i],
        }
    }
}

/// A snap: the branch disappeared at a fold and the robot jumped to another stable equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Snap {
    /// Input value at the fold (last value where the old branch exists) [rad or m].
    pub at: f64,
    /// Bracket width of the fold location [rad or m].
    pub bracket: f64,
    /// Equilibrium at the fold, before the jump.
    pub before: Equilibrium,
    /// Equilibrium just after the jump.
    pub after: Equilibrium,
    /// Energy released E_before − E_after [J].
    pub energy_released: f64,
}

/// One step of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepStep {
    /// Input value [rad or m].
    pub value: f64,
    /// The equilibrium the robot is in after this step.
    pub equilibrium: Equilibrium,
    /// Index into [`Sweep::snaps`] if the robot snapped during this step.
    pub snap: Option<usize>,
}

/// A whole sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The swept input.
    pub input: Input,
    /// Steps in sweep order.
    pub steps: Vec<SweepStep>,
    /// Snaps in sweep order.
    pub snaps: Vec<Snap>,
}

/// Tuning of the continuation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Continuation {
    /// The numerical solver.
    pub solver: TorsionSolver,
    /// Largest accepted distance between predicted and corrected tip angles [rad].
    pub branch_jump: f64,
    /// Fold location tolerance on the input [rad or m].
    pub fold_tolerance: f64,
    /// Where to look for the branch to snap to.
    pub search: SearchRange,
}

impl Default for Continuation {
    fn default() -> Self {
        Continuation { solver: TorsionSolver::default(), branch_jump: 0.5, fold_tolerance: 1e-7, search: SearchRange::default() }
    }
}

impl Continuation {
    /// Continues the branch from equilibrium tip angles `x` at `from` to `to`; `Some` only if
    /// the result is converged, stable and on the same branch.
    fn step(&self, robot: &Robot, base: &Configuration, input: Input, from: (f64, &Equilibrium), to: f64) -> Option<Equilibrium> {
        let cfg_from = input.apply(base, from.0);
        let cfg_to = input.apply(base, to);
        let p_to = Problem::new(robot, &cfg_to).ok()?;
        let guess = match input {
            Input::Alpha(_) => TorsionSolver::predict_from(from.1, &cfg_from.alpha, &cfg_to),
            Input::Beta(_) => from.1.tip_angles.clone(),
        };
        let eq = self.solver.solve_from(&p_to, &guess);
        let jump = max_abs_diff(&eq.tip_angles, &guess);
        (eq.convergence.converged && jump <= self.branch_jump && eq.stability.stable).then_some(eq)
    }

    /// Sweeps `input` through `values` starting from the stable equilibrium `start` at
    /// `values[0]` (use [`Self::start`] to pick one).
    pub fn sweep(&self, robot: &Robot, base: &Configuration, input: Input, values: &[f64], start: Equilibrium) -> Result<Sweep> {
        self.sweep_with_progress(robot, base, input, values, start, &|_| {})
    }

    /// [`Self::sweep`], calling `progress(steps done)` after every step.
    pub fn sweep_with_progress(
        &self,
        robot: &Robot,
        base: &Configuration,
        input: Input,
        values: &[f64],
        start: Equilibrium,
        progress: &dyn Fn(usize),
    ) -> Result<Sweep> {
        let mut steps = vec![SweepStep { value: values[0], equilibrium: start, snap: None }];
        let mut snaps = Vec::new();
        for &v in &values[1..] {
            let prev = steps.last().unwrap();
            let (mut v0, mut eq0) = (prev.value, prev.equilibrium.clone());
            let mut snap_idx = None;
            // Usually one iteration; more only if several folds lie within one step.
            let mut guard = 0;
            let eq = loop {
                guard += 1;
                if let Some(eq) = self.step(robot, base, input, (v0, &eq0), v) {
                    break eq;
                }
                if guard > 8 {
                    return Err(Error::NotApplicable {
                        model: "sweep",
                        reason: format!("continuation failed near input value {v} (more than 8 folds in one step)"),
                    });
                }
                // Bisect the fold on [lo, hi].
                let (mut lo, mut hi) = (v0, v);
                let mut eqlo = eq0.clone();
                while (hi - lo).abs() > self.fold_tolerance {
                    let mid = 0.5 * (lo + hi);
                    match self.step(robot, base, input, (lo, &eqlo), mid) {
                        Some(e) => {
                            lo = mid;
                            eqlo = e;
                        }
                        None => hi = mid,
                    }
                }
                let after = self.snap_target(robot, base, input, hi, &eqlo.tip_angles)?;
                let snap = Snap {
                    at: lo,
                    bracket: (hi - lo).abs(),
                    energy_released: eqlo.energy - after.energy,
                    before: eqlo,
                    after: after.clone(),
                };
                snaps.push(snap);
                snap_idx = Some(snaps.len() - 1);
                v0 = hi;
                eq0 = after;
                if v0 == v {
                    break eq0.clone();
                }
            };
            steps.push(SweepStep { value: v, equilibrium: eq, snap: snap_idx });
            progress(steps.len());
        }
        Ok(Sweep { input, steps, snaps })
    }

    /// The stable equilibrium at input `v` nearest (max-norm of tip angles) to `x`.
    fn snap_target(&self, robot: &Robot, base: &Configuration, input: Input, v: f64, x: &[f64]) -> Result<Equilibrium> {
        let cfg = input.apply(base, v);
        let prob = Problem::new(robot, &cfg)?;
        let (eqs, _) = self.solver.equilibria(&prob, &self.search);
        eqs.into_iter()
            .filter(|e| e.stability.stable)
            .min_by(|a, b| max_abs_diff(&a.tip_angles, x).partial_cmp(&max_abs_diff(&b.tip_angles, x)).unwrap())
            .ok_or_else(|| Error::NotApplicable {
                model: "sweep",
                reason: format!("no stable equilibrium found after the fold at input value {v}"),
            })
    }

    /// The stable equilibrium to start a sweep from: continued from the torsionally rigid
    /// guess, else the lowest-energy stable equilibrium of the search.
    pub fn start(&self, robot: &Robot, cfg: &Configuration) -> Result<Equilibrium> {
        let prob = Problem::new(robot, cfg)?;
        let eq = self.solver.solve_from(&prob, &TorsionSolver::rigid_guess(cfg));
        if eq.convergence.converged && eq.stability.stable {
            return Ok(eq);
        }
        let (eqs, _) = self.solver.equilibria(&prob, &self.search);
        eqs.into_iter().find(|e| e.stability.stable).ok_or_else(|| Error::NotApplicable {
            model: "sweep",
            reason: "no stable equilibrium at the start of the sweep".into(),
        })
    }
}


/// Values from `from` to `to` in steps of `step`, and back again if `back` (the end point is
/// always included).
pub fn ramp(from: f64, to: f64, step: f64, back: bool) -> Vec<f64> {
    let n = ((to - from) / step).abs().round().max(1.0) as usize;
    let mut v: Vec<f64> = (0..=n).map(|k| from + (to - from) * k as f64 / n as f64).collect();
    if back {
        let rev: Vec<f64> = v.iter().rev().skip(1).cloned().collect();
        v.extend(rev);
    }
    v
}

/// Design check for any number of tubes: rotates tube `i` through a full turn (and back) from
/// `cfg` and reports the smallest stability measure det ∂α/∂ψ_tip met on the branch (including
/// the states at folds, where it tends to 0) and the number of snaps.
pub fn rotation_check(c: &Continuation, robot: &Robot, cfg: &Configuration, i: usize, steps: usize) -> Result<(f64, usize)> {
    let input = Input::Alpha(i);
    let a0 = cfg.alpha[i];
    let values = ramp(a0, a0 + 2.0 * std::f64::consts::PI, 2.0 * std::f64::consts::PI / steps as f64, true);
    let start = c.start(robot, cfg)?;
    let sw = c.sweep(robot, cfg, input, &values, start)?;
    // The states at the folds (just before each snap) belong to the branch too.
    let min = sw
        .steps
        .iter()
        .map(|s| &s.equilibrium)
        .chain(sw.snaps.iter().map(|s| &s.before))
        .map(|e| e.stability.min_measure)
        .fold(f64::INFINITY, f64::min);
    Ok((min, sw.snaps.len()))
}
