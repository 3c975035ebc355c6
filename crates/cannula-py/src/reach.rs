//! Inverse kinematics from Python (`Robot.reach`, `Robot.follow`): the core's
//! `cannula_core::reach` with the step chosen for a tip accuracy in metres, as `cannula reach`
//! chooses it, the strokes and the tip loads; answers as dicts of numpy arrays in SI units.

use crate::arrays::array;
use crate::errors::{from_core, value};
use crate::solution::equilibrium;
use cannula_core::models::loaded::Loads;
use cannula_core::reach::{Limits, Reach, Reached, Target};
use cannula_core::{Configuration, Robot, SolveOptions};
use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// What every inverse-kinematics call needs: the solver, the limits and the loads.
pub struct Setup {
    reach: Reach,
    limits: Limits,
    loads: Loads,
}

impl Setup {
    /// The solver with `margin`, its integrator (RK4, RK6 or RK8) and step chosen for `accuracy` [m]
    /// at `at` (the robot's configurations of interest; default: α = 0 and mid-stroke β),
    /// `strokes` [(lo, hi)] [m].
    pub fn new(
        robot: &Robot,
        options: &SolveOptions,
        (margin, accuracy): (f64, f64),
        strokes: Option<Vec<(f64, f64)>>,
        loads: Option<Loads>,
        at: Option<&Configuration>,
    ) -> PyResult<Setup> {
        let mut limits = Limits::of(robot);
        if let Some(s) = strokes {
            if s.len() != robot.len() {
                return Err(value("strokes", s.len(), "needs one (lo, hi) per tube [m]"));
            }
            limits.beta = s;
        }
        limits.validate(robot).map_err(from_core)?;
        let finest = cannula::study::min_accuracy(robot);
        if !(accuracy.is_finite() && accuracy >= finest) {
            return Err(value(
                "accuracy",
                accuracy,
                &format!("must be a finite number ≥ {finest:.1e} [m] for this robot"),
            ));
        }
        let mid = Configuration {
            alpha: vec![0.0; robot.len()],
            beta: limits.beta.iter().map(|(lo, hi)| 0.5 * (lo + hi)).collect(),
        };
        let probe = at.cloned().unwrap_or(mid);
        let loads = loads.unwrap_or_else(|| Loads::none(robot.len()));
        let choice = Reach::step_for(options.shooting(), robot, &[probe], &loads, accuracy).map_err(from_core)?;
        if !choice.reached {
            return Err(value("accuracy", accuracy, "not reached with steps ≥ 10 µm [m]"));
        }
        let reach = Reach { margin, ..Reach::default() }.with_solver(choice.solver);
        reach.validate().map_err(from_core)?;
        Ok(Setup { reach, limits, loads })
    }
}

impl Setup {
    /// At most `k` steps per target of a followed path (resolved-rate control), if given.
    pub fn with_path_steps(mut self, k: Option<usize>) -> PyResult<Setup> {
        if k == Some(0) {
            return Err(value("steps_per_target", 0, "must be at least 1"));
        }
        self.reach.path_steps = k;
        Ok(self)
    }
}

fn status(r: &Reached) -> &'static str {
    r.unreached.map_or("reached", |u| u.name())
}

/// `Robot.reach`: the answer for one target.
pub fn solve<'py>(py: Python<'py>, robot: &Robot, s: &Setup, target: &Target) -> PyResult<Bound<'py, PyDict>> {
    let n = robot.len();
    let r = py.detach(|| s.reach.solve(robot, &s.limits, &s.loads, target)).map_err(from_core)?;
    let d = PyDict::new(py);
    d.set_item("alpha", array(py, r.configuration.alpha.clone(), &[n])?)?;
    d.set_item("beta", array(py, r.configuration.beta.clone(), &[n])?)?;
    d.set_item("status", status(&r))?;
    d.set_item("error", r.error)?;
    d.set_item("direction_error", r.direction_error)?;
    d.set_item("margin", r.margin)?;
    d.set_item("iterations", r.iterations)?;
    d.set_item("solves", r.solves)?;
    d.set_item("equilibrium", equilibrium(py, &r.equilibrium.equilibrium, Some(&r.equilibrium), true, true)?)?;
    Ok(d)
}

/// `Robot.follow`: the targets followed from `from` on one stable branch.
pub fn follow<'py>(
    py: Python<'py>,
    robot: &Robot,
    s: &Setup,
    from: &Configuration,
    targets: &[Vector3<f64>],
) -> PyResult<Bound<'py, PyDict>> {
    let n = robot.len();
    let Some(&first) = targets.first() else { return Err(value("targets", 0, "lists no target")) };
    // The rest of the path is followed only from a first target that was reached.
    let (first, path) = py
        .detach(|| -> cannula_core::Result<_> {
            let Some(first) = s.reach.from_state(robot, &s.limits, &s.loads, from, &Target::at(first))? else {
                return Ok(None);
            };
            if first.unreached.is_some() && first.error > s.reach.path_tolerance {
                return Ok(Some((first, None)));
            }
            let path = s.reach.follow(robot, &s.limits, &s.loads, &first, &targets[1..])?;
            Ok(Some((first, Some(path))))
        })
        .map_err(from_core)?
        .ok_or_else(|| value("alpha, beta", "the start", "its equilibrium is not stable above the margin"))?;
    let mut rows = vec![(
        first.configuration.clone(),
        first.equilibrium.equilibrium.shape.tip_position(),
        first.error,
        first.margin,
    )];
    match &path {
        Some(p) => rows.extend(p.steps.iter().map(|p| (p.configuration.clone(), p.tip, p.error, p.margin))),
        None => rows.clear(),
    }
    let k = rows.len();
    let d = PyDict::new(py);
    d.set_item("alpha", array(py, rows.iter().flat_map(|r| r.0.alpha.clone()).collect(), &[k, n])?)?;
    d.set_item("beta", array(py, rows.iter().flat_map(|r| r.0.beta.clone()).collect(), &[k, n])?)?;
    d.set_item("tip", array(py, rows.iter().flat_map(|r| [r.1.x, r.1.y, r.1.z]).collect(), &[k, 3])?)?;
    d.set_item("error", array(py, rows.iter().map(|r| r.2).collect(), &[k])?)?;
    d.set_item("margin", array(py, rows.iter().map(|r| r.3).collect(), &[k])?)?;
    let stopped = match path.as_ref().map(|p| &p.failure) {
        None => Some((0, status(&first), first.error, first.margin)),
        Some(Some(f)) => Some((f.step + 1, f.reason.name(), f.closest.error, f.closest.margin)),
        Some(None) => None,
    };
    match stopped {
        Some((at, why, error, margin)) => {
            let e = PyDict::new(py);
            e.set_item("target", at)?;
            e.set_item("reason", why)?;
            e.set_item("closest_error", error)?;
            e.set_item("closest_margin", margin)?;
            // The fold the path meets (reason "margin"): α [rad], β [m], tip [m], margin.
            let fold = path.as_ref().and_then(|p| p.failure.as_ref()).and_then(|f| f.fold.as_ref());
            match fold {
                Some(f) => {
                    let tip = f.equilibrium.equilibrium.shape.tip_position();
                    let fd = PyDict::new(py);
                    fd.set_item("alpha", array(py, f.configuration.alpha.clone(), &[n])?)?;
                    fd.set_item("beta", array(py, f.configuration.beta.clone(), &[n])?)?;
                    fd.set_item("tip", array(py, vec![tip.x, tip.y, tip.z], &[3])?)?;
                    fd.set_item("margin", f.margin)?;
                    e.set_item("fold", fd)?;
                }
                None => e.set_item("fold", py.None())?,
            }
            d.set_item("stopped", e)?;
        }
        None => d.set_item("stopped", py.None())?,
    }
    Ok(d)
}
