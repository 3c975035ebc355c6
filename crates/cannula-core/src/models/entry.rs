//! The one entry point that solves any model for one configuration, under loads or not, and
//! what it returns.

use super::bending_torsion::{rigid_guess, ClosedForm, SearchRange, ShootingSolver};
use super::loaded::{LoadedEquilibrium, LoadedSweeper, Loads};
use super::{bending_only, bending_torsion, transmission, ModelKind, TRANSMISSION_STARTS};
use crate::equilibrium::Equilibrium;
use crate::error::{Error, Field, Result};
use crate::math::max_abs_diff;
use crate::problem::Problem;
use crate::robot::{Configuration, Robot};
use crate::tolerance::DISTINCT_EQUILIBRIUM;

/// Options shared by the models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOptions {
    /// Shape sampling / RK4 step \[m\].
    pub max_step: f64,
    /// Numerical BVP solver (its `max_step` is overridden by `max_step`).
    pub solver: ShootingSolver,
    /// Equilibrium search range of the numerical solver.
    pub search: SearchRange,
    /// For two tubes, use the closed form for the bending-and-torsion model.
    pub closed_form: bool,
}

impl Default for SolveOptions {
    /// 0.25 mm steps, which are also the shape's sampling: fine enough for RK4 (tips within
    /// about 1e-12 m), so the shooting solver uses RK4 here; RK6 pays where the step is chosen
    /// for an accuracy ([`ShootingSolver::for_accuracy`]).
    fn default() -> Self {
        SolveOptions {
            max_step: 2.5e-4,
            solver: ShootingSolver { integrator: bending_torsion::Integrator::Rk4, ..ShootingSolver::default() },
            search: SearchRange::default(),
            closed_form: true,
        }
    }
}

impl SolveOptions {
    /// The shooting solver with this step.
    pub fn shooting(&self) -> ShootingSolver {
        ShootingSolver { max_step: self.max_step, ..self.solver }
    }

    /// The bending-and-torsion model of this robot is solved by the two-tube closed form: two
    /// tubes, both planar arcs with sharp ends (the closed form holds only for constant curvature
    /// on one overlap; other robots are shot numerically).
    pub fn uses_closed_form(&self, robot: &Robot) -> bool {
        robot.len() == 2 && self.closed_form && robot.tubes().iter().all(|t| t.is_plain_arc())
    }
}

/// All equilibria of one model for one configuration, and the one the robot is taken to be in.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSolution {
    /// The model.
    pub model: ModelKind,
    /// Every equilibrium found, sorted by energy.
    pub equilibria: Vec<Equilibrium>,
    /// Index of the selected equilibrium (see [`solve`]).
    pub selected: usize,
    /// Starts of the search that did not converge (numerical solver only).
    pub failed_starts: usize,
    /// Under loads: the loaded equilibria (wrench, tip Jacobian, compliance), in the order of
    /// `equilibria` (whose entries are their `equilibrium`); empty without loads.
    pub loaded: Vec<LoadedEquilibrium>,
}

impl ModelSolution {
    /// The selected equilibrium.
    pub fn selected(&self) -> &Equilibrium {
        &self.equilibria[self.selected]
    }

    /// This solution with the equilibria `found` by a full search of the same configuration
    /// (and its `failed_starts`) that differ from its first one (the followed branch) by more
    /// than [`DISTINCT_EQUILIBRIUM`] in some tip angle listed after it.
    pub fn with_others(mut self, (found, failed_starts): (Vec<Equilibrium>, usize)) -> ModelSolution {
        let branch = self.equilibria[0].tip_angles.clone();
        self.failed_starts = failed_starts;
        self.equilibria
            .extend(found.into_iter().filter(|e| max_abs_diff(&e.tip_angles, &branch) > DISTINCT_EQUILIBRIUM));
        self
    }

    /// Every equilibrium and the failed starts (what [`Self::with_others`] takes).
    pub fn into_found(self) -> (Vec<Equilibrium>, usize) {
        (self.equilibria, self.failed_starts)
    }

    /// One followed equilibrium and nothing else.
    pub fn followed(model: ModelKind, eq: Equilibrium) -> ModelSolution {
        ModelSolution { model, equilibria: vec![eq], selected: 0, failed_starts: 0, loaded: Vec::new() }
    }
}

/// Solves `model` for `cfg`, under `loads` if given (the bending-and-torsion model only: the
/// loaded model, by shooting, whatever `opts.closed_form` says). The selected equilibrium is the
/// stable one nearest to `previous` tip angles when given (branch following along a list of
/// configurations), otherwise the stable one of lowest energy (the lowest-energy one if none is
/// stable: check its stability). Under loads, "energy" is the potential energy (stored energy
/// minus the work of the loads).
///
/// ```
/// use cannula_core::models::loaded::Loads;
/// use cannula_core::prelude::*;
///
/// let (robot, cfg) = cannula_core::catalogue::cross_check();
/// let opts = SolveOptions::default();
/// let free = solve(&robot, &cfg, ModelKind::BendingTorsion, None, &opts, None)?;
/// // 50 mN along +y at the tip [N]: the tip moves towards +y.
/// let push = Loads::tip_force(2, nalgebra::Vector3::new(0.0, 0.05, 0.0));
/// let loaded = solve(&robot, &cfg, ModelKind::BendingTorsion, Some(&push), &opts, None)?;
/// let (a, b) = (free.selected().shape.tip_position(), loaded.selected().shape.tip_position());
/// assert!(b.y > a.y && loaded.selected().stability.stable);
/// // The loaded equilibrium's 6 × 6 compliance ∂(tip pose)/∂(F, M).
/// assert!(loaded.loaded[loaded.selected].sensitivity.compliance.is_some());
/// # Ok::<(), cannula_core::Error>(())
/// ```
pub fn solve(
    robot: &Robot,
    cfg: &Configuration,
    model: ModelKind,
    loads: Option<&Loads>,
    opts: &SolveOptions,
    previous: Option<&[f64]>,
) -> Result<ModelSolution> {
    let mut failed_starts = 0;
    let mut loaded = Vec::new();
    let equilibria = match (model, loads) {
        (ModelKind::BendingTorsion, Some(loads)) => {
            let sweeper = LoadedSweeper::of(opts);
            loaded = sweeper.equilibria(robot, cfg, loads, None)?;
            loaded.iter().map(|l| l.equilibrium.clone()).collect()
        }
        (_, Some(_)) => {
            return Err(Error::invalid(
                Field::Setting("loads"),
                f64::NAN,
                format!("apply to the bending-and-torsion model only, not to {}", model.name()),
            ))
        }
        (model, None) => match model {
            ModelKind::BendingOnly => vec![bending_only::solve(robot, cfg, opts.max_step)?],
            ModelKind::TransmissionTorsion => transmission::solve(robot, cfg, opts.max_step, TRANSMISSION_STARTS)?,
            ModelKind::BendingTorsion if opts.uses_closed_form(robot) => {
                ClosedForm::new(robot, cfg)?.equilibria(opts.max_step)
            }
            ModelKind::BendingTorsion => {
                let solver = opts.shooting();
                let prob = Problem::new(robot, cfg)?;
                let (eqs, failed) = solver.equilibria(&prob, &opts.search);
                failed_starts = failed;
                if eqs.is_empty() {
                    // Report the unconverged attempt rather than nothing.
                    vec![solver.solve_from(&prob, &rigid_guess(robot, cfg))]
                } else {
                    eqs
                }
            }
        },
    };
    let stable: Vec<usize> = (0..equilibria.len()).filter(|&i| equilibria[i].stability.stable).collect();
    let selected = match (previous, stable.is_empty()) {
        (_, true) => 0,
        (Some(p), false) => *stable
            .iter()
            .min_by(|&&a, &&b| {
                let d = |e: &Equilibrium| max_abs_diff(&e.tip_angles, p);
                d(&equilibria[a]).total_cmp(&d(&equilibria[b]))
            })
            .unwrap_or(&stable[0]),
        (None, false) => stable[0],
    };
    Ok(ModelSolution { model, equilibria, selected, failed_starts, loaded })
}
