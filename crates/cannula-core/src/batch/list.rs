//! Any model along a list of configurations, one entry at a time: what a scene's list (or its
//! marker rows) asks of each model. The bending-and-torsion shooting model continues the previous
//! entry's equilibrium from the predictor in α and β ([`BatchSolver::follow`]); every other model
//! (and a branch that ended) runs its full search ([`solve`]) and takes the stable equilibrium
//! nearest to the previous tip angles.
//!
//! ```
//! use cannula_core::batch::{Continuity, ListSolver};
//! use cannula_core::catalogue::cross_check;
//! use cannula_core::{Configuration, ModelKind, SolveOptions};
//!
//! let (robot, cfg) = cross_check();
//! let list = ListSolver { model: ModelKind::BendingOnly, options: SolveOptions::default(), others: false };
//! let (first, continuity) = list.next(&robot, None, &cfg)?;
//! assert_eq!(continuity, Continuity::Started);
//! // The outer tube turned by 0.1 rad: the same branch, continued.
//! let turned = Configuration { alpha: vec![cfg.alpha[0] + 0.1, cfg.alpha[1]], ..cfg.clone() };
//! let (_, continuity) = list.next(&robot, Some((&cfg, first.selected())), &turned)?;
//! assert_eq!(continuity, Continuity::Continued);
//! # Ok::<(), cannula_core::Error>(())
//! ```

use super::{BatchSolver, Continuity, Output};
use crate::equilibrium::Equilibrium;
use crate::error::Result;
use crate::math::max_abs_diff;
use crate::models::bending_torsion::{predict_from, Linearisation};
use crate::models::{solve, ModelKind, ModelSolution, SolveOptions};
use crate::robot::{Configuration, Robot};
use crate::tolerance::BRANCH_JUMP;

/// One model along a list, entry after entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ListSolver {
    /// The model.
    pub model: ModelKind,
    /// Step, solver and search of the models.
    pub options: SolveOptions,
    /// Also run the full search where the branch continued, and list its other equilibria after
    /// the followed one (off for hundreds of marker rows: the continued branch only).
    pub others: bool,
}

impl ListSolver {
    /// The solution at `cfg` following `prev` (the previous entry's configuration and selected
    /// equilibrium). A converged, stable warm start is the selected equilibrium; without one, the
    /// full search decides. The entry counts as [`Continuity::Restarted`] when the selected tip angles
    /// lie more than [`BRANCH_JUMP`] + 2·max|δα| from the prediction off the previous entry (a
    /// heuristic: a list gives no path between its entries; a sweep locates folds exactly).
    pub fn next(
        &self,
        robot: &Robot,
        prev: Option<(&Configuration, &Equilibrium)>,
        cfg: &Configuration,
    ) -> Result<(ModelSolution, Continuity)> {
        let sol = self.solve(robot, prev, cfg)?;
        let continuity = match prev {
            None => Continuity::Started,
            Some((pcfg, peq)) => {
                let d = max_abs_diff(&sol.selected().tip_angles, &predict_from(peq, pcfg, cfg));
                if d > BRANCH_JUMP + 2.0 * max_abs_diff(&cfg.alpha, &pcfg.alpha) {
                    Continuity::Restarted
                } else {
                    Continuity::Continued
                }
            }
        };
        Ok((sol, continuity))
    }

    fn solve(
        &self,
        robot: &Robot,
        prev: Option<(&Configuration, &Equilibrium)>,
        cfg: &Configuration,
    ) -> Result<ModelSolution> {
        let opts = &self.options;
        let numeric = self.model == ModelKind::BendingTorsion && !opts.uses_closed_form(robot);
        if let (true, Some((pcfg, peq))) = (numeric, prev) {
            let batch = BatchSolver {
                solver: opts.shooting(),
                search: opts.search,
                output: Output::Shape,
                branch_jump: f64::INFINITY,
                ..BatchSolver::default()
            };
            let row = batch.follow(robot, (pcfg, Linearisation::of(peq)), cfg)?;
            if let Some(eq) = row.and_then(|r| r.equilibrium) {
                let sol = ModelSolution::followed(self.model, eq);
                return Ok(if self.others {
                    sol.with_others(solve(robot, cfg, self.model, None, opts, None)?.into_found())
                } else {
                    sol
                });
            }
        }
        solve(robot, cfg, self.model, None, opts, prev.map(|p| p.1.tip_angles.as_slice()))
    }
}
