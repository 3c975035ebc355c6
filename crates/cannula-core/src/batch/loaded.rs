//! The loaded model along a list of configurations (and loads), one entry at a time: the
//! previous loaded equilibrium is continued from the first-order predictor in α, β and the loads
//! (its sensitivities); a warm start that does not converge to a stable state, or lands farther
//! than the sweeper's `branch_jump` from the predicted tip angles, has left the branch, and the
//! entry starts again ([`LoadedSweeper::start`]). Whole lists run chunk by
//! chunk, in parallel or not, with the same rows ([`LoadedListSolver::solve_parallel`]).

use super::{validate, Continuity};
use crate::branch::continues;
use crate::error::Result;
use crate::models::bending_torsion::Problem;
use crate::models::loaded::{LoadedEquilibrium, LoadedSweeper, Loads, Sensitivities};
use crate::robot::{Configuration, Robot};
use rayon::prelude::*;

/// The loaded model along a list, entry after entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadedListSolver {
    /// Solver and search of the loaded model.
    pub sweeper: LoadedSweeper,
    /// Rows per chunk of a whole list (each chunk starts its own branch; the unit of parallel
    /// work, so results do not depend on the thread count).
    pub chunk: usize,
}

impl LoadedListSolver {
    /// The list solver of `sweeper` with chunks of 64 rows.
    pub fn new(sweeper: LoadedSweeper) -> LoadedListSolver {
        LoadedListSolver { sweeper, chunk: 64 }
    }

    /// The list solver (chunks of 64 rows, the tip Jacobian only: no compliance) with the
    /// integrator and step that reach `accuracy` \[m\] on the loaded tip under `loads` at the
    /// list's probe configurations with the least work ([`LoadedSweeper::for_accuracy_any_on`]);
    /// an error if it cannot, or where a probe has no stable loaded state.
    pub fn for_accuracy(
        robot: &Robot,
        cfgs: &[Configuration],
        loads: &Loads,
        accuracy: f64,
    ) -> Result<LoadedListSolver> {
        let sweeper = LoadedSweeper::default();
        let shooting = super::reached(sweeper.for_accuracy_any_on(robot, cfgs, loads, accuracy)?, accuracy)?;
        let mut sweeper = sweeper.with_solver(shooting);
        sweeper.solver = sweeper.solver.returning(Sensitivities::Kinematic);
        Ok(LoadedListSolver::new(sweeper))
    }

    /// Every configuration of `cfgs` under `loads`, chunk after chunk on this thread: the loaded
    /// equilibrium of each row (wrench, tip Jacobian, compliance) and how it relates to the row
    /// before. Fails on an invalid configuration (named by its index) or when a chunk's first row
    /// has no stable start.
    pub fn solve(
        &self,
        robot: &Robot,
        cfgs: &[Configuration],
        loads: &Loads,
    ) -> Result<Vec<(LoadedEquilibrium, Continuity)>> {
        self.solve_all(robot, cfgs, loads, false)
    }

    /// [`Self::solve`] with the chunks in parallel on rayon's pool: the same rows.
    pub fn solve_parallel(
        &self,
        robot: &Robot,
        cfgs: &[Configuration],
        loads: &Loads,
    ) -> Result<Vec<(LoadedEquilibrium, Continuity)>> {
        self.solve_all(robot, cfgs, loads, true)
    }

    fn solve_all(
        &self,
        robot: &Robot,
        cfgs: &[Configuration],
        loads: &Loads,
        parallel: bool,
    ) -> Result<Vec<(LoadedEquilibrium, Continuity)>> {
        validate(robot, cfgs)?;
        let (n, chunk) = (self.chunk.max(1), |c: &[Configuration]| self.solve_chunk(robot, c, loads));
        let parts: Result<Vec<_>> =
            if parallel { cfgs.par_chunks(n).map(chunk).collect() } else { cfgs.chunks(n).map(chunk).collect() };
        Ok(parts?.into_iter().flatten().collect())
    }

    fn solve_chunk(
        &self,
        robot: &Robot,
        cfgs: &[Configuration],
        loads: &Loads,
    ) -> Result<Vec<(LoadedEquilibrium, Continuity)>> {
        let mut rows: Vec<(LoadedEquilibrium, Continuity)> = Vec::with_capacity(cfgs.len());
        for (k, cfg) in cfgs.iter().enumerate() {
            let prev = k.checked_sub(1).map(|j| (&cfgs[j], &rows[j].0));
            let row = self.next(robot, prev, cfg, loads)?;
            rows.push(row);
        }
        Ok(rows)
    }

    /// The loaded equilibrium at `cfg` under `loads` following `prev` (the previous entry's
    /// configuration and loaded equilibrium, whose loads it holds).
    pub fn next(
        &self,
        robot: &Robot,
        prev: Option<(&Configuration, &LoadedEquilibrium)>,
        cfg: &Configuration,
        loads: &Loads,
    ) -> Result<(LoadedEquilibrium, Continuity)> {
        let sw = &self.sweeper;
        let Some((pcfg, p)) = prev else {
            return Ok((sw.start(robot, cfg, loads)?, Continuity::Started));
        };
        let prob = Problem::new(robot, cfg)?;
        let guess = p.sensitivity.predict(&p.start, (pcfg, &p.loads), (cfg, loads));
        let e = sw.solver.solve(&prob, loads, &guess)?;
        let q = &e.equilibrium;
        Ok(if continues(&q.convergence, &q.stability, &e.start.tip_angles, &guess.tip_angles, sw.branch_jump) {
            (e, Continuity::Continued)
        } else {
            (sw.start(robot, cfg, loads)?, Continuity::Restarted)
        })
    }
}
