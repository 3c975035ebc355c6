//! Following a path of tip targets on one stable branch: at each target a few damped
//! Gauss–Newton (resolved-rate) steps from the current state, each accepted only on the same
//! branch, stable, above the margin (`lm.rs`); the path stops at the first target the robot
//! cannot reach that way, and says why (a fold ahead: the margin; a stroke; the workspace).

use super::starts::Start;
use super::{lm, Limits, Reach, Reached, Target, Unreached};
use crate::error::Result;
use crate::models::loaded::{LoadedEquilibrium, Loads};
use crate::robot::{Configuration, Robot};
use nalgebra::Vector3;

/// One target of a followed path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathStep {
    /// The target \[m\].
    pub target: Vector3<f64>,
    /// The actuator values reached.
    pub configuration: Configuration,
    /// The tip there \[m\].
    pub tip: Vector3<f64>,
    /// Tracking error |tip − target| \[m\].
    pub error: f64,
    /// Stability margin there.
    pub margin: f64,
    /// The equilibrium there.
    pub equilibrium: LoadedEquilibrium,
}

/// Where and why a path stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFailure {
    /// Index of the target not reached.
    pub step: usize,
    /// Why: `Margin` where the next steps would cross a fold (or fall below the margin).
    pub reason: Unreached,
    /// The closest state reached toward that target (stable, above the margin).
    pub closest: Reached,
    /// With `Margin`: where the fold is — the state the same steps reach from `closest` toward
    /// the target with the margin lifted to 0 (any stable state), whose margin is then near 0;
    /// `None` where those steps also stop above the set margin (no fold in the way).
    pub fold: Option<Reached>,
}

/// A followed path: the targets reached, in order, and the failure if it stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// The targets reached.
    pub steps: Vec<PathStep>,
    /// Where it stopped, if it did.
    pub failure: Option<PathFailure>,
}

impl Reach {
    /// The answer for `target` reached from the robot's present actuator values `from` by the
    /// steps of a path (on the branch of the equilibrium there from the torsionally rigid
    /// guess): the start of a path that begins where the robot is. `None` where that
    /// equilibrium is not stable above the margin (or `from` is outside the limits).
    pub fn from_state(
        &self,
        robot: &Robot,
        limits: &Limits,
        loads: &Loads,
        from: &Configuration,
        target: &Target,
    ) -> Result<Option<Reached>> {
        self.validate()?;
        target.validate()?;
        limits.validate(robot)?;
        loads.validate(robot)?;
        if !limits.satisfied(robot, &from.beta) {
            return Ok(None);
        }
        let Some(start) = super::starts::at(self, robot, from.clone(), target) else { return Ok(None) };
        lm::refine(self, robot, limits, loads, target, start)
    }

    /// Follows `targets` from `start` (e.g. [`Reach::from_state`] of the first one): at each
    /// target at most `max_iterations` steps (`path_steps` where set), the target reached when
    /// within `tolerance`, followed when within `path_tolerance` (where the tip is not smooth in
    /// β, at a section end crossing another, the steps converge slowly) or, with `path_steps`,
    /// when a step toward it was accepted.
    pub fn follow(
        &self,
        robot: &Robot,
        limits: &Limits,
        loads: &Loads,
        start: &Reached,
        targets: &[Vector3<f64>],
    ) -> Result<Path> {
        self.validate()?;
        limits.validate(robot)?;
        let per_target = Reach { max_iterations: self.path_steps.unwrap_or(self.max_iterations), ..self.clone() };
        let mut current = start.clone();
        let mut steps = Vec::with_capacity(targets.len());
        for (k, &p) in targets.iter().enumerate() {
            let target = Target::at(p);
            target.validate()?;
            let from = Start {
                configuration: current.configuration.clone(),
                unknowns: current.equilibrium.start.clone(),
                distance: 0.0,
                under_loads: true,
                solved: Some(current.equilibrium.clone()),
            };
            let Some(r) = lm::refine(&per_target, robot, limits, loads, &target, from.clone())? else {
                let closest = current.clone();
                let fold = self.fold_toward(robot, (limits, loads), &target, from)?;
                let failure = PathFailure { step: k, reason: Unreached::Margin, closest, fold };
                return Ok(Path { steps, failure: Some(failure) });
            };
            // Converging: every target within the path tolerance; resolved-rate: a step taken.
            let failed = match self.path_steps {
                None => r.unreached.is_some(),
                Some(_) => r.stalled,
            };
            if let Some(reason) = r.unreached.filter(|_| failed && r.error > self.path_tolerance) {
                let fold = match reason {
                    Unreached::Margin => self.fold_toward(robot, (limits, loads), &target, from)?,
                    _ => None,
                };
                return Ok(Path { steps, failure: Some(PathFailure { step: k, reason, closest: r, fold }) });
            }
            steps.push(PathStep {
                target: p,
                configuration: r.configuration.clone(),
                tip: r.equilibrium.equilibrium.shape.tip_position(),
                error: r.error,
                margin: r.margin,
                equilibrium: r.equilibrium.clone(),
            });
            current = r;
        }
        Ok(Path { steps, failure: None })
    }

    /// The state the path's steps reach from `from` toward `target` with the margin lifted to 0:
    /// at a fold its margin is near 0 (the steps stop where the next would be unstable). `None`
    /// where it keeps a margin of at least the set one (what stopped the path was not a fold).
    fn fold_toward(
        &self,
        robot: &Robot,
        (limits, loads): (&Limits, &Loads),
        target: &Target,
        from: Start,
    ) -> Result<Option<Reached>> {
        let lifted = Reach { margin: 0.0, ..self.clone() };
        Ok(lm::refine(&lifted, robot, limits, loads, target, from)?.filter(|r| r.margin < self.margin))
    }
}
