//! Choosing the integration step from a tip accuracy in metres.
//!
//! The step is taken from the ladder h_k = ℓ · 2^(−k/4) (ℓ the backbone length), coarsest
//! first, starting at the longest section: its first rung takes one step per section (a coarser
//! step would give the same pass), which a high-order integrator often affords. Sections are
//! counted between tube tips and curve starts: the extra cuts of tables, smoothed ends and
//! stiffness steps would otherwise start the ladder needlessly fine. The tip error of
//! step h is estimated against h/4 (eight rungs down; its own error is 4^p times smaller for an
//! integrator of order p): e(h) ≈ |tip(h) − tip(h/4)|. The first rung whose estimate and the next
//! rung's are both within half the requested accuracy is chosen (the factor 2 covers nearby
//! configurations; two rungs guard against an accidental cancellation at one step).

use super::search::SearchRange;
use super::shooting::{Integrator, ShootingSolver};
use crate::error::Result;
use crate::math::runge_kutta::steps_for;
use crate::problem::Problem;
use crate::robot::{Configuration, Robot};
use nalgebra::Vector3;

/// Configurations of a list that [`ShootingSolver::for_accuracy_on`] probes.
pub const PROBES: usize = 8;

/// [`ShootingSolver::for_accuracy_any_on`] takes a higher-order integrator over a lower-order one
/// when its work per pass is below this share of the other's: [`Integrator::step_work`] rates an
/// RK8 step 2.26 RK6 steps, the unloaded pass measures 2.5 (callgrind, three tubes), so near a
/// tie the lower order (fewer stages, less state per step) is kept.
const ORDER_WORK_SHARE: f64 = 0.9;

/// RK4's ladder stops at this share of the step RK4 would need to match RK6's work per pass
/// (RK6's step × RK4's work per step / RK6's): finer RK4 steps cannot win, and the ladder's
/// solves at a quarter of the step are what a choice costs.
const RK4_FLOOR_SHARE: f64 = 0.5;

/// Smallest step the search will try \[m\].
pub const MIN_STEP: f64 = 1e-5;

/// Rungs per halving of the step.
const RUNGS_PER_HALVING: i32 = 4;

/// A step chosen for a tip accuracy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepChoice {
    /// The solver with the chosen step.
    pub solver: ShootingSolver,
    /// Estimated tip error at the chosen step \[m\] (Richardson).
    pub estimated_error: f64,
    /// The accuracy was reached with a step ≥ `MIN_STEP` (10 µm); otherwise `solver` has the finest
    /// step tried and `estimated_error` what it reaches.
    pub reached: bool,
}

impl StepChoice {
    /// The finest of several choices (the one step that serves every probe), reached only if
    /// every choice was; `None` for no choices.
    pub fn finest(choices: impl IntoIterator<Item = StepChoice>) -> Option<StepChoice> {
        choices.into_iter().reduce(|a, b| {
            let reached = a.reached && b.reached;
            let finer = if b.solver.max_step < a.solver.max_step { b } else { a };
            StepChoice { reached, ..finer }
        })
    }
}

/// The longest stretch between tube tips and curve starts \[m\] (for robots of plain arcs, the
/// longest segment of the layout).
fn longest_section(prob: &Problem) -> f64 {
    let layout = &prob.layout;
    if prob.robot.tubes().iter().all(|t| t.is_plain_arc()) {
        return layout.segments.iter().map(|g| g.s1 - g.s0).fold(0.0, f64::max);
    }
    let end = layout.length();
    let mut cuts: Vec<f64> =
        layout.tips.iter().chain(&layout.curve_starts).copied().filter(|&c| c > 0.0 && c < end).collect();
    cuts.extend([0.0, end]);
    cuts.sort_by(f64::total_cmp);
    cuts.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max)
}

impl ShootingSolver {
    /// This solver with the coarsest step whose tip lies within `accuracy` \[m\] of the converged
    /// answer at `prob`'s configuration (Richardson estimate with a safety factor 2; see the
    /// module doc). Costs a few tip solves.
    pub fn for_accuracy(&self, prob: &Problem, accuracy: f64) -> StepChoice {
        self.for_accuracy_above(prob, accuracy, MIN_STEP)
    }

    /// [`Self::for_accuracy`] with steps no finer than `floor` \[m\] (unreached below it).
    pub fn for_accuracy_above(&self, prob: &Problem, accuracy: f64, floor: f64) -> StepChoice {
        let mut guess = self.start(prob);
        self.ladder(prob, accuracy, floor, |solver| {
            let sol = solver.solve_tip_linearised(prob, &guess);
            let ok = sol.convergence.converged;
            if ok {
                guess = sol.tip_angles.clone();
            }
            ok.then_some(sol.tip.position)
        })
    }

    /// The step ladder of the module doc on `prob`'s layout, down to `floor` \[m\] (at least
    /// [`MIN_STEP`]): `tip(solver)` is the converged tip \[m\] of a solve with this solver at one
    /// rung's step (`None`: it did not converge), asked for each rung once, coarsest first.
    pub(crate) fn ladder(
        &self,
        prob: &Problem,
        accuracy: f64,
        floor: f64,
        mut tip_at: impl FnMut(ShootingSolver) -> Option<Vector3<f64>>,
    ) -> StepChoice {
        let len = prob.layout.length();
        let step = |k: i32| len * 2f64.powf(-(k as f64) / RUNGS_PER_HALVING as f64);
        let longest = longest_section(prob);
        let first = (0..).find(|&k| step(k) <= longest).unwrap_or(0) as usize;
        let mut tips: Vec<Option<Vector3<f64>>> = Vec::new();
        let mut tip = |k: usize| -> Option<Vector3<f64>> {
            while tips.len() <= k {
                tips.push(tip_at(ShootingSolver { max_step: step(tips.len() as i32), ..*self }));
            }
            tips[k]
        };
        let mut estimate = |k: usize| -> f64 {
            let quarter = k + 2 * RUNGS_PER_HALVING as usize;
            match (tip(quarter), tip(k)) {
                (Some(fine), Some(coarse)) => (coarse - fine).norm(),
                _ => f64::INFINITY,
            }
        };
        let target = 0.5 * accuracy;
        let mut k = first;
        loop {
            let h = step(k as i32);
            let e = estimate(k);
            let finest = step(k as i32 + 1) < floor.max(MIN_STEP);
            if (e <= target && estimate(k + 1) <= target) || finest {
                return StepChoice {
                    solver: ShootingSolver { max_step: h, ..*self },
                    estimated_error: e,
                    reached: e <= target,
                };
            }
            k += 1;
        }
    }

    /// Tip angles to start the ladder from: a converged solve at a fine step from the rigid
    /// guess, else the search's lowest-energy equilibrium, else the rigid guess.
    fn start(&self, prob: &Problem) -> Vec<f64> {
        let fine = ShootingSolver { max_step: prob.layout.length() / 64.0, ..*self };
        let (x, c) = fine.newton(prob, &prob.cfg.alpha);
        if c.converged {
            return x;
        }
        let (found, _) = fine.equilibria(prob, &SearchRange::default());
        found.into_iter().next().map(|e| e.tip_angles).unwrap_or_else(|| prob.cfg.alpha.clone())
    }

    /// [`Self::for_accuracy`] over a list of configurations: the finest of the steps chosen at
    /// up to `PROBES` (8) configurations spread evenly over the list (the tip error of a step
    /// varies with the configuration by a factor of a few).
    pub fn for_accuracy_on(&self, robot: &Robot, cfgs: &[Configuration], accuracy: f64) -> Result<StepChoice> {
        self.for_accuracy_on_above(robot, cfgs, accuracy, MIN_STEP)
    }

    /// [`Self::for_accuracy_on`] with steps no finer than `floor` \[m\].
    fn for_accuracy_on_above(
        &self,
        robot: &Robot,
        cfgs: &[Configuration],
        accuracy: f64,
        floor: f64,
    ) -> Result<StepChoice> {
        self.finest_on(robot, cfgs, |p| Ok(self.for_accuracy_above(p, accuracy, floor)))
    }

    /// The finest of `choose`'s steps at the probes of `cfgs` (unreached, this solver, for none).
    pub(crate) fn finest_on(
        &self,
        robot: &Robot,
        cfgs: &[Configuration],
        choose: impl Fn(&Problem) -> Result<StepChoice>,
    ) -> Result<StepChoice> {
        let choices = probes(robot, cfgs)?.iter().map(choose).collect::<Result<Vec<_>>>()?;
        Ok(StepChoice::finest(choices).unwrap_or(StepChoice {
            solver: *self,
            estimated_error: f64::NAN,
            reached: false,
        }))
    }

    /// [`Self::for_accuracy_on`] choosing the integrator too, for the unloaded passes of lists:
    /// RK4, RK6 and RK8 each get their step for `accuracy`, and of those that reach it a higher
    /// order replaces a lower one when its work per pass over the probes ([`Self::pass_work`]) is
    /// below 0.9 of it (`ORDER_WORK_SHARE`) — RK4 for coarse accuracies (on the catalogue's robots
    /// 1e-5 m and coarser, 1e-6 m on some), RK6 in between, RK8 where its longer steps pay for
    /// its stages (1e-12 m and finer, 1e-9 m on some). RK4's ladder stops where its steps could
    /// no longer win (`RK4_FLOOR_SHARE`). None reaching it: RK6's choice, unreached.
    pub fn for_accuracy_any_on(&self, robot: &Robot, cfgs: &[Configuration], accuracy: f64) -> Result<StepChoice> {
        self.any_integrator(robot, cfgs, |s, floor| s.for_accuracy_on_above(robot, cfgs, accuracy, floor))
    }

    /// [`Self::least_work`] on the probes of `cfgs`.
    pub(crate) fn any_integrator(
        &self,
        robot: &Robot,
        cfgs: &[Configuration],
        choose: impl Fn(ShootingSolver, f64) -> Result<StepChoice>,
    ) -> Result<StepChoice> {
        self.least_work(&probes(robot, cfgs)?, choose)
    }

    /// RK4's, RK6's or RK8's choice by the rule of [`Self::for_accuracy_any_on`], the work per
    /// pass summed over `probes` (which may hold different robots: a study's designs).
    /// `choose(solver, floor)` is the step choice of `solver`'s integrator for all the probes
    /// with steps no finer than `floor` \[m\] — for instance the finest of
    /// [`Self::for_accuracy_above`] at each ([`StepChoice::finest`]).
    pub fn least_work(
        &self,
        probes: &[Problem],
        choose: impl Fn(ShootingSolver, f64) -> Result<StepChoice>,
    ) -> Result<StepChoice> {
        let work = |c: &StepChoice| probes.iter().map(|p| c.solver.pass_work(p)).sum::<usize>() as f64;
        let with = |integrator| ShootingSolver { integrator, ..*self };
        let rk6 = choose(with(Integrator::Rk6), MIN_STEP)?;
        let rk8 = choose(with(Integrator::Rk8), MIN_STEP)?;
        let rk4 = if rk6.reached {
            let share = Integrator::Rk4.step_work() as f64 / Integrator::Rk6.step_work() as f64;
            Some(choose(with(Integrator::Rk4), RK4_FLOOR_SHARE * share * rk6.solver.max_step)?)
        } else {
            None
        };
        let best = [rk4, Some(rk6), Some(rk8)].into_iter().flatten().filter(|c| c.reached).reduce(|best, c| {
            if work(&c) < ORDER_WORK_SHARE * work(&best) {
                c
            } else {
                best
            }
        });
        Ok(best.unwrap_or(rk6))
    }

    /// The work of one pass on `prob` at this step: the steps of every segment times
    /// [`Integrator::step_work`] (the shape of what a pass costs; tangent columns scale it alike
    /// for every integrator).
    pub fn pass_work(&self, prob: &Problem) -> usize {
        let steps: usize = prob.layout.segments.iter().map(|g| steps_for(g.s0, g.s1, self.max_step)).sum();
        steps * self.integrator.step_work()
    }
}

/// Up to [`PROBES`] configurations spread evenly over `cfgs`, as problems.
pub(crate) fn probes<'a>(robot: &'a Robot, cfgs: &'a [Configuration]) -> Result<Vec<Problem<'a>>> {
    let count = cfgs.len().min(PROBES);
    (0..count).map(|q| Problem::new(robot, &cfgs[q * cfgs.len() / count])).collect()
}

#[cfg(test)]
mod tests {
    use super::{ShootingSolver, StepChoice};

    /// The finest step serves every probe; it counts as reached only if every probe's was.
    #[test]
    fn finest_takes_the_smallest_step_and_every_probe_must_reach() {
        let at = |mm: f64, reached: bool| StepChoice {
            solver: ShootingSolver { max_step: mm * 1e-3, ..ShootingSolver::default() },
            estimated_error: mm * 1e-10,
            reached,
        };
        let c = StepChoice::finest([at(2.0, true), at(1.0, true), at(3.0, false)]).unwrap();
        assert_eq!((c.solver.max_step, c.estimated_error, c.reached), (1e-3, 1e-10, false));
        assert!(StepChoice::finest([at(2.0, true), at(4.0, true)]).unwrap().reached);
        assert!(StepChoice::finest([]).is_none());
    }
}
