//! `cannula.Robot`: nested tubes and the solves on them (every equilibrium, loads, sweeps, the
//! batch along the stable branch).

use crate::arrays::{array, floats, matrices3, rows3, vector3};
use crate::configs::configurations;
use crate::errors::{from_core, value};
use crate::solution::{equilibrium, PyEquilibrium};
use crate::tube::PyTube;
use cannula_core::batch::{BatchSolver, Continuity, Output, Row};
use cannula_core::models::loaded::Loads;
use cannula_core::sweep::{Continuation, Input};
use cannula_core::{Robot, SolveOptions};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

/// Rows solved between two checks for Ctrl-C (a multiple of the batch chunk, so the rows do not
/// depend on it): about 30 ms of work for three tubes on two cores.
const ROWS_PER_CHECK: usize = 2048;

/// Largest number of sweep values.
const MAX_SWEEP_VALUES: usize = 100_000;

/// A robot: tubes listed outermost first (tube i+1 inside tube i), with the solver options.
///
/// ``Robot(tubes, max_step=2.5e-4, closed_form=True)``: ``max_step`` [m] is the shape's sampling
/// and the integration step of ``solve``; ``closed_form`` solves two plain-arc tubes with the
/// paper's closed form (else numerically). ``Scene.robot`` gives a scene's robot with its options.
#[pyclass(module = "cannula", name = "Robot", frozen)]
#[derive(Clone)]
pub struct PyRobot {
    pub robot: Robot,
    pub options: SolveOptions,
}

impl PyRobot {
    fn loads(&self, force: Option<&Bound<'_, PyAny>>, moment: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Loads>> {
        if force.is_none() && moment.is_none() {
            return Ok(None);
        }
        let mut l = Loads::none(self.robot.len());
        if let Some(f) = force {
            l.tip_force = vector3(f, "force", "N")?;
        }
        if let Some(m) = moment {
            l.tip_moment = vector3(m, "moment", "N·m")?;
        }
        l.validate(&self.robot).map_err(from_core)?;
        Ok(Some(l))
    }
}

#[pymethods]
impl PyRobot {
    #[new]
    #[pyo3(signature = (tubes, *, max_step = 2.5e-4, closed_form = true))]
    fn new(tubes: Vec<PyTube>, max_step: f64, closed_form: bool) -> PyResult<PyRobot> {
        if !(max_step.is_finite() && (1e-6..=1e-2).contains(&max_step)) {
            return Err(value("max_step", max_step, "must lie in [1e-6, 1e-2] [m]"));
        }
        let robot = Robot::new(tubes.into_iter().map(|t| t.tube).collect()).map_err(from_core)?;
        Ok(PyRobot { robot, options: SolveOptions { max_step, closed_form, ..SolveOptions::default() } })
    }

    /// The tubes, outermost first.
    #[getter]
    fn tubes(&self) -> Vec<PyTube> {
        self.robot.tubes().iter().map(|t| PyTube { tube: t.clone() }).collect()
    }

    fn __len__(&self) -> usize {
        self.robot.len()
    }

    fn __repr__(&self) -> String {
        let names: Vec<&str> = self.robot.tubes().iter().map(|t| t.name.as_str()).collect();
        format!("Robot([{}], max_step {:.3} mm)", names.join(", "), self.options.max_step * 1e3)
    }

    /// Every equilibrium of ``model`` at one configuration: ``alpha`` (n,) [rad], ``beta`` (n,) [m]
    /// (β_i ≤ 0: actuator i behind the plate; inner actuators behind outer ones). Under a tip
    /// ``force`` (3,) [N] and/or ``moment`` (3,) [N·m] in the plate frame, the loaded
    /// bending-and-torsion model (its equilibria carry the tip Jacobian and the compliance).
    /// Returns a list of ``Equilibrium`` sorted by energy, the selected one flagged; each carries
    /// its ``shape`` unless ``shape=False``.
    #[pyo3(signature = (alpha, beta, model = "bending_torsion", *, force = None, moment = None, shape = true))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call
    fn solve(
        &self,
        py: Python<'_>,
        alpha: &Bound<'_, PyAny>,
        beta: &Bound<'_, PyAny>,
        model: &str,
        force: Option<&Bound<'_, PyAny>>,
        moment: Option<&Bound<'_, PyAny>>,
        shape: bool,
    ) -> PyResult<Vec<PyEquilibrium>> {
        let kind = crate::configs::model(model)?;
        let (cfgs, single) = configurations(alpha, beta, self.robot.len())?;
        if !single {
            return Err(value("alpha.shape", "(N, n)", "solve takes one configuration; use batch for many"));
        }
        let loads = self.loads(force, moment)?;
        let cfg = &cfgs[0];
        let sol = py
            .detach(|| cannula_core::solve(&self.robot, cfg, kind, loads.as_ref(), &self.options, None))
            .map_err(from_core)?;
        (0..sol.equilibria.len())
            .map(|k| equilibrium(py, &sol.equilibria[k], sol.loaded.get(k), k == sol.selected, shape))
            .collect()
    }

    /// Many configurations along the stable branch of the bending-and-torsion model (numerical
    /// solver), in parallel with the GIL released; Ctrl-C stops it within a second.
    ///
    /// ``alpha`` (N, n) [rad], ``beta`` (N, n) [m] (either may be (n,): the same for every row).
    /// The step is chosen for a tip ``accuracy`` [m]. Rows are solved in chunks of 64, each warm
    /// started from the row before; the result does not depend on ``parallel``. Returns a dict of
    /// arrays: ``tip_position`` (N, 3) [m], ``tip_frame`` (N, 3, 3), ``tip_angles`` (N, n) [rad],
    /// ``energy`` (N,) [J], ``stable``, ``converged`` (N,) bool, ``stability_measure``,
    /// ``min_stability_measure``, ``residual`` [rad] (N,), ``iterations`` (N,), ``follow`` (N,)
    /// int8 codes into ``cannula.FOLLOW`` (started, continued, restarted, lost), ``step`` [m];
    /// with ``shape=True`` also ``shapes``, a list of N shape dicts. With ``force`` (3,) [N]
    /// and/or ``moment`` (3,) [N·m] at the tip: the loaded model along the list (each row
    /// continued from the one before by its tip Jacobian, at the integrator and step chosen for
    /// ``accuracy`` under the load), the same arrays and ``base_force``, ``base_moment``
    /// (N, 3) [N, N·m], the plate's wrench on the robot.
    #[pyo3(signature = (alpha, beta, *, accuracy = 1e-9, shape = false, parallel = true, force = None, moment = None))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call
    fn batch<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        beta: &Bound<'py, PyAny>,
        accuracy: f64,
        shape: bool,
        parallel: bool,
        force: Option<&Bound<'py, PyAny>>,
        moment: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let finest = cannula::study::min_accuracy(&self.robot);
        if !(accuracy.is_finite() && accuracy >= finest) {
            return Err(value(
                "accuracy",
                accuracy,
                &format!("must be a finite number ≥ {finest:.1e} [m] for this robot"),
            ));
        }
        let (cfgs, _) = configurations(alpha, beta, self.robot.len())?;
        cannula_core::batch::validate(&self.robot, &cfgs).map_err(from_core)?;
        let robot = &self.robot;
        if let Some(loads) = self.loads(force, moment)? {
            let run = (parallel, ROWS_PER_CHECK);
            let (d, step, solved) =
                crate::loaded_batch::solve(py, robot, (&cfgs, &loads, accuracy), self.options.search, run)?;
            return finish(py, d, step, shape.then(|| solved.iter().map(|e| &e.equilibrium.shape)));
        }
        let mut solver = py.detach(|| BatchSolver::for_accuracy(robot, &cfgs, accuracy)).map_err(from_core)?;
        solver.output = if shape { Output::Shape } else { Output::Tip };
        let mut rows: Vec<Row> = Vec::with_capacity(cfgs.len());
        let chunk = solver.chunk.max(1);
        for block in cfgs.chunks(ROWS_PER_CHECK.div_ceil(chunk) * chunk) {
            let solved: Vec<Row> = py.detach(|| {
                if parallel {
                    block.par_chunks(chunk).flat_map_iter(|c| solver.solve_chunk(robot, c)).collect()
                } else {
                    block.chunks(chunk).flat_map(|c| solver.solve_chunk(robot, c)).collect()
                }
            });
            rows.extend(solved);
            py.check_signals()?;
        }
        let d = rows_dict(py, &rows, self.robot.len())?;
        let shapes = rows.iter().map(|r| &r.equilibrium.as_ref().expect("rows of Output::Shape carry it").shape);
        finish(py, d, solver.solver.max_step, shape.then_some(shapes))
    }

    /// Sweeps one actuator through ``values`` from the configuration ``alpha``, ``beta``
    /// (bending + torsion, numerical solver), following the stable branch and snapping where it
    /// ends at a fold. ``input``: ``"alpha"`` (values [rad]) or ``"beta"`` (values [m]) of
    /// ``tube`` (0 = outermost). Returns a dict: ``value`` (N,), ``tip_position`` (N, 3) [m],
    /// ``tip_angles`` (N, n) [rad], ``energy`` (N,) [J], ``stable`` (N,), ``snap`` (N,) (index
    /// into ``snaps``, -1 where none), and ``snaps``: a list of dicts with ``at`` (the fold's input
    /// value), ``bracket`` (its uncertainty), ``energy_released`` [J], ``before`` and ``after``
    /// (``Equilibrium``).
    #[pyo3(signature = (alpha, beta, *, input, tube, values))]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        alpha: &Bound<'py, PyAny>,
        beta: &Bound<'py, PyAny>,
        input: &str,
        tube: usize,
        values: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.robot.len();
        if tube >= n {
            return Err(value("tube", tube, &format!("this robot has tubes 0..{n}")));
        }
        let (input, unit) = match input {
            "alpha" => (Input::Alpha(tube), "rad"),
            "beta" => (Input::Beta(tube), "m"),
            _ => return Err(value("input", format!("{input:?}"), "expected \"alpha\" or \"beta\"")),
        };
        let (values, shape) = floats(values, "values", unit)?;
        if shape.len() != 1 || values.is_empty() || values.len() > MAX_SWEEP_VALUES {
            return Err(value(
                "values.shape",
                format!("{shape:?}"),
                &format!("expected (N,) with 1 ≤ N ≤ {MAX_SWEEP_VALUES}"),
            ));
        }
        let (cfgs, single) = configurations(alpha, beta, n)?;
        if !single {
            return Err(value("alpha.shape", "(N, n)", "a sweep starts from one configuration"));
        }
        let base = &cfgs[0];
        for v in &values {
            input.apply(base, *v).validate(&self.robot).map_err(from_core)?;
        }
        let c = Continuation { solver: self.options.shooting(), ..Continuation::default() };
        let robot = &self.robot;
        let sw = py
            .detach(|| {
                let start = c.start(robot, &input.apply(base, values[0]))?;
                c.sweep(robot, base, input, &values, start)
            })
            .map_err(from_core)?;
        let d = PyDict::new(py);
        let k = sw.steps.len();
        d.set_item("value", array(py, sw.steps.iter().map(|s| s.value).collect(), &[k])?)?;
        let eqs: Vec<&cannula_core::Equilibrium> = sw.steps.iter().map(|s| &s.equilibrium).collect();
        d.set_item("tip_position", rows3(py, eqs.iter().map(|e| e.shape.tip_position().into()))?)?;
        d.set_item("tip_angles", array(py, eqs.iter().flat_map(|e| e.tip_angles.clone()).collect(), &[k, n])?)?;
        d.set_item("energy", array(py, eqs.iter().map(|e| e.energy).collect(), &[k])?)?;
        d.set_item("stable", array(py, eqs.iter().map(|e| e.stability.stable).collect(), &[k])?)?;
        let snap: Vec<i64> = sw.steps.iter().map(|s| s.snap.map_or(-1, |i| i as i64)).collect();
        d.set_item("snap", array(py, snap, &[k])?)?;
        let snaps = PyList::empty(py);
        for s in &sw.snaps {
            let e = PyDict::new(py);
            e.set_item("at", s.at)?;
            e.set_item("bracket", s.bracket)?;
            e.set_item("energy_released", s.energy_released)?;
            e.set_item("before", equilibrium(py, &s.before, None, false, true)?)?;
            e.set_item("after", equilibrium(py, &s.after, None, true, true)?)?;
            snaps.append(e)?;
        }
        d.set_item("snaps", snaps)?;
        Ok(d)
    }

    /// Inverse kinematics: α and β that put the tip at ``target`` (3,) [m] (and its tangent along
    /// ``direction`` (3,), weighed by ``weight`` [m/rad]) on a stable equilibrium whose stability
    /// margin (1 at the tip, 0 at a fold) is at least ``margin``, with each tube's β within
    /// ``strokes`` (a list of (lo, hi) [m], outermost first; default: the whole tube), under a tip
    /// ``force`` [N] / ``moment`` [N·m], each solve's step chosen for a tip ``accuracy`` [m] (as
    /// ``cannula reach --accuracy-m``). Returns a dict: ``alpha`` (n,) [rad], ``beta`` (n,) [m],
    /// ``status`` ("reached", or why not: "limit", "margin", "workspace", "stopped"), ``error`` [m],
    /// ``direction_error`` [rad], ``margin``, ``iterations``, ``solves`` and ``equilibrium`` (an
    /// ``Equilibrium`` with the tip Jacobian and compliance).
    #[pyo3(signature = (target, *, direction = None, weight = 0.0, margin = 0.05, strokes = None, force = None, moment = None, accuracy = 1e-10))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call
    fn reach<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        direction: Option<&Bound<'py, PyAny>>,
        weight: f64,
        margin: f64,
        strokes: Option<Vec<(f64, f64)>>,
        force: Option<&Bound<'py, PyAny>>,
        moment: Option<&Bound<'py, PyAny>>,
        accuracy: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let target = cannula_core::reach::Target {
            position: vector3(target, "target", "m")?,
            direction: direction.map(|d| vector3(d, "direction", "1")).transpose()?,
            weight,
        };
        let loads = self.loads(force, moment)?;
        let setup = crate::reach::Setup::new(&self.robot, &self.options, (margin, accuracy), strokes, loads, None)?;
        crate::reach::solve(py, &self.robot, &setup, &target)
    }

    /// Follows the tip ``targets`` (N, 3) [m] in order from the actuator values ``alpha``, ``beta``
    /// (n,) (where the robot is) on one stable branch above ``margin``: each target reached by
    /// damped steps from the last state, each accepted only on the same branch; stops at the
    /// first target that cannot be followed without a snap. Returns a dict of the followed
    /// targets: ``alpha``, ``beta`` (K, n), ``tip`` (K, 3) [m], ``error`` (K,) [m], ``margin``
    /// (K,), and ``stopped`` (None, or ``target`` index, ``reason``, ``closest_error`` [m],
    /// ``closest_margin`` and ``fold``: where reason is ``margin``, the fold the path meets —
    /// ``alpha`` [rad], ``beta`` [m], ``tip`` [m], ``margin`` near 0 — else None).
    /// ``steps_per_target=k`` takes at most k steps per target
    /// (resolved-rate control: 1 is one Jacobian step per control tick) instead of converging.
    #[pyo3(signature = (targets, alpha, beta, *, margin = 0.05, strokes = None, force = None, moment = None, accuracy = 1e-10, steps_per_target = None))]
    #[allow(clippy::too_many_arguments)] // the keyword arguments of the Python call
    fn follow<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        alpha: &Bound<'py, PyAny>,
        beta: &Bound<'py, PyAny>,
        margin: f64,
        strokes: Option<Vec<(f64, f64)>>,
        force: Option<&Bound<'py, PyAny>>,
        moment: Option<&Bound<'py, PyAny>>,
        accuracy: f64,
        steps_per_target: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (t, shape) = floats(targets, "targets", "m")?;
        if shape.len() != 2 || shape[1] != 3 {
            return Err(value("targets.shape", format!("{shape:?}"), "must be (N, 3) [m]"));
        }
        let points: Vec<nalgebra::Vector3<f64>> =
            t.chunks(3).map(|p| nalgebra::Vector3::new(p[0], p[1], p[2])).collect();
        let (cfgs, single) = configurations(alpha, beta, self.robot.len())?;
        if !single {
            return Err(value("alpha, beta", "rows", "give one configuration (n,), the start"));
        }
        let loads = self.loads(force, moment)?;
        let setup =
            crate::reach::Setup::new(&self.robot, &self.options, (margin, accuracy), strokes, loads, Some(&cfgs[0]))?
                .with_path_steps(steps_per_target)?;
        crate::reach::follow(py, &self.robot, &setup, &cfgs[0], &points)
    }

    /// A branch follower for warm solves one configuration at a time (a control loop): each
    /// ``solve(alpha, beta)`` starts from the previous solution (tip only, step for ``accuracy``
    /// [m] at ``alpha``, ``beta``).
    #[pyo3(signature = (alpha, beta, *, accuracy = 1e-9))]
    fn follower(
        &self,
        py: Python<'_>,
        alpha: &Bound<'_, PyAny>,
        beta: &Bound<'_, PyAny>,
        accuracy: f64,
    ) -> PyResult<crate::follower::PyFollower> {
        let (cfgs, _) = configurations(alpha, beta, self.robot.len())?;
        cannula_core::batch::validate(&self.robot, &cfgs).map_err(from_core)?;
        let robot = &self.robot;
        let solver = py.detach(|| BatchSolver::for_accuracy(robot, &cfgs, accuracy)).map_err(from_core)?;
        Ok(crate::follower::PyFollower::new(self.robot.clone(), solver))
    }
}

/// The rows of a batch as a dict of arrays (see [`PyRobot::batch`]).
pub fn rows_dict<'py>(py: Python<'py>, rows: &[Row], n: usize) -> PyResult<Bound<'py, PyDict>> {
    let k = rows.len();
    let d = PyDict::new(py);
    let sol = || rows.iter().map(|r| &r.solution);
    d.set_item("tip_position", rows3(py, sol().map(|s| s.tip.position.into()))?)?;
    d.set_item("tip_frame", matrices3(py, sol().map(|s| s.tip.frame))?)?;
    d.set_item("tip_angles", array(py, sol().flat_map(|s| s.tip_angles.iter().copied()).collect(), &[k, n])?)?;
    d.set_item("energy", array(py, sol().map(|s| s.energy).collect(), &[k])?)?;
    d.set_item("stable", array(py, sol().map(|s| s.stability.stable).collect(), &[k])?)?;
    d.set_item("converged", array(py, sol().map(|s| s.convergence.converged).collect(), &[k])?)?;
    d.set_item("stability_measure", array(py, sol().map(|s| s.stability.measure).collect(), &[k])?)?;
    d.set_item("min_stability_measure", array(py, sol().map(|s| s.stability.min_measure).collect(), &[k])?)?;
    d.set_item("residual", array(py, sol().map(|s| s.convergence.residual).collect(), &[k])?)?;
    d.set_item("iterations", array(py, sol().map(|s| s.convergence.iterations as u32).collect(), &[k])?)?;
    d.set_item("follow", array(py, rows.iter().map(|r| follow_code(r.continuity)).collect(), &[k])?)?;
    Ok(d)
}

/// A batch's dict with its `step` [m] and, if given, the rows' `shapes`.
fn finish<'py, 'a>(
    py: Python<'py>,
    d: Bound<'py, PyDict>,
    step: f64,
    shapes: Option<impl Iterator<Item = &'a cannula_core::Shape>>,
) -> PyResult<Bound<'py, PyDict>> {
    d.set_item("step", step)?;
    if let Some(shapes) = shapes {
        let list = PyList::empty(py);
        for s in shapes {
            list.append(crate::solution::shape_dict(py, s)?)?;
        }
        d.set_item("shapes", list)?;
    }
    Ok(d)
}

/// The index of a row's continuity in `cannula.FOLLOW`.
pub fn follow_code(c: Continuity) -> i8 {
    match c {
        Continuity::Started => 0,
        Continuity::Continued => 1,
        Continuity::Restarted => 2,
        Continuity::Lost => 3,
    }
}
