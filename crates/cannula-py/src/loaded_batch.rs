//! `Robot.batch` under a tip force or moment: the loaded model along the list
//! (`cannula_core::batch::LoadedListSolver`), each row continued from the one before by its
//! tip Jacobian, chunks in parallel or not with the same rows.

use crate::errors::from_core;
use crate::robot::rows_dict;
use cannula_core::batch::{LoadedListSolver, Row};
use cannula_core::models::bending_torsion::{SearchRange, TipSolution};
use cannula_core::models::loaded::{LoadedEquilibrium, Loads};
use cannula_core::{Configuration, Robot};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The loaded rows of `cfgs` under `loads`, the integrator and step chosen for `accuracy` \[m\]
/// on the loaded tip (`LoadedListSolver::for_accuracy`; the tip Jacobian only: no compliance),
/// `rows_per_check` at a time between checks for Ctrl-C: the batch's dict (rows as unloaded) with
/// ``base_force`` (N, 3) \[N\] and ``base_moment`` (N, 3) [N·m], the plate's wrench on the
/// robot, the step [m] and the loaded equilibria (for their shapes).
pub fn solve<'py>(
    py: Python<'py>,
    robot: &Robot,
    (cfgs, loads, accuracy): (&[Configuration], &Loads, f64),
    search: SearchRange,
    (parallel, rows_per_check): (bool, usize),
) -> PyResult<(Bound<'py, PyDict>, f64, Vec<LoadedEquilibrium>)> {
    let mut list = py.detach(|| LoadedListSolver::for_accuracy(robot, cfgs, loads, accuracy)).map_err(from_core)?;
    list.sweeper.search = search;
    let chunk = list.chunk.max(1);
    let mut solved = Vec::with_capacity(cfgs.len());
    for block in cfgs.chunks(rows_per_check.div_ceil(chunk) * chunk) {
        let rows = py.detach(|| {
            if parallel {
                list.solve_parallel(robot, block, loads)
            } else {
                list.solve(robot, block, loads)
            }
        });
        solved.extend(rows.map_err(from_core)?);
        py.check_signals()?;
    }
    let rows: Vec<Row> = solved
        .iter()
        .map(|(e, continuity)| Row {
            solution: TipSolution::from(&e.equilibrium),
            equilibrium: None,
            continuity: *continuity,
        })
        .collect();
    let d = rows_dict(py, &rows, robot.len())?;
    let wrench = |f: fn(&LoadedEquilibrium) -> [f64; 3]| crate::arrays::rows3(py, solved.iter().map(|(e, _)| f(e)));
    d.set_item("base_force", wrench(|e| e.base_force.into())?)?;
    d.set_item("base_moment", wrench(|e| e.base_moment.into())?)?;
    let step = list.sweeper.solver.shooting.max_step;
    Ok((d, step, solved.into_iter().map(|(e, _)| e).collect()))
}
