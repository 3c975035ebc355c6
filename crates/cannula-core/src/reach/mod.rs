//! Inverse kinematics: the actuator values (α, β) that put the tip at a target, on a **stable**
//! equilibrium whose stability margin stays above a set value, within the actuator limits, under
//! the robot's loads.
//!
//! The margin is the smallest stability measure along the backbone of the loaded model's
//! equilibrium ([`crate::Stability::min_measure`]: det of the Jacobi field matrix, 1 at the tip,
//! 0 at a conjugate point — a fold). Each solve is the loaded bending-and-torsion model (zero
//! loads where there are none: equal to the unloaded model to 1e-12 m), whose variational
//! equations give the tip Jacobian ∂(tip position, tip rotation)/∂(α, β) used by
//! Levenberg–Marquardt (`lm.rs`). Starts are spread over the actuator space (`starts.rs`); the best
//! of them that reach the target win, else the closest stable tip found and the reason.

mod limits;
mod lm;
mod path;
mod starts;
mod unreached;

pub use limits::Limits;
pub use path::{Path, PathFailure, PathStep};
pub use unreached::Unreached;

use crate::error::{Error, Field, Result};
use crate::models::bending_torsion::{ShootingSolver, StepChoice};
use crate::models::loaded::{LoadedEquilibrium, LoadedSolver, LoadedSweeper, Loads, Sensitivities};
use crate::robot::{Configuration, Robot};
use nalgebra::Vector3;

/// A tip target in the plate (world) frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Tip position \[m\].
    pub position: Vector3<f64>,
    /// Tip direction (the tangent at the tip, normalised here), if it matters.
    pub direction: Option<Vector3<f64>>,
    /// Weight of the direction against the position [m/rad]: a direction error of 1 rad costs
    /// as much as `weight` metres of position error.
    pub weight: f64,
}

impl Target {
    /// A position-only target \[m\].
    pub fn at(position: Vector3<f64>) -> Target {
        Target { position, direction: None, weight: 0.0 }
    }

    /// Checks the target: finite values, a non-zero direction, a weight ≥ 0.
    pub fn validate(&self) -> Result<()> {
        for k in 0..3 {
            if !self.position[k].is_finite() {
                return Err(Error::invalid(Field::Setting(TARGET_AXES[k]), self.position[k], "must be finite"));
            }
        }
        if let Some(d) = self.direction {
            if !d.iter().all(|v| v.is_finite()) || d.norm() < 1e-12 {
                return Err(Error::invalid(
                    Field::Setting("target.direction"),
                    d.norm(),
                    "must be a finite, non-zero vector",
                ));
            }
        }
        if !(self.weight.is_finite() && self.weight >= 0.0) {
            return Err(Error::invalid(Field::Setting("target.weight"), self.weight, "must be finite and ≥ 0"));
        }
        Ok(())
    }
}

const TARGET_AXES: [&str; 3] = ["target.x", "target.y", "target.z"];

/// The inverse-kinematics solver.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// The loaded model's solver (step, integrator, tolerance; by default its equilibria carry
    /// the tip Jacobian alone, [`Sensitivities::Kinematic`]: reaching never reads the
    /// compliance).
    pub solver: LoadedSolver,
    /// Smallest accepted stability margin (≥ 0; 0: any stable equilibrium).
    pub margin: f64,
    /// Position tolerance \[m\]: the target is reached when the tip is this close.
    pub tolerance: f64,
    /// Tracking tolerance of a followed path \[m\]: a target of [`Reach::follow`] not reached
    /// within `tolerance` still counts as followed within this (its error is reported).
    pub path_tolerance: f64,
    /// Direction tolerance \[rad\] (with a direction target).
    pub direction_tolerance: f64,
    /// Levenberg–Marquardt iterations per start.
    pub max_iterations: usize,
    /// Starts screened over the actuator space.
    pub starts: usize,
    /// Screened starts refined by Levenberg–Marquardt (the closest first).
    pub refined: usize,
    /// Largest step of one iteration: α \[rad\], β \[m\] (keeps the robot on its branch).
    pub max_step: (f64, f64),
    /// Steps per target of a followed path: `None` converges at each target (to `tolerance`);
    /// `Some(k)` takes at most k (resolved-rate control: `Some(1)` is one Jacobian step per
    /// control tick), the tracking error reported; a target then fails only where no step is
    /// accepted.
    pub path_steps: Option<usize>,
}

impl Default for Reach {
    fn default() -> Self {
        Reach {
            solver: LoadedSolver::default().returning(Sensitivities::Kinematic),
            margin: 0.05,
            tolerance: 1e-10,
            path_tolerance: 1e-6,
            direction_tolerance: 1e-8,
            max_iterations: 60,
            starts: 64,
            refined: 6,
            max_step: (0.25, 0.005),
            path_steps: None,
        }
    }
}

/// The answer for one target.
#[derive(Debug, Clone, PartialEq)]
pub struct Reached {
    /// The actuator values.
    pub configuration: Configuration,
    /// The equilibrium there (stable, margin ≥ the set value), with its tip Jacobian.
    pub equilibrium: LoadedEquilibrium,
    /// Distance from the tip to the target \[m\].
    pub error: f64,
    /// Angle between the tip's tangent and the target direction \[rad\] (0 without one).
    pub direction_error: f64,
    /// The equilibrium's stability margin.
    pub margin: f64,
    /// `None` where the target is reached, else why not (the answer is then the closest).
    pub unreached: Option<Unreached>,
    /// Levenberg–Marquardt iterations of the winning start.
    pub iterations: usize,
    /// Forward solves over all starts.
    pub solves: usize,
    /// The last iteration found no acceptable step (the refinement stopped there).
    pub stalled: bool,
}

impl Reach {
    /// This solver with the step, integrator and tolerance of `shooting`.
    pub fn with_solver(self, shooting: ShootingSolver) -> Reach {
        Reach { solver: LoadedSolver { shooting, ..self.solver }, ..self }
    }

    /// `base`'s solver with the integrator (RK4, RK6 or RK8, the one with less work per pass)
    /// and step whose tip reaches `accuracy` \[m\] at `cfgs`: under `loads` (not all zero) the
    /// loaded tip's step ladder ([`LoadedSweeper::for_accuracy_any_on`]), else the unloaded one
    /// ([`ShootingSolver::for_accuracy_any_on`]). Check `reached`.
    pub fn step_for(
        base: ShootingSolver,
        robot: &Robot,
        cfgs: &[Configuration],
        loads: &Loads,
        accuracy: f64,
    ) -> Result<StepChoice> {
        if loads.is_zero() {
            base.for_accuracy_any_on(robot, cfgs, accuracy)
        } else {
            LoadedSweeper::default().with_solver(base).for_accuracy_any_on(robot, cfgs, loads, accuracy)
        }
    }

    /// Checks the settings.
    pub fn validate(&self) -> Result<()> {
        if !(self.margin.is_finite() && (0.0..1.0).contains(&self.margin)) {
            return Err(Error::invalid(Field::Setting("margin"), self.margin, "must lie in [0, 1)"));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(Error::invalid(Field::Setting("tolerance"), self.tolerance, "must be positive"));
        }
        if self.path_steps == Some(0) {
            return Err(Error::invalid(Field::Setting("path_steps"), 0.0, "must be at least 1"));
        }
        Ok(())
    }

    /// The actuator values that reach `target` under `loads` within `limits`: the screened starts
    /// refined closest first until one reaches the target; else the closest stable answer with
    /// the reason it stopped.
    pub fn solve(&self, robot: &Robot, limits: &Limits, loads: &Loads, target: &Target) -> Result<Reached> {
        self.validate()?;
        target.validate()?;
        limits.validate(robot)?;
        loads.validate(robot)?;
        let target = Target { direction: target.direction.map(|d| d.normalize()), ..target.clone() };
        let screened = starts::screen(self, robot, limits, &target);
        if screened.is_empty() {
            return Err(Error::NoStableStart {
                reason: format!(
                    "none of {} starts over the actuator space has a stable equilibrium with margin ≥ {}",
                    self.starts, self.margin
                ),
            });
        }
        let mut solves = screened.len();
        let mut best: Option<Reached> = None;
        for start in screened.into_iter().take(self.refined.max(1)) {
            let Some(r) = lm::refine(self, robot, limits, loads, &target, start)? else {
                solves += 1;
                continue;
            };
            solves += r.solves;
            let better = best.as_ref().is_none_or(|b| lm::cost(&r, &target) < lm::cost(b, &target));
            let done = r.unreached.is_none();
            if better {
                best = Some(r);
            }
            if done {
                break;
            }
        }
        let mut best = best.ok_or_else(|| Error::NoStableStart {
            reason: format!("no screened start is stable with margin ≥ {} under the loads", self.margin),
        })?;
        best.solves = solves;
        Ok(best)
    }
}
