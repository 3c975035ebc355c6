//! Tip predictions of the bending-and-torsion model for marker rows, each row warm-started from
//! its own last solution: what every residual evaluation of a calibration calls.

use crate::measurement::errors::Prediction;
use crate::measurement::input_model::{motion_signs, InputModel, MotionSigns};
use crate::measurement::markers::Marker;
use crate::measurement::MeasurementError;
use cannula_core::models::bending_torsion::{SearchRange, ShootingSolver, TipSolution};
use cannula_core::Problem;
use cannula_core::{Configuration, Robot};
use rayon::prelude::*;
use std::cell::RefCell;

type Result<T> = std::result::Result<T, MeasurementError>;

/// Tip predictions of the bending-and-torsion model for marker rows, warm-started from the
/// last solution of each row (a cache shared across evaluations).
pub struct Predictor<'a> {
    markers: &'a [Marker],
    signs: Vec<MotionSigns>,
    solver: ShootingSolver,
    cache: RefCell<Vec<Option<Vec<f64>>>>,
}

impl<'a> Predictor<'a> {
    /// A predictor for `markers` (time-ordered, for the motion signs) with the scene's shooting
    /// solver (the one `solve` uses, so that both give the same tips).
    pub fn new(markers: &'a [Marker], solver: ShootingSolver) -> Predictor<'a> {
        Predictor { markers, signs: motion_signs(markers), solver, cache: RefCell::new(vec![None; markers.len()]) }
    }

    /// The marker rows predicted.
    pub fn markers(&self) -> &'a [Marker] {
        self.markers
    }

    /// Predictions for `rows`; fails if a row has no converged stable equilibrium near its guess.
    /// Rows are solved in parallel; each depends only on its own warm start, so the result does
    /// not depend on the thread count (the first failing row, in the order given, is reported).
    pub fn predict(&self, robot: &Robot, input: &InputModel, rows: &[usize]) -> Result<Vec<Prediction>> {
        let effective = input.effective(self.markers, &self.signs);
        let guard = self.cache.borrow();
        let (solver, markers, cache): (_, _, &[Option<Vec<f64>>]) = (&self.solver, self.markers, &guard);
        let solved: Vec<Result<(Prediction, Vec<f64>)>> = rows
            .par_iter()
            .map(|&r| row_tip(solver, robot, &effective[r], cache[r].as_deref(), markers[r].row))
            .collect();
        drop(guard);
        let mut cache = self.cache.borrow_mut();
        let mut out = Vec::with_capacity(rows.len());
        for (&r, solution) in rows.iter().zip(solved) {
            let (prediction, tip_angles) = solution?;
            out.push(prediction);
            cache[r] = Some(tip_angles);
        }
        Ok(out)
    }
}

/// The prediction and tip angles of the marker row labelled `row` at configuration `cfg`: Newton
/// from the warm start, else from the rigid guess, else the full search's stable equilibrium
/// nearest the warm start.
fn row_tip(
    solver: &ShootingSolver,
    robot: &Robot,
    cfg: &Configuration,
    warm: Option<&[f64]>,
    row: usize,
) -> Result<(Prediction, Vec<f64>)> {
    let prob = Problem::new(robot, cfg)?;
    let guesses = warm.into_iter().chain(std::iter::once(cfg.alpha.as_slice()));
    // Tip only: the tip pass gives the shape pass's tip and frame (tested to 1e-14 m).
    let accept = |e: &TipSolution| e.convergence.converged && e.stability.stable;
    // The search's equilibrium carries the tip at this solver's step: no new solve.
    let searched = || solver.nearest_stable(&prob, &SearchRange::default(), warm).map(|e| TipSolution::from(&e));
    let e = guesses.map(|g| solver.solve_tip(&prob, g)).find(accept).or_else(searched);
    let e = e.ok_or_else(|| MeasurementError::Fit {
        reason: format!("row {row}: no converged stable equilibrium (warm start, rigid guess and the full search)"),
    })?;
    Ok((Prediction::of_tip(&e, &prob.layout), e.tip_angles))
}
