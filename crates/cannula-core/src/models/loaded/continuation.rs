//! Sweeps under load: an actuator input with the loads held, or the load scale t (loads = t ×
//! the scene's loads) with the actuators held, followed with the same fold bisection and
//! snapping as the unloaded sweeps ([`crate::sweep::advance`]).
//!
//! Equilibria under load are found from the unloaded ones: every equilibrium of the unloaded
//! search is continued in the load ([`LoadedSolver::solve_ramped`]), and Newton runs from a grid
//! of tip angles around each ([`LoadedSweeper::near`]) for the branches a ramp cannot reach.

use super::loads::Loads;
use super::solver::{LoadedEquilibrium, LoadedSolver, LoadedStart};
use crate::error::{Error, Result};
use crate::math::max_abs_diff;
use crate::models::bending_torsion::{rigid_guess, Problem, SearchRange, ShootingSolver};
use crate::robot::{Configuration, Robot};
use crate::sweep::{advance, sweep_branch, Advanced, Input, Sweep, Sweepable};
use crate::tolerance::BRANCH_JUMP;

/// Grid points per turn of each tip angle around a fold state.
pub const NEAR_PER_TURN: usize = 8;
/// Most Newton starts around a fold state.
pub const NEAR_STARTS: usize = 256;
/// Newton steps a start around a fold state gets.
pub const NEAR_ITERATIONS: usize = 20;

/// Integration step of the starts of [`LoadedSweeper::near`] \[m\] (or the solver's own, if
/// coarser): each root found is polished at the solver's step, so only which basin a start falls
/// into depends on it.
pub const NEAR_SEARCH_STEP: f64 = 2e-3;

/// Roots of the coarse search closer than this are one root \[rad\] (the coarse step moves a root
/// by far less).
const NEAR_SAME_ROOT: f64 = 1e-4;

/// What a loaded sweep drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize),
    serde(rename_all = "snake_case", tag = "kind", content = "tube")
)]
pub enum LoadedInput {
    /// Rotation α_i of tube i \[rad\].
    Alpha(usize),
    /// Base position β_i of tube i \[m\].
    Beta(usize),
    /// The load scale t \[1\]: every load of the scene multiplied by t.
    LoadScale,
}

impl LoadedInput {
    /// The actuator input this is, if it is one (not the load scale).
    pub fn actuator(&self) -> Option<Input> {
        match *self {
            LoadedInput::Alpha(i) => Some(Input::Alpha(i)),
            LoadedInput::Beta(i) => Some(Input::Beta(i)),
            LoadedInput::LoadScale => None,
        }
    }

    /// The configuration with this input set to `v` (a load sweep holds the actuators).
    pub fn configuration(&self, cfg: &Configuration, v: f64) -> Configuration {
        match self.actuator() {
            Some(input) => input.apply(cfg, v),
            None => cfg.clone(),
        }
    }

    /// The configuration and loads with this input set to `v`.
    pub fn apply(&self, cfg: &Configuration, loads: &Loads, v: f64) -> (Configuration, Loads) {
        let loads = if *self == LoadedInput::LoadScale { loads.scaled(v) } else { loads.clone() };
        (self.configuration(cfg, v), loads)
    }
}

/// Branch following and sweeps of the loaded model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadedSweeper {
    /// The solver.
    pub solver: LoadedSolver,
    /// Largest accepted distance between predicted and corrected tip angles \[rad\].
    pub branch_jump: f64,
    /// Fold location tolerance on the input [rad, m or 1].
    pub fold_tolerance: f64,
    /// Where the unloaded search looks for equilibria to continue in the load.
    pub search: SearchRange,
}

impl Default for LoadedSweeper {
    fn default() -> Self {
        LoadedSweeper {
            solver: LoadedSolver::default(),
            branch_jump: BRANCH_JUMP,
            fold_tolerance: 1e-7,
            search: SearchRange::default(),
        }
    }
}

impl LoadedSweeper {
    /// The sweeper of the models' options: their shooting solver (step, integrator, tolerance)
    /// and search range.
    pub fn of(opts: &crate::models::SolveOptions) -> LoadedSweeper {
        LoadedSweeper { search: opts.search, ..LoadedSweeper::default() }.with_solver(opts.shooting())
    }

    /// This sweeper with the step, integrator, tolerance and iteration limit of `shooting`.
    pub fn with_solver(self, shooting: crate::models::bending_torsion::ShootingSolver) -> LoadedSweeper {
        LoadedSweeper { solver: LoadedSolver { shooting, ..self.solver }, ..self }
    }

    /// Every equilibrium found under `loads` at `cfg`, sorted by potential energy: each
    /// equilibrium of the unloaded search continued in the load, and the grid of [`Self::near`]
    /// around each of them and around `near` (a nearby loaded state, e.g. at a fold). The grids
    /// find the branches a ramp cannot reach: one that folds in the load before the full load
    /// (the ramp stops there) and one born under load (no unloaded state to ramp from).
    /// Converged ones only, duplicates removed.
    pub fn equilibria(
        &self,
        robot: &Robot,
        cfg: &Configuration,
        loads: &Loads,
        near: Option<&LoadedStart>,
    ) -> Result<Vec<LoadedEquilibrium>> {
        self.search(robot, cfg, loads, near, false)
    }

    /// [`Self::equilibria`]; with `until_stable`, the grids only where no ramp ends stable.
    fn search(
        &self,
        robot: &Robot,
        cfg: &Configuration,
        loads: &Loads,
        near: Option<&LoadedStart>,
        until_stable: bool,
    ) -> Result<Vec<LoadedEquilibrium>> {
        let prob = Problem::new(robot, cfg)?;
        let (unloaded, _) = self.solver.shooting.equilibria(&prob, &self.search);
        let none = Loads::none(robot.len());
        let mut out: Vec<LoadedEquilibrium> = Vec::new();
        let keep = |found: Vec<LoadedEquilibrium>, out: &mut Vec<LoadedEquilibrium>| {
            for le in found {
                let known = out.iter().any(|o| {
                    max_abs_diff(&o.equilibrium.tip_angles, &le.equilibrium.tip_angles)
                        < crate::tolerance::SAME_EQUILIBRIUM
                });
                if le.equilibrium.convergence.converged && !known {
                    out.push(le);
                }
            }
        };
        let starts: Vec<LoadedStart> = unloaded.iter().map(LoadedStart::from_equilibrium).collect();
        for start in &starts {
            keep(vec![self.solver.solve_ramped(&prob, loads, (&none, start))?], &mut out);
        }
        if !(until_stable && out.iter().any(|e| e.equilibrium.stability.stable)) {
            for start in starts.iter().chain(near) {
                keep(self.near(robot, cfg, loads, start)?, &mut out);
            }
        }
        out.sort_by(|a, b| a.potential_energy().total_cmp(&b.potential_energy()));
        Ok(out)
    }

    /// Equilibria near a state: Newton (at most 20 steps, no shape, at a 2 mm step) from `near`'s
    /// tip frame with its tip angles moved on a grid of 8 points per turn for each tube (at most
    /// 256 starts, in parallel); the distinct converged ones polished at the solver's step, with their full
    /// equilibrium.
    pub fn near(
        &self,
        robot: &Robot,
        cfg: &Configuration,
        loads: &Loads,
        near: &LoadedStart,
    ) -> Result<Vec<LoadedEquilibrium>> {
        use rayon::prelude::*;
        let prob = Problem::new(robot, cfg)?;
        let n = robot.len();
        let total = NEAR_PER_TURN.saturating_pow(n as u32).min(NEAR_STARTS);
        // The starts converge at a coarse step (their roots are then polished at the solver's own
        // step), in parallel; results are taken in start order, so the outcome does not depend on
        // the thread count.
        let coarse = LoadedSolver {
            shooting: ShootingSolver {
                max_step: self.solver.shooting.max_step.max(NEAR_SEARCH_STEP),
                ..self.solver.shooting
            },
            ..self.solver
        };
        let start = |code: usize| {
            let mut x = near.clone();
            let mut c = code;
            for a in x.tip_angles.iter_mut() {
                // Offsets 0, +1, −1, +2, … steps of the grid, nearest first.
                let j = (c % NEAR_PER_TURN) as i64;
                let k = if j % 2 == 1 { (j + 1) / 2 } else { -(j / 2) };
                *a += std::f64::consts::TAU * k as f64 / NEAR_PER_TURN as f64;
                c /= NEAR_PER_TURN;
            }
            x
        };
        let converged: Vec<Option<LoadedStart>> = (0..total)
            .into_par_iter()
            .map(|code| coarse.converge(&prob, loads, &start(code), NEAR_ITERATIONS))
            .collect::<Result<_>>()?;
        let mut found: Vec<LoadedStart> = Vec::new();
        for x in converged.into_iter().flatten() {
            if !found.iter().any(|f| max_abs_diff(&f.tip_angles, &x.tip_angles) < NEAR_SAME_ROOT) {
                found.push(x);
            }
        }
        let polished: Vec<LoadedEquilibrium> =
            found.par_iter().map(|x| self.solver.solve(&prob, loads, x)).collect::<Result<_>>()?;
        let mut out: Vec<LoadedEquilibrium> = Vec::new();
        for e in polished {
            let known = out.iter().any(|o| {
                max_abs_diff(&o.equilibrium.tip_angles, &e.equilibrium.tip_angles) < crate::tolerance::SAME_EQUILIBRIUM
            });
            if e.equilibrium.convergence.converged && !known {
                out.push(e);
            }
        }
        Ok(out)
    }

    /// The stable equilibrium to start from at `cfg` under `loads`: the torsionally rigid guess
    /// corrected without load and continued in the load, else the lowest stable one of the
    /// unloaded equilibria continued in the load, else of [`Self::equilibria`] (the grids).
    pub fn start(&self, robot: &Robot, cfg: &Configuration, loads: &Loads) -> Result<LoadedEquilibrium> {
        let prob = Problem::new(robot, cfg)?;
        let unloaded = self.solver.shooting.solve_from(&prob, &rigid_guess(robot, cfg));
        if unloaded.convergence.converged && unloaded.stability.stable {
            let none = Loads::none(robot.len());
            let le = self.solver.solve_ramped(&prob, loads, (&none, &LoadedStart::from_equilibrium(&unloaded)))?;
            if le.equilibrium.convergence.converged && le.equilibrium.stability.stable {
                return Ok(le);
            }
        }
        self.search(robot, cfg, loads, None, true)?.into_iter().find(|e| e.equilibrium.stability.stable).ok_or_else(
            || Error::NoStableStart {
                reason: "under these loads, neither the unloaded equilibrium continued in the load nor any loaded \
                         equilibrium of the search is stable"
                    .into(),
            },
        )
    }

    /// Sweeps `input` through `values` from the stable equilibrium `start` at `values[0]`.
    pub fn sweep(
        &self,
        robot: &Robot,
        (cfg, loads): (&Configuration, &Loads),
        input: LoadedInput,
        values: &[f64],
        start: LoadedEquilibrium,
        progress: &dyn Fn(usize),
    ) -> Result<Sweep<LoadedEquilibrium, LoadedInput>> {
        let branch = Loaded { s: self, robot, cfg, loads, input };
        sweep_branch(&branch, input, values, start, self.fold_tolerance, progress)
    }

    /// One step of a sweep of `input` (base configuration and loads `cfg`, `loads`) from the
    /// stable equilibrium `from.1` at `from.0` to `v`, with the snaps on the way.
    pub fn advance(
        &self,
        robot: &Robot,
        (cfg, loads): (&Configuration, &Loads),
        input: LoadedInput,
        from: (f64, &LoadedEquilibrium),
        v: f64,
    ) -> Result<Advanced<LoadedEquilibrium>> {
        advance(&Loaded { s: self, robot, cfg, loads, input }, from, v, self.fold_tolerance)
    }
}

/// The loaded model's branches along one input.
struct Loaded<'a> {
    s: &'a LoadedSweeper,
    robot: &'a Robot,
    cfg: &'a Configuration,
    loads: &'a Loads,
    input: LoadedInput,
}

impl Sweepable for Loaded<'_> {
    type State = LoadedEquilibrium;

    fn step(&self, (v0, from): (f64, &LoadedEquilibrium), to: f64) -> Option<LoadedEquilibrium> {
        let (c0, l0) = self.input.apply(self.cfg, self.loads, v0);
        let (c1, l1) = self.input.apply(self.cfg, self.loads, to);
        let prob = Problem::new(self.robot, &c1).ok()?;
        let guess = from.sensitivity.predict(&from.start, (&c0, &l0), (&c1, &l1));
        let eq = self.s.solver.solve(&prob, &l1, &guess).ok()?;
        let e = &eq.equilibrium;
        let jump = max_abs_diff(&e.tip_angles, &guess.tip_angles);
        (e.convergence.converged && e.stability.stable && jump <= self.s.branch_jump).then_some(eq)
    }

    /// The nearest stable equilibrium among those around the fold state; only if there is none,
    /// the whole search (every unloaded equilibrium continued in the load, and the grid).
    fn snap_target(&self, v: f64, near: &LoadedEquilibrium) -> Result<LoadedEquilibrium> {
        let (c, l) = self.input.apply(self.cfg, self.loads, v);
        let x = &near.equilibrium.tip_angles;
        let nearest = |eqs: Vec<LoadedEquilibrium>| {
            eqs.into_iter().filter(|e| e.equilibrium.stability.stable).min_by(|a, b| {
                max_abs_diff(&a.equilibrium.tip_angles, x).total_cmp(&max_abs_diff(&b.equilibrium.tip_angles, x))
            })
        };
        if let Some(e) = nearest(self.s.near(self.robot, &c, &l, &near.start)?) {
            return Ok(e);
        }
        nearest(self.s.equilibria(self.robot, &c, &l, Some(&near.start))?)
            .ok_or_else(|| Error::Continuation { at: v, reason: "no stable loaded equilibrium after the fold".into() })
    }

    /// The potential energy; NaN under a tip moment (a dead moment has no potential, so the
    /// energy a snap releases is undefined).
    fn energy(state: &LoadedEquilibrium) -> f64 {
        if state.loads.tip_moment == nalgebra::Vector3::zeros() {
            state.potential_energy()
        } else {
            f64::NAN
        }
    }

    fn distance(a: &LoadedEquilibrium, b: &LoadedEquilibrium) -> f64 {
        max_abs_diff(&a.equilibrium.tip_angles, &b.equilibrium.tip_angles)
    }
}
