//! The recording of `cannula reach`: each answer (or each target of a followed path) is a step
//! of the `target` timeline (and of `time`, for a polyline walked at a speed), drawn like a
//! scene's step by the [`super::Recorder`] (the robot, its profiles, tip and actuator plots,
//! text), with the targets, the current target, the segment from the tip to it, the tracking
//! error (log₁₀ of metres) and the stability margin as plots, and an event and a red target where a path
//! stops (the closest stable state is the last step), with the tip at the fold it meets.

use super::paths::EVENTS;
use super::{f32v, RecResult, Recorder};
use crate::scene::loaded::LoadedStep;
use crate::scene::{Actuation, Plan, RunSummary, Scene, StepResult};
use crate::units::to_mm;
use cannula_core::models::loaded::Loads;
use cannula_core::reach::{Reached, Unreached};
use cannula_core::{ModelKind, ModelSolution};
use nalgebra::Vector3;
use rerun::RecordingStream;

/// Every target (static).
pub const TARGETS: &str = "world/reach/targets";
/// The path through the targets (static, followed paths only).
pub const PATH: &str = "world/reach/path";
/// The current target.
pub const TARGET: &str = "world/reach/target";
/// The segment from the tip to the current target.
pub const ERROR: &str = "world/reach/error";
/// The tip at the fold a path meets (at the step where it stops).
pub const FOLD: &str = "world/reach/fold";
/// Tracking error log₁₀(|tip − target| / 1 m) on the step timeline (errors span 1e-12 m … mm).
pub const ERROR_PLOT: &str = "plots/reach_log10_error_m";
/// The stability margin on the step timeline.
pub const MARGIN_PLOT: &str = "plots/reach_margin";
/// The timeline of the steps.
pub const TIMELINE: &str = "target";

/// Targets (light green), the target a path stops at (red).
pub const TARGET_COLOR: [u8; 3] = [110, 230, 140];
/// The target a path cannot follow.
pub const FAILED_COLOR: [u8; 3] = [255, 70, 70];
/// The tip at the fold a path meets.
pub const FOLD_COLOR: [u8; 3] = [255, 190, 40];

/// One answer as drawn.
#[derive(Debug, Clone)]
pub struct Answer {
    /// The target \[m\].
    pub target: Vector3<f64>,
    /// The answer for it (for a failed path's last step: the closest state).
    pub reached: Reached,
    /// Time along a walked polyline \[s\].
    pub time: Option<f64>,
    /// Under loads: the unloaded equilibrium at the same actuator values, drawn faded beside.
    pub unloaded: Option<cannula_core::Equilibrium>,
}

/// What `reach` found: the answers in order, and where a followed path stopped.
#[derive(Debug, Clone)]
pub struct ReachRun {
    /// The answers (a path's followed targets; the failure's closest state is `failure`).
    pub answers: Vec<Answer>,
    /// The targets asked for \[m\], every one.
    pub targets: Vec<Vector3<f64>>,
    /// A followed path.
    pub path: bool,
    /// Where a path stopped: the target's index, why, and the closest state.
    pub failure: Option<(usize, Unreached, Answer)>,
    /// The fold the stopped path meets (reason `margin`): the state there, margin near 0.
    pub fold: Option<Reached>,
    /// The loads every answer is under.
    pub loads: Option<Loads>,
}

/// The scene as recorded: the bending-and-torsion model (the one `reach` solves) over the
/// answers' configurations.
fn recorded(scene: &Scene, r: &ReachRun) -> Scene {
    let configs = r.answers.iter().chain(r.failure.as_ref().map(|f| &f.2)).map(|a| a.reached.configuration.clone());
    Scene {
        models: vec![ModelKind::BendingTorsion],
        actuation: Actuation::List(configs.collect()),
        markers: None,
        targets: Some(crate::scene::targets::Targets {
            targets: r.targets.iter().map(|&p| cannula_core::reach::Target::at(p)).collect(),
            path: r.path,
            times: None,
            margin: None,
        }),
        ..scene.clone()
    }
}

fn step(index: usize, a: &Answer, loads: &Option<Loads>) -> StepResult {
    let e = &a.reached.equilibrium;
    StepResult {
        index,
        input_value: None,
        config: a.reached.configuration.clone(),
        models: vec![ModelSolution {
            model: ModelKind::BendingTorsion,
            equilibria: vec![e.equilibrium.clone()],
            selected: 0,
            failed_starts: 0,
            loaded: if loads.is_some() { vec![e.clone()] } else { Vec::new() },
        }],
        marker: None,
        snap: None,
        loaded: loads.as_ref().map(|l| LoadedStep {
            loads: l.clone(),
            equilibrium: e.clone(),
            unloaded: a.unloaded.clone(),
        }),
    }
}

/// Logs `r` into `rec`: the scene's robot at every answer, the targets, errors and margins.
pub fn build(rec: &RecordingStream, scene: &Scene, r: &ReachRun) -> RecResult<()> {
    let scene = &recorded(scene, r);
    let steps = r.answers.len() + usize::from(r.failure.is_some());
    let plan = Plan { timeline: TIMELINE.into(), input_unit: None, steps, has_markers: false };
    let summary = RunSummary { plan: plan.clone(), snaps: Vec::new(), branch_changes: Vec::new() };
    let extra = vec![
        (ERROR_PLOT.to_string(), "tracking error log₁₀(|tip − target| [m])".to_string(), None),
        (MARGIN_PLOT.to_string(), "stability margin (min det; 0 = fold)".to_string(), Some([0.0, 1.1])),
    ];
    let mut recorder = Recorder::begin_with(rec, scene, &plan, extra)?;
    rec.log_static(
        TARGETS,
        &rerun::Points3D::new(r.targets.iter().map(f32v))
            .with_colors([TARGET_COLOR])
            .with_radii([rerun::Radius::new_ui_points(2.0)]),
    )?;
    if r.path && r.targets.len() > 1 {
        rec.log_static(
            PATH,
            &rerun::LineStrips3D::new([r.targets.iter().map(f32v).collect::<Vec<_>>()])
                .with_colors([TARGET_COLOR])
                .with_radii([rerun::Radius::new_ui_points(0.75)]),
        )?;
    }
    for (style, name, color) in [
        (ERROR_PLOT, "log₁₀ |tip − target| [m]", TARGET_COLOR),
        (MARGIN_PLOT, "stability margin", super::style::model_color(ModelKind::BendingTorsion)),
    ] {
        rec.log_static(style, &rerun::SeriesLines::new().with_colors([color]).with_names([name]).with_widths([2.0]))?;
    }
    let last = r.failure.as_ref().map(|(k, why, a)| (*k, *why, a));
    let all = r.answers.iter().map(|a| (a, None)).chain(last.map(|(k, why, a)| (a, Some((k, why)))));
    for (index, (a, failed)) in all.enumerate() {
        if let Some(t) = a.time {
            rec.set_duration_secs("time", t);
        }
        recorder.step(&step(index, a, &r.loads), &summary)?;
        let tip = a.reached.equilibrium.equilibrium.shape.tip_position();
        let color = if failed.is_some() { FAILED_COLOR } else { TARGET_COLOR };
        rec.log(
            TARGET,
            &rerun::Points3D::new([f32v(&a.target)])
                .with_colors([color])
                .with_radii([rerun::Radius::new_ui_points(6.0)]),
        )?;
        rec.log(
            ERROR,
            &rerun::LineStrips3D::new([[f32v(&tip), f32v(&a.target)]])
                .with_colors([color])
                .with_radii([rerun::Radius::new_ui_points(1.5)]),
        )?;
        rec.log(MARGIN_PLOT, &rerun::Scalars::single(a.reached.margin))?;
        match failed {
            None => rec.log(ERROR_PLOT, &rerun::Scalars::single(a.reached.error.max(1e-15).log10()))?,
            Some((k, why)) => {
                let what = why.meaning();
                let mut msg = format!(
                    "path stops at target {k} ({}): {what}; closest {:.3} mm away, margin {:.3}",
                    why.name(),
                    to_mm(a.reached.error),
                    a.reached.margin
                );
                if let Some(f) = &r.fold {
                    let c = &f.configuration;
                    let deg: Vec<String> = c.alpha.iter().map(|v| format!("{:.3}", v.to_degrees())).collect();
                    let mm: Vec<String> = c.beta.iter().map(|v| format!("{:.3}", to_mm(*v))).collect();
                    let tip = f.equilibrium.equilibrium.shape.tip_position();
                    msg.push_str(&format!(
                        "; the fold at α = [{}]°, β = [{}] mm (margin {:.1e}), tip ({:.3}, {:.3}, {:.3}) mm",
                        deg.join(", "),
                        mm.join(", "),
                        f.margin,
                        to_mm(tip.x),
                        to_mm(tip.y),
                        to_mm(tip.z)
                    ));
                    rec.log(
                        FOLD,
                        &rerun::Points3D::new([f32v(&tip)])
                            .with_colors([FOLD_COLOR])
                            .with_radii([rerun::Radius::new_ui_points(5.0)])
                            .with_labels(["fold"])
                            .with_show_labels(true),
                    )?;
                }
                rec.log(EVENTS, &rerun::TextLog::new(msg).with_level(rerun::TextLogLevel::WARN))?;
            }
        }
    }
    recorder.finish(&summary)
}
