//! The paper's three models, each in its own module, and one entry point that solves any of them
//! for one configuration.

pub mod bending_only;
pub mod bending_torsion;
mod kind;
pub mod loaded;
pub mod transmission;

pub use kind::{Method, ModelKind};

use crate::equilibrium::Equilibrium;
use crate::error::Result;
use crate::math::max_abs_diff;
use crate::robot::{Configuration, Robot};
use crate::tolerance::DISTINCT_EQUILIBRIUM;
use bending_torsion::{rigid_guess, ClosedForm, Problem, SearchRange, ShootingSolver};

/// Starts per relative angle of the transmission model's search.
pub const TRANSMISSION_STARTS: usize = 12;

/// Options shared by the models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOptions {
    /// Shape sampling / RK4 step [m].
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

    /// The bending-and-torsion model of this robot is solved by the two-tube closed form.
    pub fn uses_closed_form(&self, robot: &Robot) -> bool {
        robot.len() == 2 && self.closed_form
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
}

impl ModelSolution {
    /// The selected equilibrium.
    pub fn selected(&self) -> &Equilibrium {
        &self.equilibria[self.selected]
    }

    /// This solution with the equilibria of `found` (a full search of the same configuration)
    /// that differ from its first one (the followed branch) by more than
    /// [`DISTINCT_EQUILIBRIUM`] in some tip angle listed after it; `found`'s failed starts.
    pub fn with_others(mut self, found: ModelSolution) -> ModelSolution {
        let branch = self.equilibria[0].tip_angles.clone();
        self.failed_starts = found.failed_starts;
        self.equilibria.extend(
            found.equilibria.into_iter().filter(|e| max_abs_diff(&e.tip_angles, &branch) > DISTINCT_EQUILIBRIUM),
        );
        self
    }

    /// One followed equilibrium and nothing else.
    pub fn followed(model: ModelKind, eq: Equilibrium) -> ModelSolution {
        ModelSolution { model, equilibria: vec![eq], selected: 0, failed_starts: 0 }
    }
}

/// Solves `model` for `cfg`. The selected equilibrium is the stable one nearest to `previous`
/// tip angles when given (branch following along a list of configurations), otherwise the
/// stable one of lowest energy (the lowest-energy one if none is stable: check its stability).
pub fn solve(
    robot: &Robot,
    cfg: &Configuration,
    model: ModelKind,
    opts: &SolveOptions,
    previous: Option<&[f64]>,
) -> Result<ModelSolution> {
    let mut failed_starts = 0;
    let equilibria = match model {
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
                vec![solver.solve_from(&prob, &rigid_guess(cfg))]
            } else {
                eqs
            }
        }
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
    Ok(ModelSolution { model, equilibria, selected, failed_starts })
}
