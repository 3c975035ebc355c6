//! Text: the colour key (a small 2D view), the per-step text, the events log (snaps, branch
//! changes) and the static summary with the tip table.

use super::paths;
use super::style::{
    model_color, model_label, other_color, primary, scene_label, tube_color, DOWN, MEASURED, SNAP_AFTER, SNAP_BEFORE,
    UNLOADED, UP,
};
use super::RecResult;
use crate::scene::{Plan, RunSummary, Scene, StepResult};
use crate::units::{to_deg, to_mm, Unit};
use cannula_core::ModelKind;
use rerun::RecordingStream;

/// The colour key: one labelled dot per model, per tube (twist arrows and ψ_i), other
/// equilibria, snaps (once one happened), markers, the hysteresis branches and the loads (those
/// the scene has). Logged static at the start and again at the first snap.
pub fn key(rec: &RecordingStream, scene: &Scene, snapped: bool) -> RecResult<()> {
    let entries = key_entries(scene, snapped);
    let pos: Vec<[f32; 2]> = (0..entries.len()).map(|k| [0.0, 2.0 * k as f32]).collect();
    let (colors, labels): (Vec<rerun::Color>, Vec<String>) = entries.into_iter().unzip();
    rec.log_static(
        paths::KEY,
        &rerun::Points2D::new(pos).with_colors(colors).with_radii([0.45]).with_labels(labels).with_show_labels(true),
    )
}

/// The entries of the colour key (`snapped`: with the snap markers' colours).
pub fn key_entries(scene: &Scene, snapped: bool) -> Vec<(rerun::Color, String)> {
    let mut entries: Vec<(rerun::Color, String)> = Vec::new();
    let main = primary(scene);
    for &m in &scene.models {
        let how = if m == main { "solid" } else { "dashed" };
        entries.push((model_color(m).into(), format!("{} ({how})", scene_label(scene, m))));
    }
    if scene.loads.is_some() {
        entries.push((UNLOADED.into(), "no load (dashed)".into()));
    }
    if main != ModelKind::BendingOnly {
        for (i, t) in scene.robot.tubes().iter().enumerate() {
            entries.push((tube_color(i).into(), format!("tube {}: twist, ψ(s)", t.name)));
        }
    }
    entries.push((other_color(main, true), "other equilibrium, stable".into()));
    entries.push((other_color(main, false), "other equilibrium, unstable".into()));
    if snapped {
        entries.push((SNAP_BEFORE.into(), "snap: shape and tip before".into()));
        entries.push((SNAP_AFTER.into(), "snap: tip after".into()));
    }
    if super::hysteresis::Loop::shown(scene) {
        entries.push((UP.into(), "hysteresis: up".into()));
        entries.push((DOWN.into(), "hysteresis: down".into()));
    }
    if scene.markers.is_some() {
        entries.push((MEASURED.into(), "measured tip (cross)".into()));
    }
    if let Some(t) = &scene.targets {
        use super::reach::{FAILED_COLOR, FOLD_COLOR, TARGET_COLOR};
        entries.push((TARGET_COLOR.into(), "target; tip → target segment".into()));
        if t.path {
            entries.push((FAILED_COLOR.into(), "target the path cannot follow".into()));
            entries.push((FOLD_COLOR.into(), "tip at the fold it meets".into()));
        }
    }
    if let Some(l) = &scene.loads {
        use super::style::{LOAD_FORCE, LOAD_MOMENT, LOAD_WEIGHT};
        if l.tip_force.norm() > 0.0 {
            entries.push((LOAD_FORCE.into(), "tip force (arrow, N)".into()));
        }
        if l.tip_moment.norm() > 0.0 {
            entries.push((LOAD_MOMENT.into(), "tip moment (arrow, N·m)".into()));
        }
        if l.distributed.iter().any(|w| w.norm() > 0.0) {
            entries.push((LOAD_WEIGHT.into(), "weight (N/m)".into()));
        }
        entries.push(([255, 255, 255].into(), "tip compliance ellipsoid".into()));
    }
    entries
}

/// The most entries the key can have (its view's bounds: the same for every step).
pub fn key_len(scene: &Scene) -> usize {
    key_entries(scene, true).len()
}

fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

/// The step's text, and its events.
pub fn step(rec: &RecordingStream, plan: &Plan, step: &StepResult, summary: &RunSummary) -> RecResult<()> {
    let mut info = format!("## step {}\n\n", step.index);
    info.push_str(&format!(
        "α = {:?} deg, β = {:?} mm\n\n",
        step.config.alpha.iter().map(|a| round3(to_deg(*a))).collect::<Vec<_>>(),
        step.config.beta.iter().map(|b| round3(to_mm(*b))).collect::<Vec<_>>()
    ));
    for sol in &step.models {
        let eq = sol.selected();
        let tip = eq.shape.tip_position().map(to_mm);
        info.push_str(&format!(
            "- **{}**: tip = ({:.3}, {:.3}, {:.3}) mm, {} equilibri{}, selected {} (E = {:.4e} J), residual {:.1e}, {} it.\n",
            model_label(sol.model),
            tip.x,
            tip.y,
            tip.z,
            sol.equilibria.len(),
            if sol.equilibria.len() == 1 { "um" } else { "a" },
            if eq.stability.stable { "stable" } else { "UNSTABLE" },
            eq.energy,
            eq.convergence.residual,
            eq.convergence.iterations
        ));
    }
    if let Some(l) = &step.loaded {
        let f = l.loads.tip_force;
        let e = &l.equilibrium;
        let cp = e.sensitivity.position_compliance().map_or_else(
            || "not computed".to_string(),
            |c| {
                let v = c.symmetric_eigenvalues().map(|v| v * 1e3);
                format!("{:.2} / {:.2} / {:.2} mm/N", v[0], v[1], v[2])
            },
        );
        info.push_str(&format!(
            "- **loads** (bending + torsion only): tip force ({:.3}, {:.3}, {:.3}) N, tip moment ({:.4}, {:.4}, {:.4}) N·m; plate reaction ({:.3}, {:.3}, {:.3}) N; tip compliance eigenvalues {}; unloaded tip moved {}\n",
            f.x, f.y, f.z,
            l.loads.tip_moment.x, l.loads.tip_moment.y, l.loads.tip_moment.z,
            e.base_force.x, e.base_force.y, e.base_force.z,
            cp,
            l.unloaded.as_ref().map(|u| format!("{:.2} mm", to_mm((e.equilibrium.shape.tip_position() - u.shape.tip_position()).norm()))).unwrap_or_else(|| "(no unloaded solution)".into())
        ));
    }
    let unit = plan.input_unit.unwrap_or(Unit::Rad);
    // The events log gets a short line (its rows do not wrap; the step is in its time column),
    // the step text the whole sentence.
    for (_, model) in summary.branch_changes.iter().filter(|(k, _)| *k == step.index) {
        // The step index is not an input value: name the swept value in its unit where there is one.
        let at = match step.input_value {
            Some(v) => format!(" ({} = {:.6} {})", plan.timeline, unit.from_si(v), unit.key()),
            None => String::new(),
        };
        let msg = format!(
            "{}: branch change at step {}{at} (the previous equilibrium's branch ended)",
            model_label(*model),
            step.index
        );
        info.push_str(&format!("\n**{msg}**\n"));
        let event = format!("{}: branch ended", model_label(*model));
        rec.log(paths::EVENTS, &rerun::TextLog::new(event).with_level(rerun::TextLogLevel::WARN))?;
    }
    if let Some(si) = step.snap {
        let s = &summary.snaps[si].snap;
        let moved = to_mm((s.after.shape.tip_position() - s.before.shape.tip_position()).norm());
        let at = format!("{:.3} {}", unit.from_si(s.at), unit.key());
        let msg = format!(
            "snap at {} = {:.6} {}: {}; tip moved {moved:.2} mm",
            plan.timeline,
            unit.from_si(s.at),
            unit.key(),
            released(s.energy_released)
        );
        info.push_str(&format!("\n**{msg}**\n"));
        let energy = if s.energy_released.is_finite() {
            format!("{:.3e} J", s.energy_released)
        } else {
            "no potential".to_string()
        };
        let event = format!("snap at {at}: {energy}, tip {moved:.1} mm");
        rec.log(paths::EVENTS, &rerun::TextLog::new(event).with_level(rerun::TextLogLevel::WARN))?;
    }
    rec.log(paths::INFO, &rerun::TextDocument::from_markdown(info))
}

/// What a snap released, in words: the energy, or why there is none (a dead tip moment has no
/// potential).
fn released(energy: f64) -> String {
    if energy.is_finite() {
        format!("energy released {energy:.4e} J")
    } else {
        "no potential (tip moment): no energy released is defined".into()
    }
}

/// The summary table's rows of one step.
pub fn summary_rows(st: &StepResult) -> String {
    let mut md = String::new();
    for sol in &st.models {
        let e = sol.selected();
        let t = e.shape.tip_position().map(to_mm);
        md.push_str(&format!(
            "| {} | {} | {:.3} | {:.3} | {:.3} | {} | {} | {:.1e} |\n",
            st.index,
            sol.model.name(),
            t.x,
            t.y,
            t.z,
            sol.equilibria.len(),
            e.stability.stable,
            e.convergence.residual
        ));
    }
    md
}

/// The static summary: scene, where s = 0 is, the tip table, the snaps; and the run's last
/// event, which counts them (at the last step: the events log is never empty).
pub fn summary(rec: &RecordingStream, scene: &Scene, rows: &str, summary: &RunSummary) -> RecResult<()> {
    let count = |n: usize, one: &str, many: &str| match n {
        0 => format!("no {one}"),
        1 => format!("1 {one}"),
        n => format!("{n} {many}"),
    };
    let end = format!(
        "end: {} steps, {}, {}",
        summary.plan.steps,
        count(summary.snaps.len(), "snap", "snaps"),
        count(summary.branch_changes.len(), "branch change", "branch changes")
    );
    rec.log(paths::EVENTS, &rerun::TextLog::new(end).with_level(rerun::TextLogLevel::INFO))?;
    let mut md =
        format!("# {}\n\n{}\n\n**s = 0:** {}\n\n", scene.name, scene.description, scene.arc_length_origin.trim());
    for note in crate::report::design::tube_notes(&scene.robot) {
        md.push_str(&format!("**Note:** {note}.\n\n"));
    }
    md.push_str("Units: metres in the 3D view (Z up); the table is in mm.\n\n");
    md.push_str("| step | model | tip x | tip y | tip z | equilibria | stable | residual |\n|---|---|---|---|---|---|---|---|\n");
    md.push_str(rows);
    if !summary.snaps.is_empty() {
        md.push_str("\n## snaps\n\n| step | at | energy released [J] |\n|---|---|---|\n");
        for r in &summary.snaps {
            let energy = if r.snap.energy_released.is_finite() {
                format!("{:.4e}", r.snap.energy_released)
            } else {
                "no potential (tip moment)".into()
            };
            md.push_str(&format!("| {} | {:.7} | {energy} |\n", r.step, r.snap.at));
        }
    }
    rec.log_static(paths::SUMMARY, &rerun::TextDocument::from_markdown(md))?;
    let params: String = scene.parameters.iter().map(|(k, v)| format!("{k} = {v}\n")).collect();
    rec.log_static(paths::PARAMETERS, &rerun::TextDocument::new(params))
}
