//! Continuation of the bending-and-torsion model along a sweep of one input: predict, correct,
//! and where the branch ends, bisect the fold and snap to the nearest stable equilibrium.

use super::input::Input;
use crate::branch::{Followed, Follower};
use crate::equilibrium::Equilibrium;
use crate::error::{Error, Result};
use crate::models::bending_torsion::{rigid_guess, Problem, SearchRange, ShootingSolver};
use crate::robot::{Configuration, Robot};
use crate::tolerance::BRANCH_JUMP;

/// Folds allowed within one sweep step before the continuation gives up.
const MAX_FOLDS_PER_STEP: usize = 8;

/// A snap: the branch disappeared at a fold and the robot jumped to another stable equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Snap<S = Equilibrium> {
    /// Input value at the fold (last value where the old branch exists) [rad or m].
    pub at: f64,
    /// Bracket width of the fold location [rad or m].
    pub bracket: f64,
    /// Equilibrium at the fold, before the jump.
    pub before: S,
    /// Equilibrium just after the jump.
    pub after: S,
    /// Energy released E_before − E_after \[J\].
    pub energy_released: f64,
}

/// One step of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepStep<S = Equilibrium> {
    /// Input value [rad or m].
    pub value: f64,
    /// The equilibrium the robot is in after this step.
    pub equilibrium: S,
    /// Index into [`Sweep::snaps`] if the robot snapped during this step.
    pub snap: Option<usize>,
}

/// A whole sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep<S = Equilibrium, I = Input> {
    /// The swept input.
    pub input: I,
    /// Steps in sweep order.
    pub steps: Vec<SweepStep<S>>,
    /// Snaps in sweep order.
    pub snaps: Vec<Snap<S>>,
}

/// Tuning of the continuation.
///
/// ```
/// use cannula_core::prelude::*;
///
/// let (robot, base) = cannula_core::catalogue::cross_check();
/// let c = Continuation::default();
/// // Turn the inner tube from 0 to 90° in 1° steps [rad].
/// let values: Vec<f64> = (0..=90).map(|d| f64::from(d).to_radians()).collect();
/// let input = Input::Alpha(1);
/// let start = c.start(&robot, &input.apply(&base, values[0]))?;
/// let sweep = c.sweep(&robot, &base, input, &values, start)?;
/// assert_eq!(sweep.steps.len(), 91);
/// // This design is snap-free: one stable branch all the way.
/// assert!(sweep.snaps.is_empty() && sweep.steps.iter().all(|s| s.equilibrium.stability.stable));
/// # Ok::<(), cannula_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Continuation {
    /// The numerical solver.
    pub solver: ShootingSolver,
    /// Largest accepted distance between predicted and corrected tip angles \[rad\].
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
            branch_jump: BRANCH_JUMP,
            fold_tolerance: 1e-7,
            search: SearchRange::default(),
        }
    }
}

impl Continuation {
    /// The branch follower of this continuation.
    fn follower(&self) -> Follower {
        Follower { solver: self.solver, branch_jump: self.branch_jump }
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
        sweep_branch(&Unloaded { c: self, robot, base, input }, input, values, start, self.fold_tolerance, progress)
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
        advance(&Unloaded { c: self, robot, base, input }, from, v, self.fold_tolerance)
    }

    /// The stable equilibrium at input `v` nearest (max-norm of tip angles) to `x`.
    fn snap_target(&self, robot: &Robot, base: &Configuration, input: Input, v: f64, x: &[f64]) -> Result<Equilibrium> {
        let cfg = input.apply(base, v);
        let prob = Problem::new(robot, &cfg)?;
        self.solver
            .nearest_stable(&prob, &self.search, Some(x))
            .ok_or_else(|| Error::Continuation { at: v, reason: "no stable equilibrium found after the fold".into() })
    }

    /// The stable equilibrium to start a sweep from: continued from the torsionally rigid
    /// guess, else the lowest-energy stable equilibrium of the search.
    pub fn start(&self, robot: &Robot, cfg: &Configuration) -> Result<Equilibrium> {
        let prob = Problem::new(robot, cfg)?;
        let rigid = Follower { branch_jump: f64::INFINITY, ..self.follower() };
        if let Followed::Continued(eq) = rigid.correct(&prob, &rigid_guess(robot, cfg)) {
            return Ok(eq);
        }
        let (eqs, _) = self.solver.equilibria(&prob, &self.search);
        eqs.into_iter().find(|e| e.stability.stable).ok_or_else(|| Error::NoStableStart {
            reason: "neither the torsionally rigid guess nor the search reaches a stable equilibrium".into(),
        })
    }
}

/// A family of equilibria that a sweep follows: how to continue a state to another input value,
/// and where to land after a fold. Implemented for the unloaded model here and for the loaded
/// model in `models::loaded`.
pub trait Sweepable {
    /// One equilibrium with everything needed to continue from it.
    type State: Clone;
    /// Continues `from.1` at input `from.0` to input `to`; `Some` only on the same stable branch.
    fn step(&self, from: (f64, &Self::State), to: f64) -> Option<Self::State>;
    /// The stable equilibrium at input `v` nearest to `near` (after a fold).
    fn snap_target(&self, v: f64, near: &Self::State) -> Result<Self::State>;
    /// The energy whose drop a snap releases \[J\].
    fn energy(state: &Self::State) -> f64;
    /// How far apart two states are: the max-norm of their tip angles' difference \[rad\].
    fn distance(a: &Self::State, b: &Self::State) -> f64;
}

/// Sweeps `branch` through `values` from `start` at `values[0]`, calling `progress(steps done)`.
pub fn sweep_branch<B: Sweepable, I>(
    branch: &B,
    input: I,
    values: &[f64],
    start: B::State,
    fold_tolerance: f64,
    progress: &dyn Fn(usize),
) -> Result<Sweep<B::State, I>> {
    let mut steps = vec![SweepStep { value: values[0], equilibrium: start, snap: None }];
    let mut snaps = Vec::new();
    for &v in &values[1..] {
        let prev = &steps[steps.len() - 1];
        let (eq, new_snaps) = advance(branch, (prev.value, &prev.equilibrium), v, fold_tolerance)?;
        let had = snaps.len();
        snaps.extend(new_snaps);
        let snap = (snaps.len() > had).then(|| snaps.len() - 1);
        steps.push(SweepStep { value: v, equilibrium: eq, snap });
        progress(steps.len());
    }
    Ok(Sweep { input, steps, snaps })
}

/// The state reached by one sweep step and the snaps on the way.
pub type Advanced<S> = (S, Vec<Snap<S>>);

/// One step of a sweep of `branch` from `from.1` at input `from.0` to input `v`: the state at
/// `v` and the snaps on the way (one per fold crossed), each fold bisected to `fold_tolerance`.
pub fn advance<B: Sweepable>(
    branch: &B,
    from: (f64, &B::State),
    v: f64,
    fold_tolerance: f64,
) -> Result<Advanced<B::State>> {
    let (mut v0, mut eq0) = (from.0, from.1.clone());
    let mut snaps = Vec::new();
    let mut passed = 0;
    // Usually one iteration; more only if several folds lie within one step.
    loop {
        if let Some(eq) = branch.step((v0, &eq0), v) {
            return Ok((eq, snaps));
        }
        if snaps.len() + passed >= MAX_FOLDS_PER_STEP {
            return Err(Error::Continuation {
                at: v,
                reason: format!("more than {MAX_FOLDS_PER_STEP} folds or refused sub-steps in one step"),
            });
        }
        // Bisect the fold on [lo, hi] (until the bracket is below the tolerance or cannot
        // shrink in floating point).
        let (mut lo, mut hi) = (v0, v);
        let mut eqlo = eq0.clone();
        while (hi - lo).abs() > fold_tolerance {
            let mid = 0.5 * (lo + hi);
            if mid == lo || mid == hi {
                break;
            }
            match branch.step((lo, &eqlo), mid) {
                Some(e) => {
                    lo = mid;
                    eqlo = e;
                }
                None => hi = mid,
            }
        }
        let after = branch.snap_target(hi, &eqlo)?;
        v0 = hi;
        if B::distance(&eqlo, &after) <= crate::tolerance::SNAP_JUMP {
            // No fold: the same branch on both sides of the bracket.
            passed += 1;
            eq0 = after;
            if v0 == v {
                return Ok((eq0, snaps));
            }
            continue;
        }
        snaps.push(Snap {
            at: lo,
            bracket: (hi - lo).abs(),
            energy_released: B::energy(&eqlo) - B::energy(&after),
            before: eqlo,
            after: after.clone(),
        });
        eq0 = after;
        if v0 == v {
            return Ok((eq0, snaps));
        }
    }
}

/// The unloaded model's branches along one actuator input.
struct Unloaded<'a> {
    c: &'a Continuation,
    robot: &'a Robot,
    base: &'a Configuration,
    input: Input,
}

impl Sweepable for Unloaded<'_> {
    type State = Equilibrium;
    fn step(&self, from: (f64, &Equilibrium), to: f64) -> Option<Equilibrium> {
        self.c.step(self.robot, self.base, self.input, from, to)
    }
    fn snap_target(&self, v: f64, near: &Equilibrium) -> Result<Equilibrium> {
        self.c.snap_target(self.robot, self.base, self.input, v, &near.tip_angles)
    }
    fn energy(state: &Equilibrium) -> f64 {
        state.energy
    }
    fn distance(a: &Equilibrium, b: &Equilibrium) -> f64 {
        crate::math::max_abs_diff(&a.tip_angles, &b.tip_angles)
    }
}
