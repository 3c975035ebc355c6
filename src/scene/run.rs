//! Runs a scene through the solver core: every configuration, every model, sweeps with
//! continuation and snaps. Pure computation: no files, no Rerun.

use super::{Actuation, Scene};
use crate::error::Result;
use crate::measurement::input_model::{motion_signs, InputModel};
use crate::measurement::markers::Marker;
use cannula_core::branch::{Followed, Follower};
use cannula_core::math::max_abs_diff;
use cannula_core::models::bending_torsion::{predict_from, Problem};
use cannula_core::sweep::{Continuation, Snap};
use cannula_core::tolerance::DISTINCT_EQUILIBRIUM;
use cannula_core::{solve, Configuration, Equilibrium, ModelKind, ModelSolution};

/// Results for one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResult {
    /// Position along the scene's actuation (0-based).
    pub index: usize,
    /// Swept input value (SI) for sweeps.
    pub input_value: Option<f64>,
    /// The configuration.
    pub config: Configuration,
    /// One solution per model, in the scene's order.
    pub models: Vec<ModelSolution>,
    /// The measured marker of this configuration, if any.
    pub marker: Option<Marker>,
    /// Index into [`Run::snaps`] if the bending-torsion model snapped on the way here.
    pub snap: Option<usize>,
}

/// A snap of the bending-and-torsion model during a sweep, with the step it happened on.
#[derive(Debug, Clone, PartialEq)]
pub struct SnapReport {
    /// Step at which it happened.
    pub step: usize,
    /// The snap.
    pub snap: Snap,
}

/// All results of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Per configuration.
    pub steps: Vec<StepResult>,
    /// Snaps (sweeps only).
    pub snaps: Vec<SnapReport>,
    /// Name of the step timeline (`config`, or the swept input such as `alpha_inner`).
    pub timeline: String,
    /// Display unit of the swept input.
    pub input_unit: Option<String>,
    /// Lists only: (step, model) where the selected equilibrium is not the continuation of the
    /// previous step's (its branch ended in between: a snap whose fold a list cannot locate —
    /// use a sweep for that).
    pub branch_changes: Vec<(usize, ModelKind)>,
}

/// A list step counts as a branch change when the selected tip angles lie more than
/// `BRANCH_JUMP` + 2·max|δα| from the prediction off the previous step (a heuristic: the list
/// gives no path between its entries; a sweep locates folds exactly) [rad].
const BRANCH_JUMP: f64 = 0.5;

/// Solves `model` at `cfg`, continuing from the previous equilibrium when there is one: a
/// converged, stable warm start is the selected equilibrium. With `all`, the full search also
/// runs and its other equilibria are listed beside it; without (marker rows: hundreds of
/// configurations), only the continued branch is reported. Without a usable warm start the full
/// search decides.
fn solve_following(
    scene: &Scene,
    cfg: &Configuration,
    model: ModelKind,
    prev: Option<(&Configuration, &Equilibrium)>,
    all: bool,
) -> Result<ModelSolution> {
    let opts = &scene.options;
    let numeric = model == ModelKind::BendingTorsion && !opts.uses_closed_form(&scene.robot);
    if let (true, Some((pcfg, peq))) = (numeric, prev) {
        let follower = Follower { solver: opts.shooting(), max_jump: f64::INFINITY };
        let p_new = Problem::new(&scene.robot, cfg)?;
        if let Followed::Continued(eq) = follower.follow(&p_new, pcfg, peq) {
            let mut sol = ModelSolution { model, equilibria: vec![eq], selected: 0, failed_starts: 0 };
            if all {
                let found = solve(&scene.robot, cfg, model, opts, None)?;
                merge_others(&mut sol, found);
            }
            return Ok(sol);
        }
    }
    Ok(solve(&scene.robot, cfg, model, opts, prev.map(|p| p.1.tip_angles.as_slice()))?)
}

/// Adds the equilibria of `found` that differ from `sol`'s first (its selected branch) by more
/// than [`DISTINCT_EQUILIBRIUM`] in some tip angle.
fn merge_others(sol: &mut ModelSolution, found: ModelSolution) {
    let branch = sol.equilibria[0].tip_angles.clone();
    sol.failed_starts = found.failed_starts;
    sol.equilibria.extend(
        found.equilibria.into_iter().filter(|e| max_abs_diff(&e.tip_angles, &branch) > DISTINCT_EQUILIBRIUM),
    );
}

/// Runs every configuration of the scene (the marker rows' configurations when markers are
/// given) through every model. `progress(done, total)` is called after each step.
pub fn run(scene: &Scene, markers: Option<Vec<Marker>>, progress: &dyn Fn(usize, usize)) -> Result<Run> {
    let (configs, values, timeline, unit) = match (&markers, &scene.actuation) {
        (Some(m), _) => {
            // Effective inputs: the scene's input model (offsets, direction-dependent lag).
            let input = scene.markers.as_ref().map(|s| s.input.clone()).unwrap_or_else(|| InputModel::none(scene.robot.len()));
            let signs = motion_signs(m);
            (m.iter().zip(&signs).map(|(m, s)| input.apply(&m.config, s)).collect::<Vec<_>>(), None, "config".to_string(), None)
        }
        (None, Actuation::Sweep { values, name, unit, .. }) => {
            (scene.actuation.configurations(), Some(values.clone()), name.clone(), Some(unit.clone()))
        }
        (None, a) => (a.configurations(), None, "config".to_string(), None),
    };
    let total = configs.len();
    let mut per_model: Vec<Vec<ModelSolution>> = Vec::new();
    let mut snaps = Vec::new();
    let mut snap_at: Vec<Option<usize>> = vec![None; total];
    let mut branch_changes = Vec::new();
    for (mi, &model) in scene.models.iter().enumerate() {
        let mut sols: Vec<ModelSolution> = Vec::with_capacity(total);
        if let (ModelKind::BendingTorsion, Actuation::Sweep { base, input, values, .. }, None) = (model, &scene.actuation, &markers) {
            let c = Continuation { solver: scene.options.shooting(), ..Continuation::default() };
            let start = c.start(&scene.robot, &configs[0])?;
            let sw = c.sweep_with_progress(&scene.robot, base, *input, values, start, &|k| progress(mi * total + k, total * scene.models.len()))?;
            let last = sw.steps.len() - 1;
            for (k, st) in sw.steps.into_iter().enumerate() {
                if let Some(si) = st.snap {
                    snaps.push(SnapReport { step: k, snap: sw.snaps[si].clone() });
                    snap_at[k] = Some(snaps.len() - 1);
                }
                // At the ends of the sweep, also show every other equilibrium of that configuration.
                let mut sol = ModelSolution { model, equilibria: vec![st.equilibrium], selected: 0, failed_starts: 0 };
                if k == 0 || k == last {
                    merge_others(&mut sol, solve(&scene.robot, &configs[k], model, &scene.options, None)?);
                }
                sols.push(sol);
            }
        } else {
            for (k, cfg) in configs.iter().enumerate() {
                let prev = (k > 0).then(|| (&configs[k - 1], sols[k - 1].selected()));
                let sol = solve_following(scene, cfg, model, prev, markers.is_none())?;
                if let Some((pcfg, peq)) = prev {
                    let predicted = predict_from(peq, &pcfg.alpha, cfg);
                    let d = max_abs_diff(&sol.selected().tip_angles, &predicted);
                    let da = max_abs_diff(&cfg.alpha, &pcfg.alpha);
                    if d > BRANCH_JUMP + 2.0 * da {
                        branch_changes.push((k, model));
                    }
                }
                sols.push(sol);
                progress(mi * total + k + 1, total * scene.models.len());
            }
        }
        per_model.push(sols);
    }
    let mut markers = markers.map(|m| m.into_iter().map(Some).collect::<Vec<_>>());
    let steps = (0..total)
        .map(|k| StepResult {
            index: k,
            input_value: values.as_ref().map(|v| v[k]),
            config: configs[k].clone(),
            models: per_model.iter().map(|s| s[k].clone()).collect(),
            marker: markers.as_mut().and_then(|m| m[k].take()),
            snap: snap_at[k],
        })
        .collect();
    Ok(Run { steps, snaps, timeline, input_unit: unit, branch_changes })
}
