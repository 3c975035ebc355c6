//! A comparison as text for a terminal, as markdown for a CI job page, or as JSON.

use super::{SceneChange, SnapChange};
use serde_json::json;

/// One compared pair: its name (the scene, or the file stem in a directory) and what changed,
/// or why it could not be compared.
pub type Entry = (String, Result<SceneChange, String>);

fn mm(m: f64) -> String {
    format!("{:.3e} mm", m * 1e3)
}

/// The lines of one scene's changes (without a heading).
fn lines(c: &SceneChange) -> Vec<String> {
    let mut out = Vec::new();
    for m in &c.models {
        let tip = m.max_tip.map_or("no common steps".to_string(), |(d, k)| format!("{} at step {k}", mm(d)));
        out.push(format!("{}: largest tip displacement {tip}", m.model));
        if m.unmatched_steps != (0, 0) {
            out.push(format!(
                "{}: steps only in old {}, only in new {}",
                m.model, m.unmatched_steps.0, m.unmatched_steps.1
            ));
        }
        for (k, a, b) in &m.equilibria {
            out.push(format!("{}: step {k}: {a} → {b} equilibria", m.model));
        }
        for (k, a, b) in &m.labels {
            let l = |s: &bool| if *s { "stable" } else { "unstable" };
            out.push(format!("{}: step {k}: {} → {}", m.model, l(a), l(b)));
        }
        if let Some((d, k)) = m.marker {
            out.push(format!("{}: marker tip error changed by up to {d:.3e} mm (step {k})", m.model));
        }
    }
    for m in &c.unmatched_models.0 {
        out.push(format!("model {m}: only in old"));
    }
    for m in &c.unmatched_models.1 {
        out.push(format!("model {m}: only in new"));
    }
    for s in &c.snaps {
        out.push(match s {
            SnapChange::Moved { k, at } => format!("snap {k}: moved {:.7} → {:.7} ({:+.3e})", at.0, at.1, at.1 - at.0),
            SnapChange::Appeared(a) => format!("snap at {a:.7}: new"),
            SnapChange::Lost(a) => format!("snap at {a:.7}: gone"),
        });
    }
    for (k, a, b) in &c.parameters {
        let v = |x: &Option<String>| x.clone().unwrap_or_else(|| "(absent)".into());
        out.push(format!("parameter {k}: {} → {}", v(a), v(b)));
    }
    for n in &c.notes {
        out.push(format!("not compared: {n}"));
    }
    out
}

fn verdict(r: &Result<SceneChange, String>) -> &'static str {
    match r {
        Ok(c) if c.differs => "differs",
        Ok(_) => "same",
        Err(_) => "cannot compare",
    }
}

/// Plain text.
pub fn table(entries: &[Entry]) -> String {
    let mut s = String::new();
    for (name, r) in entries {
        s.push_str(&format!("{name}: {}\n", verdict(r)));
        match r {
            Ok(c) => lines(c).iter().for_each(|l| s.push_str(&format!("  {l}\n"))),
            Err(e) => s.push_str(&format!("  {e}\n")),
        }
    }
    s
}

/// Markdown for a CI job summary: a table of verdicts, then the details of each scene.
pub fn markdown(entries: &[Entry]) -> String {
    let mut s = String::from("## cannula diff\n\n| scene | verdict | largest tip displacement |\n|---|---|---|\n");
    for (name, r) in entries {
        let tip = match r {
            Ok(c) => c
                .models
                .iter()
                .filter_map(|m| m.max_tip.map(|(d, k)| (d, k, &m.model)))
                .max_by(|a, b| a.0.total_cmp(&b.0))
                .map_or("–".into(), |(d, k, m)| format!("{} ({m}, step {k})", mm(d))),
            Err(_) => "–".into(),
        };
        s.push_str(&format!("| {name} | {} | {tip} |\n", verdict(r)));
    }
    for (name, r) in entries {
        let body = match r {
            Ok(c) => lines(c),
            Err(e) => vec![e.clone()],
        };
        if !body.is_empty() {
            s.push_str(&format!("\n### {name}\n\n"));
            body.iter().for_each(|l| s.push_str(&format!("- {l}\n")));
        }
    }
    s
}

/// JSON: one object per compared pair.
pub fn json(entries: &[Entry]) -> serde_json::Value {
    let items: Vec<serde_json::Value> = entries
        .iter()
        .map(|(name, r)| match r {
            Ok(c) => json!({
                "name": name,
                "verdict": verdict(r),
                "models": c.models.iter().map(|m| json!({
                    "model": m.model,
                    "max_tip_displacement_m": m.max_tip.map(|x| x.0),
                    "at_step": m.max_tip.map(|x| x.1),
                    "steps_only_old": m.unmatched_steps.0,
                    "steps_only_new": m.unmatched_steps.1,
                    "equilibria_changed": m.equilibria.iter().map(|(k, a, b)| json!({"step": k, "old": a, "new": b})).collect::<Vec<_>>(),
                    "stability_changed": m.labels.iter().map(|(k, a, b)| json!({"step": k, "old": a, "new": b})).collect::<Vec<_>>(),
                    "max_marker_error_change_mm": m.marker.map(|x| x.0),
                })).collect::<Vec<_>>(),
                "models_only_old": c.unmatched_models.0,
                "models_only_new": c.unmatched_models.1,
                "snaps": c.snaps.iter().map(|s| match s {
                    SnapChange::Moved { k, at } => json!({"snap": k, "old": at.0, "new": at.1}),
                    SnapChange::Appeared(a) => json!({"old": null, "new": a}),
                    SnapChange::Lost(a) => json!({"old": a, "new": null}),
                }).collect::<Vec<_>>(),
                "parameters": c.parameters.iter().map(|(k, a, b)| json!({"key": k, "old": a, "new": b})).collect::<Vec<_>>(),
                "not_compared": c.notes,
            }),
            Err(e) => json!({"name": name, "verdict": "cannot compare", "reason": e}),
        })
        .collect();
    json!({ "diff_version": 1, "entries": items })
}
