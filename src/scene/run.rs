//! Runs a scene through the solver core: every configuration, every model, sweeps with
//! continuation and snaps. Pure computation: no files, no Rerun.

use super::loaded::{solve_loaded, LoadedStep};
use super::{Actuation, Scene};
use crate::error::Result;
use crate::measurement::input_model::{motion_signs, InputModel};
use crate::measurement::markers::Marker;
use crate::units::Unit;
use cannula_core::batch::{Continuity, ListSolver};
use cannula_core::models::loaded::LoadedEquilibrium;
use cannula_core::sweep::{Continuation, Snap};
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
    /// With `[loads]`: the loaded bending-and-torsion equilibrium's loads, wrench, Jacobian,
    /// compliance and the unloaded shape beside it.
    pub loaded: Option<LoadedStep>,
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
    pub input_unit: Option<Unit>,
    /// Lists only: (step, model) where the selected equilibrium is not the continuation of the
    /// previous step's (its branch ended in between: a snap whose fold a list cannot locate —
    /// use a sweep for that).
    pub branch_changes: Vec<(usize, ModelKind)>,
}

/// What a run will produce, known before anything is solved.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Name of the step timeline (`config`, or the swept input such as `alpha_inner`).
    pub timeline: String,
    /// Display unit of the swept input (sweeps only).
    pub input_unit: Option<Unit>,
    /// Number of steps.
    pub steps: usize,
    /// The steps carry measured markers.
    pub has_markers: bool,
}

/// What a streaming run keeps: its plan, the snaps and the branch changes so far.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// The plan.
    pub plan: Plan,
    /// Snaps (sweeps only), in order.
    pub snaps: Vec<SnapReport>,
    /// Lists: (step, model) where the branch ended before the step.
    pub branch_changes: Vec<(usize, ModelKind)>,
}

/// Receives every step of a run as soon as it is solved; the step is dropped afterwards, so a
/// long list or sweep needs memory for one step at a time. `summary` holds the snaps and branch
/// changes up to and including this step.
pub trait StepSink {
    /// Takes one step.
    fn step(&mut self, step: &StepResult, summary: &RunSummary) -> Result<()>;
}

/// The configurations of a scene in order (the marker rows' effective inputs when markers are
/// given), the swept values, and the plan.
fn configurations(scene: &Scene, markers: Option<&[Marker]>) -> (Vec<Configuration>, Option<Vec<f64>>, Plan) {
    let (configs, values, timeline, unit) = match (markers, &scene.actuation) {
        (Some(m), _) => {
            // Effective inputs: the scene's input model (offsets, direction-dependent lag).
            let input =
                scene.markers.as_ref().map(|s| s.input.clone()).unwrap_or_else(|| InputModel::none(scene.robot.len()));
            let signs = motion_signs(m);
            (input.effective(m, &signs), None, "config".to_string(), None)
        }
        (None, Actuation::Sweep { values, name, unit, .. }) => {
            (scene.actuation.configurations(), Some(values.clone()), name.clone(), Some(*unit))
        }
        (None, a) => (a.configurations(), None, "config".to_string(), None),
    };
    let plan = Plan { timeline, input_unit: unit, steps: configs.len(), has_markers: markers.is_some() };
    (configs, values, plan)
}

/// The plan of a scene's run (with `markers` rows when the scene has them).
pub fn plan(scene: &Scene, markers: Option<&[Marker]>) -> Plan {
    match (markers, &scene.actuation) {
        (None, Actuation::Sweep { values, name, unit, .. }) => {
            Plan { timeline: name.clone(), input_unit: Some(*unit), steps: values.len(), has_markers: false }
        }
        // Markers and lists: one step per row or entry (the effective inputs are the run's work).
        (Some(m), _) => Plan { timeline: "config".into(), input_unit: None, steps: m.len(), has_markers: true },
        (None, a) => {
            Plan { timeline: "config".into(), input_unit: None, steps: a.configurations().len(), has_markers: false }
        }
    }
}

/// Runs every configuration of the scene through every model, handing each step to `sink` as
/// soon as it is solved. Lists follow each model's branch from entry to entry; sweeps continue
/// the bending-and-torsion model with fold location and snapping. `progress(done, total)` counts
/// solves (steps × models).
pub fn run_streaming(
    scene: &Scene,
    markers: Option<Vec<Marker>>,
    progress: &dyn Fn(usize, usize),
    sink: &mut dyn StepSink,
) -> Result<RunSummary> {
    let (configs, values, plan) = configurations(scene, markers.as_deref());
    let total = configs.len();
    let nm = scene.models.len();
    let mut summary = RunSummary { plan, snaps: Vec::new(), branch_changes: Vec::new() };
    let sweep = match (&scene.actuation, &markers) {
        (Actuation::Sweep { base, input, .. }, None) => input.actuator().map(|i| (base, i)),
        _ => None,
    };
    let continuation = Continuation { solver: scene.options.shooting(), ..Continuation::default() };
    let all = markers.is_none();
    let mut markers = markers.map(|m| m.into_iter());
    // The selected equilibrium of the previous step, per model, and the loaded one.
    let mut prev: Vec<Option<Equilibrium>> = vec![None; nm];
    let mut prev_loaded: Option<LoadedEquilibrium> = None;
    for (k, cfg) in configs.iter().enumerate() {
        let mut models = Vec::with_capacity(nm);
        let mut snap = None;
        let mut loaded = None;
        let value = values.as_ref().map(|v| v[k]);
        for (mi, &model) in scene.models.iter().enumerate() {
            if model == ModelKind::BendingTorsion && scene.loads.is_some() {
                let before = prev_loaded.as_ref().map(|p| (&configs[k - 1], values.as_ref().map(|v| v[k - 1]), p));
                let solved = solve_loaded(scene, (k, k + 1 == total), cfg, value, before, all)?;
                for s in solved.snaps {
                    summary.snaps.push(SnapReport { step: k, snap: s });
                    snap = Some(summary.snaps.len() - 1);
                }
                if solved.branch_changed {
                    summary.branch_changes.push((k, model));
                }
                prev_loaded = Some(solved.step.equilibrium.clone());
                prev[mi] = Some(solved.solution.selected().clone());
                models.push(solved.solution);
                loaded = Some(solved.step);
                progress(k * nm + mi + 1, total * nm);
                continue;
            }
            let sol = match (model, sweep, &values) {
                (ModelKind::BendingTorsion, Some((base, input)), Some(values)) => {
                    let eq = match &prev[mi] {
                        None => continuation.start(&scene.robot, cfg)?,
                        Some(p) => {
                            let (eq, snaps) =
                                continuation.advance(&scene.robot, base, input, (values[k - 1], p), values[k])?;
                            for s in snaps {
                                summary.snaps.push(SnapReport { step: k, snap: s });
                                snap = Some(summary.snaps.len() - 1);
                            }
                            eq
                        }
                    };
                    // At the ends of the sweep, also show every other equilibrium of that configuration.
                    let sol = ModelSolution::followed(model, eq);
                    if k == 0 || k + 1 == total {
                        sol.with_others(solve(&scene.robot, cfg, model, None, &scene.options, None)?.into_found())
                    } else {
                        sol
                    }
                }
                _ => {
                    let list = ListSolver { model, options: scene.options, others: all };
                    let before = prev[mi].as_ref().map(|e| (&configs[k - 1], e));
                    let (sol, continuity) = list.next(&scene.robot, before, cfg)?;
                    if continuity == Continuity::Restarted {
                        summary.branch_changes.push((k, model));
                    }
                    sol
                }
            };
            prev[mi] = Some(sol.selected().clone());
            models.push(sol);
            progress(k * nm + mi + 1, total * nm);
        }
        let step = StepResult {
            index: k,
            input_value: value,
            config: cfg.clone(),
            models,
            marker: markers.as_mut().and_then(|m| m.next()),
            snap,
            loaded,
        };
        sink.step(&step, &summary)?;
    }
    Ok(summary)
}

impl Run {
    /// What a streaming run would have kept of this run: its plan, snaps and branch changes.
    pub fn summary(&self) -> RunSummary {
        RunSummary {
            plan: Plan {
                timeline: self.timeline.clone(),
                input_unit: self.input_unit,
                steps: self.steps.len(),
                has_markers: self.steps.iter().any(|s| s.marker.is_some()),
            },
            snaps: self.snaps.clone(),
            branch_changes: self.branch_changes.clone(),
        }
    }
}

/// Collects every step (for library users and tests; the CLI streams).
struct Collect(Vec<StepResult>);

impl StepSink for Collect {
    fn step(&mut self, step: &StepResult, _: &RunSummary) -> Result<()> {
        self.0.push(step.clone());
        Ok(())
    }
}

/// Runs a scene and keeps every step ([`run_streaming`] without the streaming).
pub fn run(scene: &Scene, markers: Option<Vec<Marker>>, progress: &dyn Fn(usize, usize)) -> Result<Run> {
    let mut all = Collect(Vec::new());
    let summary = run_streaming(scene, markers, progress, &mut all)?;
    Ok(Run {
        steps: all.0,
        snaps: summary.snaps,
        timeline: summary.plan.timeline,
        input_unit: summary.plan.input_unit,
        branch_changes: summary.branch_changes,
    })
}
