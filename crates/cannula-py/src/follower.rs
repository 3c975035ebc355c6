//! `cannula.Follower`: warm solves one configuration at a time along the stable branch (a
//! control loop), each from the previous solution, with what the batch reports per row.

use crate::arrays::{array, floats, matrices3};
use crate::errors::{from_core, value};
use cannula_core::batch::{BatchSolver, Row};
use cannula_core::{Configuration, Robot};
use pyo3::prelude::*;
use std::sync::Mutex;

/// Follows the stable branch of the bending-and-torsion model one configuration at a time.
/// ``solve(alpha, beta)`` → ``TipResult`` (tip only), warm started from the previous call.
#[pyclass(module = "cannula", name = "Follower", frozen)]
pub struct PyFollower {
    robot: Robot,
    solver: BatchSolver,
    previous: Mutex<Option<(Configuration, Row)>>,
}

impl PyFollower {
    pub fn new(robot: Robot, solver: BatchSolver) -> PyFollower {
        PyFollower { robot, solver, previous: Mutex::new(None) }
    }
}

/// One configuration of ``alpha``, ``beta`` for `n` tubes, read directly from float64 arrays.
fn configuration(alpha: &Bound<'_, PyAny>, beta: &Bound<'_, PyAny>, n: usize) -> PyResult<Configuration> {
    let one = |obj: &Bound<'_, PyAny>, arg: &str, unit: &str| -> PyResult<Vec<f64>> {
        let (v, shape) = floats(obj, arg, unit)?;
        if shape != [n] {
            return Err(value(&format!("{arg}.shape"), format!("{shape:?}"), &format!("expected ({n},)")));
        }
        Ok(v)
    };
    Ok(Configuration { alpha: one(alpha, "alpha", "rad")?, beta: one(beta, "beta", "m")? })
}

#[pymethods]
impl PyFollower {
    /// The tip at ``alpha`` (n,) [rad], ``beta`` (n,) [m], continuing the previous call's branch
    /// (the first call, or one after a fold, runs the equilibrium search).
    fn solve(&self, py: Python<'_>, alpha: &Bound<'_, PyAny>, beta: &Bound<'_, PyAny>) -> PyResult<TipResult> {
        let cfg = configuration(alpha, beta, self.robot.len())?;
        let mut prev = self.previous.lock().map_err(|_| value("follower", "poisoned", "a previous call panicked"))?;
        let row = py
            .detach(|| {
                let p = prev.as_ref().map(|(c, r)| (c, r.solution.linearisation()));
                self.solver.next(&self.robot, p, &cfg)
            })
            .map_err(from_core)?;
        *prev = Some((cfg, row.clone()));
        Ok(TipResult { row })
    }

    /// The integration step the follower uses [m].
    #[getter]
    fn step(&self) -> f64 {
        self.solver.solver.max_step
    }
}

/// The tip of one warm solve: arrays are made when read.
#[pyclass(module = "cannula", name = "TipResult", frozen)]
pub struct TipResult {
    row: Row,
}

#[pymethods]
impl TipResult {
    /// Tip position (3,) [m].
    #[getter]
    fn tip_position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let p = self.row.solution.tip.position;
        array(py, vec![p.x, p.y, p.z], &[3])
    }
    /// Bishop frame at the tip (3, 3), columns x, y, tangent.
    #[getter]
    fn tip_frame<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        matrices3(py, std::iter::once(self.row.solution.tip.frame))?.call_method1("reshape", ((3, 3),))
    }
    /// ψ_i at each tube's tip (n,) [rad].
    #[getter]
    fn tip_angles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let a = &self.row.solution.tip_angles;
        array(py, a.clone(), &[a.len()])
    }
    /// Stored elastic energy [J].
    #[getter]
    fn energy(&self) -> f64 {
        self.row.solution.energy
    }
    /// Local energy minimum.
    #[getter]
    fn stable(&self) -> bool {
        self.row.solution.stability.stable
    }
    /// Smallest stability measure along the backbone.
    #[getter]
    fn min_stability_measure(&self) -> f64 {
        self.row.solution.stability.min_measure
    }
    /// Newton converged.
    #[getter]
    fn converged(&self) -> bool {
        self.row.solution.convergence.converged
    }
    /// Final residual [rad].
    #[getter]
    fn residual(&self) -> f64 {
        self.row.solution.convergence.residual
    }
    /// Newton iterations.
    #[getter]
    fn iterations(&self) -> usize {
        self.row.solution.convergence.iterations
    }
    /// How it relates to the previous call: started, continued, restarted or lost.
    #[getter]
    fn follow(&self) -> &'static str {
        crate::FOLLOW[crate::robot::follow_code(self.row.continuity) as usize]
    }
    fn __repr__(&self) -> String {
        let p = self.row.solution.tip.position * 1e3;
        let stable = if self.stable() { "stable" } else { "UNSTABLE" };
        let converged = if self.converged() { "converged" } else { "NOT converged" };
        format!("TipResult(tip [{:.3}, {:.3}, {:.3}] mm, {}, {stable}, {converged})", p.x, p.y, p.z, self.follow())
    }
}
