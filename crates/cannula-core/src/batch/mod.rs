//! Many solves: a list of configurations (α and β moving) solved along the stable branch of the
//! bending-and-torsion model (shooting solver, any number of tubes), tip only or with the shape,
//! in parallel over chunks; and any model, or the loaded model, along a list one entry at a time
//! ([`ListSolver`], [`LoadedListSolver`]).
//!
//! Each row is warm-started from the previous row's solution with the predictor in α and β
//! ([`Linearisation::predict`]) and kept if Newton converges to a stable state within
//! `branch_jump` of the prediction ([`Continuity::Continued`]). Otherwise the branch has ended there (a
//! fold, or the list jumped too far): the full equilibrium search runs and the stable
//! equilibrium nearest to the prediction is taken ([`Continuity::Restarted`]); if there is none, the
//! row carries the unconverged or unstable attempt ([`Continuity::Lost`]: check it). The first row of
//! every chunk starts from the rigid guess, or from the search if that is not stable
//! ([`Continuity::Started`]).
//!
//! The list is cut into chunks of `chunk` rows whatever the thread count, so
//! [`BatchSolver::solve`] and [`BatchSolver::solve_parallel`] return the same rows.
//!
//! ```
//! use cannula_core::batch::{BatchSolver, Continuity, Output};
//! use cannula_core::catalogue::random_walk;
//!
//! // 400 configurations of a three-tube robot along a walk moving every α_i and β_i.
//! let (robot, cfgs) = random_walk(3, 400, 1);
//! let batch = BatchSolver::for_accuracy(&robot, &cfgs, 1e-9)?; // tip within 1 nm
//! let rows = batch.solve_parallel(&robot, &cfgs)?;
//! assert_eq!(rows.len(), 400);
//! assert!(rows.iter().all(|r| r.solution.convergence.converged && r.solution.stability.stable));
//! // Each chunk starts its own branch; every other row continued the previous one.
//! let started = rows.iter().filter(|r| r.continuity == Continuity::Started).count();
//! assert_eq!(started, 400usize.div_ceil(batch.chunk));
//! assert_eq!(rows.iter().filter(|r| r.continuity == Continuity::Continued).count(), 400 - started);
//! let tip = rows[17].solution.tip.position; // \[m\], plate frame
//! assert!(tip.z > 0.05);
//! // The same rows on one thread.
//! assert_eq!(batch.solve(&robot, &cfgs)?, rows);
//! # Ok::<(), cannula_core::Error>(())
//! ```

mod list;
mod loaded;

pub use list::ListSolver;
pub use loaded::LoadedListSolver;

use crate::branch::continues;
use crate::equilibrium::Equilibrium;
use crate::error::{Error, Result};
use crate::models::bending_torsion::{
    rigid_guess, Linearisation, Problem, SearchRange, ShootingSolver, StepChoice, TipSolution,
};
use crate::robot::{Configuration, Robot};
use crate::tolerance::BRANCH_JUMP;
use rayon::prelude::*;

/// What each row carries besides the tip.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Output {
    /// Tip pose, energy, stability, convergence (no shape: the fast mode).
    #[default]
    Tip,
    /// Also the whole equilibrium (shape, base twist rates).
    Shape,
}

/// How a row's solution relates to the previous row's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Continuity {
    /// First row of a chunk: rigid guess, or the search's lowest-energy stable equilibrium.
    Started,
    /// The previous row's stable branch, continued.
    Continued,
    /// The branch ended before this row (fold or a long jump); the search's stable equilibrium
    /// nearest to the prediction.
    Restarted,
    /// No stable equilibrium was found: the row holds the attempt (check its convergence and
    /// stability).
    Lost,
}

/// One solved row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The solution (tip, tip angles, energy, stability, convergence, Jacobians).
    pub solution: TipSolution,
    /// The full equilibrium with its shape ([`Output::Shape`] only).
    pub equilibrium: Option<Equilibrium>,
    /// Its relation to the previous row.
    pub continuity: Continuity,
}

/// Solves lists of configurations along the stable branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatchSolver {
    /// The shooting solver (step, tolerance, integrator).
    pub solver: ShootingSolver,
    /// Where the search looks when a chunk starts or a branch ends.
    pub search: SearchRange,
    /// Tip only or with the shape.
    pub output: Output,
    /// Rows per chunk (the unit of parallel work; results do not depend on the thread count).
    pub chunk: usize,
    /// Largest accepted distance between prediction and solution (max-norm of tip angles) \[rad\].
    pub branch_jump: f64,
}

impl Default for BatchSolver {
    fn default() -> Self {
        BatchSolver {
            solver: ShootingSolver::default(),
            search: SearchRange::default(),
            output: Output::Tip,
            chunk: 64,
            branch_jump: BRANCH_JUMP,
        }
    }
}

impl BatchSolver {
    /// The default batch solver with the integrator and step that reach `accuracy` \[m\] on the
    /// tip at the list's probe configurations with the least work
    /// ([`ShootingSolver::for_accuracy_any_on`]); an error if it cannot.
    pub fn for_accuracy(robot: &Robot, cfgs: &[Configuration], accuracy: f64) -> Result<BatchSolver> {
        let choice = ShootingSolver::default().for_accuracy_any_on(robot, cfgs, accuracy)?;
        Ok(BatchSolver { solver: reached(choice, accuracy)?, ..BatchSolver::default() })
    }

    /// Solves every configuration on this thread, chunk after chunk.
    pub fn solve(&self, robot: &Robot, cfgs: &[Configuration]) -> Result<Vec<Row>> {
        validate(robot, cfgs)?;
        Ok(cfgs.chunks(self.chunk.max(1)).flat_map(|c| self.solve_chunk(robot, c)).collect())
    }

    /// Solves every configuration, chunks in parallel on rayon's pool. Same rows as
    /// [`Self::solve`].
    pub fn solve_parallel(&self, robot: &Robot, cfgs: &[Configuration]) -> Result<Vec<Row>> {
        validate(robot, cfgs)?;
        let parts: Vec<Vec<Row>> = cfgs.par_chunks(self.chunk.max(1)).map(|c| self.solve_chunk(robot, c)).collect();
        Ok(parts.into_iter().flatten().collect())
    }

    /// One chunk along its branch (configurations already validated).
    pub fn solve_chunk(&self, robot: &Robot, cfgs: &[Configuration]) -> Vec<Row> {
        let mut rows: Vec<Row> = Vec::with_capacity(cfgs.len());
        for (k, cfg) in cfgs.iter().enumerate() {
            let prev = k.checked_sub(1).map(|j| (&cfgs[j], rows[j].solution.linearisation()));
            let row = self.next(robot, prev, cfg).unwrap_or_else(|e| unreachable!("validated before: {e}"));
            rows.push(row);
        }
        rows
    }

    /// The warm start alone: the row at `cfg` continuing `prev` (its configuration and
    /// linearisation) if Newton from the prediction converges to a stable state within
    /// `branch_jump`, else `None` (the branch ended; no search is run).
    pub fn follow(
        &self,
        robot: &Robot,
        prev: (&Configuration, Linearisation),
        cfg: &Configuration,
    ) -> Result<Option<Row>> {
        let prob = Problem::new(robot, cfg)?;
        let guess = prev.1.predict(prev.0, cfg);
        let row = self.solve_at(&prob, &guess, Continuity::Continued);
        Ok(self.accepts(&row, &guess).then_some(row))
    }

    fn accepts(&self, row: &Row, guess: &[f64]) -> bool {
        let s = &row.solution;
        continues(&s.convergence, &s.stability, &s.tip_angles, guess, self.branch_jump)
    }

    /// The row at `cfg` following `prev` ([`Self::follow`]), or starting a branch without one;
    /// where the branch ended, the search decides (see the module doc).
    pub fn next(
        &self,
        robot: &Robot,
        prev: Option<(&Configuration, Linearisation)>,
        cfg: &Configuration,
    ) -> Result<Row> {
        let prob = Problem::new(robot, cfg)?;
        let (guess, first) = match &prev {
            Some((pcfg, lin)) => (lin.predict(pcfg, cfg), Continuity::Continued),
            None => (rigid_guess(robot, cfg), Continuity::Started),
        };
        let attempt = self.solve_at(&prob, &guess, first);
        let s = &attempt.solution;
        if self.accepts(&attempt, &guess) || (prev.is_none() && s.convergence.converged && s.stability.stable) {
            return Ok(attempt);
        }
        // The branch ended (or the rigid guess found an unstable state): the search.
        let pick = self.solver.nearest_stable(&prob, &self.search, prev.is_some().then_some(guess.as_slice()));
        let continuity = if prev.is_some() { Continuity::Restarted } else { Continuity::Started };
        // The search's equilibria carry everything a row needs (tip, Jacobians): no new solve.
        Ok(match pick {
            Some(eq) => {
                let solution = TipSolution::from(&eq);
                Row { solution, equilibrium: (self.output == Output::Shape).then_some(eq), continuity }
            }
            None => Row { continuity: Continuity::Lost, ..attempt },
        })
    }

    fn solve_at(&self, prob: &Problem, guess: &[f64], continuity: Continuity) -> Row {
        match self.output {
            Output::Tip => {
                Row { solution: self.solver.solve_tip_linearised(prob, guess), equilibrium: None, continuity }
            }
            Output::Shape => {
                let eq = self.solver.solve_from(prob, guess);
                Row { solution: TipSolution::from(&eq), equilibrium: Some(eq), continuity }
            }
        }
    }
}

/// The chosen solver, or an error naming `accuracy` \[m\] where the choice did not reach it.
fn reached(choice: StepChoice, accuracy: f64) -> Result<ShootingSolver> {
    if !choice.reached {
        return Err(Error::invalid(
            crate::error::Field::Setting("accuracy"),
            accuracy,
            format!("is not reached with steps ≥ 10 µm (estimated {:.1e} m)", choice.estimated_error),
        ));
    }
    Ok(choice.solver)
}

/// Checks every configuration against the robot; the error names the first bad one's index.
pub fn validate(robot: &Robot, cfgs: &[Configuration]) -> Result<()> {
    for (index, c) in cfgs.iter().enumerate() {
        c.validate(robot).map_err(|e| Error::Configuration { index, source: Box::new(e) })?;
    }
    Ok(())
}
