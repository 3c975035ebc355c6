//! CSV rendering of a report: one row per (step, model, equilibrium).

use super::schema::Report;

/// One CSV/table row per (step, model, equilibrium).
pub(super) fn rows(r: &Report) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for st in &r.steps {
        for m in &st.models {
            for (k, e) in m.equilibria.iter().enumerate() {
                out.push(vec![
                    st.index.to_string(),
                    m.model.name().to_string(),
                    k.to_string(),
                    (k == m.selected).to_string(),
                    format!("{:.9}", e.tip_m[0]),
                    format!("{:.9}", e.tip_m[1]),
                    format!("{:.9}", e.tip_m[2]),
                    e.theta0_rad.map(|t| format!("{t:.9}")).unwrap_or_default(),
                    format!("{:.6e}", e.energy_j),
                    e.stable.to_string(),
                    e.converged.to_string(),
                    format!("{:.2e}", e.residual),
                    e.iterations.to_string(),
                    if k == m.selected { m.tip_error_mm.map(|x| format!("{x:.4}")).unwrap_or_default() } else { String::new() },
                ]);
            }
        }
    }
    out
}

pub(super) const HEADER: [&str; 14] = [
    "step", "model", "eq", "selected", "tip_x_m", "tip_y_m", "tip_z_m", "theta0_rad", "energy_j", "stable", "converged", "residual",
    "iterations", "tip_error_mm",
];

/// The report as CSV (one row per equilibrium).
pub fn csv(r: &Report) -> String {
    let mut s = HEADER.join(",") + "\n";
    for row in rows(r) {
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

