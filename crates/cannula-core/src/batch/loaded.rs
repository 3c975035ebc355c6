//! The loaded model along a list of configurations (and loads), one entry at a time: the
//! previous loaded equilibrium is continued from the first-order predictor in α, β and the loads
//! (its sensitivities); a warm start that does not converge to a stable state has left the
//! branch, and the entry starts again ([`LoadedSweeper::start`]).

use super::Continuity;
use crate::error::Result;
use crate::models::bending_torsion::Problem;
use crate::models::loaded::{LoadedEquilibrium, LoadedSweeper, Loads};
use crate::robot::{Configuration, Robot};

/// The loaded model along a list, entry after entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadedListSolver {
    /// Solver and search of the loaded model.
    pub sweeper: LoadedSweeper,
}

impl LoadedListSolver {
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
        Ok(if e.equilibrium.convergence.converged && e.equilibrium.stability.stable {
            (e, Continuity::Continued)
        } else {
            (sw.start(robot, cfg, loads)?, Continuity::Restarted)
        })
    }
}
