//! Text: the colour key (a small 2D view), the per-step text, the events log (snaps, branch
//! changes) and the static summary with the tip table.

use super::paths;
use super::style::{model_color, model_label, other_color, tube_color, DOWN, MEASURED, SNAP_AFTER, SNAP_BEFORE, UP};
use super::RecResult;
use crate::scene::{Actuation, Plan, RunSummary, Scene, StepResult};
use crate::units::{to_deg, to_mm, Unit};
use cannula_core::ModelKind;
use rerun::RecordingStream;

/// The colour key: one labelled dot per model, per tube's twist arrows, other equilibria,
/// snaps, markers and the hysteresis branches (those the scene has).
pub fn key(rec: &RecordingStream, scene: &Scene) -> RecResult<()> {
    let entries = key_entries(scene);
    let pos: Vec<[f32; 2]> = (0..entries.len()).map(|k| [0.0, 2.0 * k as f32]).collect();
    let (colors, labels): (Vec<rerun::Color>, Vec<String>) = entries.into_iter().unzip();
    rec.log_static(
        paths::KEY,
        &rerun::Points2D::new(pos).with_colors(colors).with_radii([0.45]).with_labels(labels).with_show_labels(true),
    )
}

/// The entries of the colour key.
pub fn key_entries(scene: &Scene) -> Vec<(rerun::Color, String)> {
    let mut entries: Vec<(rerun::Color, String)> = Vec::new();
    for &m in &scene.models {
        entries.push((model_color(m).into(), model_label(m).to_string()));
    }
    if scene.models.iter().any(|m| *m != ModelKind::BendingOnly) {
        for (i, t) in scene.robot.tubes().iter().enumerate() {
            entries.push((tube_color(i).into(), format!("twist: tube {} x axis", t.name)));
        }
    }
    let m = scene.models.last().copied().unwrap_or(ModelKind::BendingTorsion);
    entries.push((other_color(m, true), "other equilibrium, stable".into()));
    entries.push((other_color(m, false), "other equilibrium, unstable".into()));
    if let Actuation::Sweep { values, unit, name, .. } = &scene.actuation {
        entries.push((SNAP_BEFORE.into(), "before a snap".into()));
        entries.push((SNAP_AFTER.into(), "after a snap".into()));
        if super::hysteresis::Loop::for_sweep(values, Some(unit), name).is_some() {
            entries.push((UP.into(), "hysteresis: up".into()));
            entries.push((DOWN.into(), "hysteresis: down".into()));
        }
    }
    if scene.markers.is_some() {
        entries.push((MEASURED.into(), "measured".into()));
    }
    if let Some(l) = &scene.loads {
        use super::style::{LOAD_FORCE, LOAD_MOMENT, LOAD_WEIGHT};
        let [r, g, b] = model_color(ModelKind::BendingTorsion);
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
        entries.push((rerun::Color::from_unmultiplied_rgba(r, g, b, 90), "no load (faded)".into()));
    }
    entries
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
        let cp = e.sensitivity.position_compliance().symmetric_eigenvalues().map(|v| v * 1e3);
        info.push_str(&format!(
            "- **loads** (bending + torsion only): tip force ({:.3}, {:.3}, {:.3}) N, tip moment ({:.4}, {:.4}, {:.4}) N·m; plate reaction ({:.3}, {:.3}, {:.3}) N; tip compliance eigenvalues {:.2} / {:.2} / {:.2} mm/N; unloaded tip moved {}\n",
            f.x, f.y, f.z,
            l.loads.tip_moment.x, l.loads.tip_moment.y, l.loads.tip_moment.z,
            e.base_force.x, e.base_force.y, e.base_force.z,
            cp[0], cp[1], cp[2],
            l.unloaded.as_ref().map(|u| format!("{:.2} mm", to_mm((e.equilibrium.shape.tip_position() - u.shape.tip_position()).norm()))).unwrap_or_else(|| "(no unloaded solution)".into())
        ));
    }
    let unit = plan.input_unit.as_deref().and_then(Unit::from_key).unwrap_or(Unit::Rad);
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
        rec.log(paths::EVENTS, &rerun::TextLog::new(msg).with_level(rerun::TextLogLevel::WARN))?;
    }
    if let Some(si) = step.snap {
        let s = &summary.snaps[si].snap;
        let msg = format!(
            "snap at {} = {:.6} {}: {}; tip moved {:.2} mm",
            plan.timeline,
            unit.from_si(s.at),
            unit.key(),
            released(s.energy_released),
            to_mm((s.after.shape.tip_position() - s.before.shape.tip_position()).norm())
        );
        info.push_str(&format!("\n**{msg}**\n"));
        rec.log(paths::EVENTS, &rerun::TextLog::new(msg).with_level(rerun::TextLogLevel::WARN))?;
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

/// The static summary: scene, where s = 0 is, the tip table, the snaps.
pub fn summary(rec: &RecordingStream, scene: &Scene, rows: &str, summary: &RunSummary) -> RecResult<()> {
    let mut md =
        format!("# {}\n\n{}\n\n**s = 0:** {}\n\n", scene.name, scene.description, scene.arc_length_origin.trim());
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
