//! Continuation of the bending-and-torsion model along a sweep of one input: predict, correct,
//! and where the branch ends, bisect the fold and snap to the nearest stable equilibrium.

use super::input::Input;
use crate::branch::{Followed, Follower};
use crate::equilibrium::Equilibrium;
use crate::error::{Error, Result};
use crate::math::max_abs_diff;
use crate::models::bending_torsion::{rigid_guess, Problem, SearchRange, ShootingSolver};
use crate::robot::{Configuration, Robot};

/// Folds allowed within one sweep step before the continuation gives up.
const MAX_FOLDS_PER_STEP: usize = 8;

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
    pub solver: ShootingSolver,
    /// Largest accepted distance between predicted and corrected tip angles [rad].
    pub branch_jump: f64,
    /// Fold location tolerance on the input [rad or m].
    pub fold_tolerance: f64,
    /// Where to look for the branch to snap to.
    pub search: SearchRange,
}

impl Default for Continuation {
    fn default() -> Self {
        Continuation {
            solver: ShootingSolver::default(),
            branch_jump: 0.5,
            fold_tolerance: 1e-7,
            search: SearchRange::default(),
        }
    }
}

impl Continuation {
    /// The branch follower of this continuation.
    fn follower(&self) -> Follower {
        Follower { solver: self.solver, max_jump: self.branch_jump }
    }

    /// Continues the branch from equilibrium `from.1` at input `from.0` to input `to`; `Some`
    /// only if the result is on the same branch (see [`Follower::correct`]).
    fn step(
        &self,
        robot: &Robot,
        base: &Configuration,
        input: Input,
        from: (f64, &Equilibrium),
        to: f64,
    ) -> Option<Equilibrium> {
        let cfg_from = input.apply(base, from.0);
        let cfg_to = input.apply(base, to);
        let p_to = Problem::new(robot, &cfg_to).ok()?;
        self.follower().follow(&p_to, &cfg_from, from.1).continued()
    }

    /// Sweeps `input` through `values` starting from the stable equilibrium `start` at
    /// `values[0]` (use [`Self::start`] to pick one).
    pub fn sweep(
        &self,
        robot: &Robot,
        base: &Configuration,
        input: Input,
        values: &[f64],
        start: Equilibrium,
    ) -> Result<Sweep> {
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
            let prev = &steps[steps.len() - 1];
            let (eq, new_snaps) = self.advance(robot, base, input, (prev.value, &prev.equilibrium), v)?;
            let had = snaps.len();
            snaps.extend(new_snaps);
            let snap = (snaps.len() > had).then(|| snaps.len() - 1);
            steps.push(SweepStep { value: v, equilibrium: eq, snap });
            progress(steps.len());
        }
        Ok(Sweep { input, steps, snaps })
    }

    /// One step of a sweep: from the stable equilibrium `from.1` at input `from.0` to input `v`.
    /// Returns the equilibrium at `v` and the snaps on the way (usually none; one per fold
    /// crossed).
    pub fn advance(
        &self,
        robot: &Robot,
        base: &Configuration,
        input: Input,
        from: (f64, &Equilibrium),
        v: f64,
    ) -> Result<(Equilibrium, Vec<Snap>)> {
        let (mut v0, mut eq0) = (from.0, from.1.clone());
        let mut snaps = Vec::new();
        // Usually one iteration; more only if several folds lie within one step.
        loop {
            if let Some(eq) = self.step(robot, base, input, (v0, &eq0), v) {
                return Ok((eq, snaps));
            }
            if snaps.len() >= MAX_FOLDS_PER_STEP {
                return Err(Error::Continuation {
                    at: v,
                    reason: format!("more than {MAX_FOLDS_PER_STEP} folds in one step"),
                });
            }
            // Bisect the fold on [lo, hi] (until the bracket is below the tolerance or cannot
            // shrink in floating point).
            let (mut lo, mut hi) = (v0, v);
            let mut eqlo = eq0.clone();
            while (hi - lo).abs() > self.fold_tolerance {
                let mid = 0.5 * (lo + hi);
                if mid == lo || mid == hi {
                    break;
                }
                match self.step(robot, base, input, (lo, &eqlo), mid) {
                    Some(e) => {
                        lo = mid;
                        eqlo = e;
                    }
                    None => hi = mid,
                }
            }
            let after = self.snap_target(robot, base, input, hi, &eqlo.tip_angles)?;
            snaps.push(Snap {
                at: lo,
                bracket: (hi - lo).abs(),
                energy_released: eqlo.energy - after.energy,
                before: eqlo,
                after: after.clone(),
            });
            v0 = hi;
            eq0 = after;
            if v0 == v {
                return Ok((eq0, snaps));
            }
        }
    }

    /// The stable equilibrium at input `v` nearest (max-norm of tip angles) to `x`.
    fn snap_target(&self, robot: &Robot, base: &Configuration, input: Input, v: f64, x: &[f64]) -> Result<Equilibrium> {
        let cfg = input.apply(base, v);
        let prob = Problem::new(robot, &cfg)?;
        let (eqs, _) = self.solver.equilibria(&prob, &self.search);
        eqs.into_iter()
            .filter(|e| e.stability.stable)
            .min_by(|a, b| max_abs_diff(&a.tip_angles, x).total_cmp(&max_abs_diff(&b.tip_angles, x)))
            .ok_or_else(|| Error::Continuation { at: v, reason: "no stable equilibrium found after the fold".into() })
    }

    /// The stable equilibrium to start a sweep from: continued from the torsionally rigid
    /// guess, else the lowest-energy stable equilibrium of the search.
    pub fn start(&self, robot: &Robot, cfg: &Configuration) -> Result<Equilibrium> {
        let prob = Problem::new(robot, cfg)?;
        let rigid = Follower { max_jump: f64::INFINITY, ..self.follower() };
        if let Followed::Continued(eq) = rigid.correct(&prob, &rigid_guess(cfg)) {
            return Ok(eq);
        }
        let (eqs, _) = self.solver.equilibria(&prob, &self.search);
        eqs.into_iter().find(|e| e.stability.stable).ok_or_else(|| Error::Continuation {
            at: f64::NAN,
            reason: "no stable equilibrium at the start of the sweep".into(),
        })
    }
}
