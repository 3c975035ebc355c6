//! Studies: a scene's robot evaluated over many configurations — random or on a grid over every
//! α_i and β_i, optionally over design parameters — in deterministic shards. No files here: the
//! caller writes the [`Block`]s it gets (Parquet: `report::parquet`) and the recording.
//!
//! Row `r` of a study is a pure function of (scene, study, r): random rows draw from the
//! counter-based stream of the seed (`cannula_core::math::random`), grid rows from their index.
//! Rows are solved in chunks (random: one row per chunk, each from the rigid guess; grid: one
//! grid line per chunk, warm-started along it) and shards are cut on chunk boundaries, so the
//! shards of a study together are exactly the study, whatever their number.
//!
//! Under loads ([`Study::loads`]) each row is the loaded model's equilibrium
//! (`cannula_core::batch::LoadedListSolver`): a chunk's first row from the unloaded equilibrium
//! continued in the load, the rows after it from the previous row's tip Jacobian, at the step
//! chosen for the accuracy without the load.

pub mod design;
pub mod sampling;

pub use design::{DesignAxis, DesignParam};
pub use sampling::Sampling;

use cannula_core::batch::{BatchSolver, Continuity, LoadedListSolver, Row};
use cannula_core::models::bending_torsion::{
    rigid_guess, ClosedForm, SearchRange, ShootingSolver, StepChoice, TipSolution,
};
use cannula_core::models::loaded::{LoadedEquilibrium, LoadedStart, LoadedSweeper, Loads, Sensitivities};
use cannula_core::sweep::{rotation_check, Continuation};
use cannula_core::Problem;
use cannula_core::{Configuration, Robot};
use nalgebra::Vector3;
use rayon::prelude::*;
use std::borrow::Cow;
use std::ops::Range;

/// Where a study row looks for a stable equilibrium when the rigid guess is not one: a coarse
/// grid (8 starts per turn, at most 64), about 40× cheaper than the default search; a row where
/// it finds none is reported as `lost`. `--equilibria` counts with the default search.
pub const ROW_SEARCH: SearchRange = SearchRange { per_turn: 8, half_width: None, max_starts: 64 };

/// Finest tip accuracy a study may ask for, per metre of the longest tube [m/m]: below it the
/// step ladder compares solves whose difference is rounding error, and descends to the smallest
/// step on every probe before saying so (three-tube, 0.3 m: 1e-14 m is reached at 1.1 mm steps,
/// 3e-15 m at 0.23 mm, 1e-15 m not after 49 s).
pub const MIN_ACCURACY_PER_LENGTH: f64 = 5e-14;

/// The finest tip accuracy \[m\] a study of `robot` may ask for.
pub fn min_accuracy(robot: &Robot) -> f64 {
    MIN_ACCURACY_PER_LENGTH * robot.tubes().iter().map(|t| t.length()).fold(0.0, f64::max)
}

/// Rows of a study probed to choose the integration step for its accuracy.
pub const STEP_PROBES: u64 = 32;

/// Steps of the full turn of the innermost tube that decides `snap_free` per row.
pub const SNAP_CHECK_STEPS: usize = 72;

/// A study of one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// How rows are drawn.
    pub sampling: Sampling,
    /// Seed of the random stream.
    pub seed: u64,
    /// Range of every α_i \[rad\].
    pub alpha: (f64, f64),
    /// Half-width of every β_i's range around the scene's β_i \[m\] (0: β fixed).
    pub beta_span: f64,
    /// Design parameters varied with the configuration.
    pub design: Vec<DesignAxis>,
    /// Count every equilibrium of each row (the full search: slow; unloaded model only).
    pub equilibria: bool,
    /// Decide per row whether a full turn of the innermost tube snaps (slow; unloaded model
    /// only).
    pub snap_check: bool,
    /// The solver (its step chosen for the study's tip accuracy).
    pub batch: BatchSolver,
    /// Loads on every row: the loaded model is solved (`None`: the unloaded model).
    pub loads: Option<Loads>,
}

/// One row's inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct RowInput {
    /// Row index in the study.
    pub index: u64,
    /// Design values, in the order of [`Study::design`] \[SI\].
    pub design: Vec<f64>,
    /// The configuration.
    pub cfg: Configuration,
}

/// One evaluated row.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluated {
    /// Inputs.
    pub input: RowInput,
    /// The batch solver's row (tip, stability, convergence, branch relation).
    pub row: Row,
    /// Number of equilibria (with [`Study::equilibria`]).
    pub equilibria: Option<u32>,
    /// A full turn of the innermost tube from this configuration meets no fold (with
    /// [`Study::snap_check`]).
    pub snap_free: Option<bool>,
    /// Two tubes: the design at this row's β passes the closed form's snap-free test (√λ tan √λ
    /// < 1/b, `model.md`): no configuration of α snaps. `None` for other tube counts and under
    /// loads (the test is of the unloaded model).
    pub design_snap_free: Option<bool>,
    /// Under loads: what the plate exerts on the robot, force \[N\] and moment about the plate's
    /// origin [N·m] (world frame).
    pub base_wrench: Option<(Vector3<f64>, Vector3<f64>)>,
    /// Under loads, on the last row of a piece that ends inside its chunk: the loaded
    /// equilibrium the next piece continues from.
    carry: Option<Box<LoadedEquilibrium>>,
}

/// A block of evaluated rows, in row order.
pub type Block = Vec<Evaluated>;

impl Study {
    /// Number of rows.
    pub fn count(&self, robot: &Robot) -> u64 {
        self.sampling.count(self.axes(robot))
    }

    /// Sampled axes: design parameters, then β_i (if `beta_span` > 0), then α_i (the grid's
    /// fastest axes: a grid line turns the innermost tube at a fixed design).
    pub fn axes(&self, robot: &Robot) -> usize {
        robot.len() * if self.beta_span > 0.0 { 2 } else { 1 } + self.design.len()
    }

    /// Rows per chunk (the unit of warm starts, parallel work and sharding).
    pub fn chunk(&self) -> u64 {
        match self.sampling {
            Sampling::Random { .. } => 1,
            Sampling::Grid { per_axis } => per_axis as u64,
        }
    }

    /// The rows of shard `k` of `n` (0-based): whole chunks, the chunks split as evenly as
    /// possible.
    pub fn shard(&self, robot: &Robot, k: u64, n: u64) -> Range<u64> {
        let count = self.count(robot);
        let chunks = count.div_ceil(self.chunk());
        let at = |j: u64| ((chunks as u128 * j as u128 / n as u128) as u64 * self.chunk()).min(count);
        at(k)..at(k + 1)
    }

    /// The inputs of row `index`: unit coordinates u ∈ [0, 1) per axis mapped onto the ranges;
    /// β_{i+1} is clamped behind β_i (nested actuators) and in front of nothing (β ≤ 0).
    pub fn input(&self, robot: &Robot, base: &Configuration, index: u64) -> RowInput {
        let n = robot.len();
        let u = self.sampling.unit(self.seed, index, self.axes(robot));
        let nd = self.design.len();
        let design = self.design.iter().enumerate().map(|(d, a)| a.lo + (a.hi - a.lo) * u[d]).collect();
        let mut beta = base.beta.clone();
        let mut at = nd;
        if self.beta_span > 0.0 {
            for i in 0..n {
                let b = base.beta[i] + self.beta_span * (2.0 * u[at + i] - 1.0);
                beta[i] = if i > 0 { b.min(beta[i - 1]) } else { b.min(0.0) };
            }
            at += n;
        }
        let (lo, hi) = self.alpha;
        let alpha: Vec<f64> = (0..n).map(|i| lo + (hi - lo) * u[at + i]).collect();
        RowInput { index, design, cfg: Configuration { alpha, beta } }
    }

    /// The shooting solver whose integrator and step reach `accuracy` \[m\] on the tip at
    /// [`STEP_PROBES`] rows spread evenly over the whole study (each with its own design): for
    /// each of RK4, RK6 and RK8 the finest of the probes' steps, and of those the one with the
    /// least work per pass ([`ShootingSolver::least_work`]); the same in every shard. `None` if
    /// some probe cannot reach it with steps ≥ 10 µm. Under loads the steps are chosen for the
    /// loaded tip ([`LoadedSweeper::for_accuracy_above`]) at the probes with a stable loaded
    /// state; an error if none has one.
    pub fn solver_for(
        &self,
        robot: &Robot,
        base: &Configuration,
        accuracy: f64,
    ) -> cannula_core::Result<Option<ShootingSolver>> {
        let total = self.count(robot);
        let count = total.min(STEP_PROBES);
        let rows = (0..count)
            .map(|q| {
                let row = self.input(robot, base, q * total / count);
                Ok((design::apply(robot, &self.design, &row.design)?, row.cfg))
            })
            .collect::<cannula_core::Result<Vec<(Robot, Configuration)>>>()?;
        let probes = rows.iter().map(|(r, c)| Problem::new(r, c)).collect::<cannula_core::Result<Vec<_>>>()?;
        let finest = |choices: Vec<Option<StepChoice>>| {
            if choices.iter().all(Option::is_none) {
                return Err(cannula_core::Error::NoStableStart {
                    reason: format!("none of the {count} rows probed for the step has a stable state under the loads"),
                });
            }
            Ok(StepChoice::finest(choices.into_iter().flatten()).expect("a probe with a choice"))
        };
        let choice = ShootingSolver::default().least_work(&probes, |solver, floor| {
            let choices = probes.iter().map(|prob| match &self.loads {
                None => Ok(Some(solver.for_accuracy_above(prob, accuracy, floor))),
                Some(loads) => {
                    match self
                        .loaded_list()
                        .sweeper
                        .with_solver(solver)
                        .for_accuracy_above(prob, loads, accuracy, floor)
                    {
                        Err(cannula_core::Error::NoStableStart { .. }) => Ok(None),
                        other => other.map(Some),
                    }
                }
            });
            finest(choices.collect::<cannula_core::Result<Vec<_>>>()?)
        })?;
        Ok(choice.reached.then_some(choice.solver))
    }

    /// Evaluates rows `rows` (whole chunks; parallel over chunks), calling `progress(done)` as
    /// chunks finish.
    pub fn evaluate(
        &self,
        robot: &Robot,
        base: &Configuration,
        rows: Range<u64>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> cannula_core::Result<Block> {
        let starts: Vec<u64> = (rows.start..rows.end).step_by(self.chunk() as usize).collect();
        let parts: cannula_core::Result<Vec<Block>> = starts
            .par_iter()
            .map(|&s| {
                let end = (s + self.chunk()).min(rows.end);
                let out = self.evaluate_chunk(robot, base, s..end, None);
                progress(end - s);
                out
            })
            .collect();
        Ok(parts?.into_iter().flatten().collect())
    }

    /// Evaluates the study's rows `rows` in blocks of at most `max_rows` rows (at least one
    /// chunk, unless a chunk is longer: then its rows come in pieces, each warm-started from the
    /// piece before, so that the rows are those of [`Self::evaluate`]), handing each block to
    /// `sink` before the next is solved: memory is bounded by `max_rows`, not by the study.
    pub fn for_each_block<E: From<cannula_core::Error>>(
        &self,
        (robot, base): (&Robot, &Configuration),
        rows: Range<u64>,
        max_rows: u64,
        progress: &(dyn Fn(u64) + Sync),
        mut sink: impl FnMut(&Block) -> Result<(), E>,
    ) -> Result<(), E> {
        let chunk = self.chunk();
        let mut at = rows.start;
        let mut carry: Option<Evaluated> = None;
        while at < rows.end {
            let block = if chunk > max_rows {
                let end = (at + max_rows).min((at / chunk + 1) * chunk).min(rows.end);
                let prev = if at.is_multiple_of(chunk) { None } else { carry.take() };
                let block = self.evaluate_chunk(robot, base, at..end, prev)?;
                progress(end - at);
                at = end;
                carry = block.last().cloned();
                block
            } else {
                let end = (at + max_rows / chunk * chunk).min(rows.end);
                let block = self.evaluate(robot, base, at..end, progress)?;
                at = end;
                block
            };
            sink(&block)?;
        }
        Ok(())
    }

    /// Rows `rows` of one chunk in order, the first warm-started from `prev` (the chunk's row
    /// before them) if given.
    fn evaluate_chunk(
        &self,
        robot: &Robot,
        base: &Configuration,
        rows: Range<u64>,
        prev: Option<Evaluated>,
    ) -> cannula_core::Result<Block> {
        let mut out: Block = Vec::with_capacity((rows.end - rows.start) as usize);
        let mut warm: Option<LoadedEquilibrium> = prev.as_ref().and_then(|p| p.carry.as_deref().cloned());
        let ends_inside = !rows.end.is_multiple_of(self.chunk());
        for index in rows {
            let input = self.input(robot, base, index);
            let at_row = |e: cannula_core::Error| cannula_core::Error::Configuration {
                index: index as usize,
                source: Box::new(e),
            };
            // Without design axes every row has the scene's robot: no copy per row.
            let designed: Cow<Robot> = if self.design.is_empty() {
                Cow::Borrowed(robot)
            } else {
                Cow::Owned(design::apply(robot, &self.design, &input.design).map_err(at_row)?)
            };
            let designed: &Robot = &designed;
            let last = out.last().or(prev.as_ref());
            // A new design starts a new branch.
            let last = last.filter(|e| e.input.design == input.design);
            let (row, base_wrench) = match &self.loads {
                None => {
                    let prev = last.map(|e: &Evaluated| (&e.input.cfg, e.row.solution.linearisation()));
                    (self.batch.next(designed, prev, &input.cfg).map_err(at_row)?, None)
                }
                Some(loads) => {
                    let prev = last.zip(warm.as_ref()).map(|(e, w)| (&e.input.cfg, w));
                    let (row, e) = self.loaded_row(designed, prev, &input.cfg, loads).map_err(at_row)?;
                    let wrench = (e.base_force, e.base_moment);
                    // A lost row (no stable state) is no branch to continue.
                    warm = (row.continuity != Continuity::Lost).then_some(e);
                    (row, Some(wrench))
                }
            };
            let unloaded = self.loads.is_none();
            let equilibria = if self.equilibria {
                let prob = Problem::new(designed, &input.cfg).map_err(at_row)?;
                Some(self.batch.solver.equilibria(&prob, &SearchRange::default()).0.len() as u32)
            } else {
                None
            };
            let snap_free = if self.snap_check {
                let c = Continuation { solver: self.batch.solver, ..Continuation::default() };
                let (_, snaps) =
                    rotation_check(&c, designed, &input.cfg, designed.len() - 1, SNAP_CHECK_STEPS).map_err(at_row)?;
                Some(snaps == 0)
            } else {
                None
            };
            let design_snap_free = (unloaded && designed.len() == 2)
                .then(|| ClosedForm::new(designed, &input.cfg).map(|c| c.is_snap_free()))
                .transpose()
                .map_err(at_row)?;
            out.push(Evaluated { input, row, equilibria, snap_free, design_snap_free, base_wrench, carry: None });
        }
        if let (Some(last), true) = (out.last_mut(), ends_inside) {
            last.carry = warm.map(Box::new);
        }
        Ok(out)
    }

    /// The loaded list solver of the study's solver (RK6 at the default step before its step is
    /// chosen): the tip Jacobian only, the rows' coarse search.
    fn loaded_list(&self) -> LoadedListSolver {
        let mut sweeper =
            LoadedSweeper { search: ROW_SEARCH, ..LoadedSweeper::default() }.with_solver(self.batch.solver);
        sweeper.solver = sweeper.solver.returning(Sensitivities::Kinematic);
        LoadedListSolver::new(sweeper)
    }

    /// One loaded row following `prev` (or starting a branch) and its equilibrium. Where no
    /// stable loaded state is found the row is `lost` with the loaded Newton from the unloaded
    /// equilibrium at the rigid guess (unstable or unconverged, as reported).
    fn loaded_row(
        &self,
        robot: &Robot,
        prev: Option<(&Configuration, &LoadedEquilibrium)>,
        cfg: &Configuration,
        loads: &Loads,
    ) -> cannula_core::Result<(Row, LoadedEquilibrium)> {
        let list = self.loaded_list();
        let (e, continuity) = match list.next(robot, prev, cfg, loads) {
            Err(cannula_core::Error::NoStableStart { .. }) => {
                let prob = Problem::new(robot, cfg)?;
                let free = list.sweeper.solver.shooting.solve_from(&prob, &rigid_guess(robot, cfg));
                (list.sweeper.solver.solve(&prob, loads, &LoadedStart::from_equilibrium(&free))?, Continuity::Lost)
            }
            other => other?,
        };
        Ok((Row { solution: TipSolution::from(&e.equilibrium), equilibrium: None, continuity }, e))
    }
}

/// Label of a row's branch relation, as written in the results.
pub fn follow_label(f: Continuity) -> &'static str {
    match f {
        Continuity::Started => "started",
        Continuity::Continued => "continued",
        Continuity::Restarted => "restarted",
        Continuity::Lost => "lost",
    }
}
