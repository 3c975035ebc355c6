//! The bending-and-torsion model under the scene's `[loads]`: the loaded model along a list or a
//! sweep (including a sweep of the load scale), with the unloaded shape at the same inputs beside
//! each loaded one. Pure computation, like [`mod@super::run`].

use super::{Actuation, Scene};
use crate::error::Result;
use cannula_core::batch::{Continuity, LoadedListSolver};
use cannula_core::models::loaded::{LoadedEquilibrium, LoadedSweeper, Loads};
use cannula_core::sweep::Snap;
use cannula_core::Problem;
use cannula_core::{Configuration, Equilibrium, ModelKind, ModelSolution};

/// What a loaded step adds to the model's equilibria.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedStep {
    /// The loads at this step [SI, plate frame].
    pub loads: Loads,
    /// The selected loaded equilibrium with its wrench, Jacobian and compliance.
    pub equilibrium: LoadedEquilibrium,
    /// The unloaded equilibrium at the same inputs (Newton from the loaded tip angles), if it
    /// converged: the shape drawn faded beside the loaded one.
    pub unloaded: Option<Equilibrium>,
}

/// The outcome of one loaded step.
pub(super) struct Solved {
    pub(super) solution: ModelSolution,
    pub(super) step: LoadedStep,
    /// Snaps on the way here (sweeps), shown with the loaded equilibria's elastic states.
    pub(super) snaps: Vec<Snap>,
    /// A list's branch ended before this step (the warm start did not continue it).
    pub(super) branch_changed: bool,
}

/// Solves step `k` at `cfg` (input value `value` for sweeps) from the previous step's loaded
/// equilibrium `prev`. With `all`, the first and last steps list every other loaded equilibrium.
pub(super) fn solve_loaded(
    scene: &Scene,
    (k, last): (usize, bool),
    cfg: &Configuration,
    value: Option<f64>,
    prev: Option<(&Configuration, Option<f64>, &LoadedEquilibrium)>,
    all: bool,
) -> Result<Solved> {
    let loads = scene.loads_at(value).unwrap_or_else(|| Loads::none(scene.robot.len()));
    let sw = LoadedSweeper::of(&scene.options);
    let mut snaps = Vec::new();
    let mut branch_changed = false;
    let eq = match (prev, &scene.actuation, value) {
        (Some((_, Some(v0), p)), Actuation::Sweep { base, input, .. }, Some(v)) => {
            let base_loads = scene.loads.clone().unwrap_or_else(|| Loads::none(scene.robot.len()));
            let (eq, found) = sw.advance(&scene.robot, (base, &base_loads), *input, (v0, p), v)?;
            snaps.extend(found.into_iter().map(|s| Snap {
                at: s.at,
                bracket: s.bracket,
                energy_released: s.energy_released,
                before: s.before.equilibrium,
                after: s.after.equilibrium,
            }));
            eq
        }
        // A list, or the first step of anything: the previous entry's branch continued, or a start.
        _ => {
            let before = prev.map(|(pcfg, _, p)| (pcfg, p));
            let (eq, continuity) = LoadedListSolver::new(sw).next(&scene.robot, before, cfg, &loads)?;
            branch_changed = continuity == Continuity::Restarted;
            eq
        }
    };
    let model = ModelKind::BendingTorsion;
    let mut solution = ModelSolution::followed(model, eq.equilibrium.clone());
    if all && (k == 0 || last) {
        let equilibria = sw.equilibria(&scene.robot, cfg, &loads, None)?.into_iter().map(|e| e.equilibrium).collect();
        solution = solution.with_others((equilibria, 0));
    }
    let prob = Problem::new(&scene.robot, cfg)?;
    let unloaded = sw.solver.shooting.solve_from(&prob, &eq.equilibrium.tip_angles);
    let unloaded = unloaded.convergence.converged.then_some(unloaded);
    Ok(Solved { solution, step: LoadedStep { loads, equilibrium: eq, unloaded }, snaps, branch_changed })
}
