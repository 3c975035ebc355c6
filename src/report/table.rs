//! The human-readable table of a report.

use super::csv::{rows, HEADER};
use super::schema::Report;

/// Human-readable table.
pub fn table(r: &Report) -> String {
    let all: Vec<Vec<String>> = std::iter::once(HEADER.iter().map(|s| s.to_string()).collect()).chain(rows(r)).collect();
    let widths: Vec<usize> = (0..HEADER.len()).map(|c| all.iter().map(|r| r[c].chars().count()).max().unwrap_or(0)).collect();
    let mut s = format!("scene {} ({} steps)\n", r.scene, r.steps.len());
    for row in &all {
        let line: Vec<String> = row.iter().zip(&widths).map(|(v, w)| format!("{v:>w$}")).collect();
        s.push_str(line.join("  ").trim_end());
        s.push('\n');
    }
    for sn in &r.snaps {
        s.push_str(&format!(
            "snap at step {}: fold at {:.9} (±{:.1e}), θ(0) {:?} → {:?}, energy released {:.4e} J\n",
            sn.step, sn.at, sn.bracket, sn.theta0_before_rad, sn.theta0_after_rad, sn.energy_released_j
        ));
    }
    if let Some(d) = &r.design {
        s.push_str(&format!(
            "design (first configuration): λ = {:.4}, b = {:.4}, margin {:.4} → {}\n",
            d.lambda,
            d.b,
            d.margin,
            if d.snap_free { "snap-free for every Δα" } else { "NOT snap-free: some Δα has several equilibria and snaps" }
        ));
    }
    for b in &r.branch_changes {
        s.push_str(&format!(
            "branch change at step {} ({}): the previous step's equilibrium no longer exists; run a sweep to locate the fold\n",
            b.step,
            b.model.name()
        ));
    }
    for m in &r.marker_summary {
        s.push_str(&format!(
            "{}: tip error mean/median/max {:.2}/{:.2}/{:.2} mm ({:.2}/{:.2}/{:.2} % of length) over {} rows{}\n",
            m.model.name(),
            m.tip_error_mm.mean,
            m.tip_error_mm.median,
            m.tip_error_mm.max,
            m.tip_error_percent_length.mean,
            m.tip_error_percent_length.median,
            m.tip_error_percent_length.max,
            m.rows,
            m.tangent_error_deg.map(|t| format!(", tangent {:.1}/{:.1}/{:.1}°", t.mean, t.median, t.max)).unwrap_or_default()
        ));
        if let Some(p) = &m.point_error_mm {
            s.push_str(&format!("  backbone points: mean/median/max {:.2}/{:.2}/{:.2} mm\n", p.mean, p.median, p.max));
        }
        if let Some(r) = &m.registration {
            s.push_str(&format!(
                "  registration fitted on {} training rows ({:.2}°, t = [{:.2}, {:.2}, {:.2}] mm): train {:.2} mm; test raw {:.2} mm → registered {:.2} mm mean ({} rows)\n",
                r.train_rows,
                r.angle_deg,
                r.translation_mm[0],
                r.translation_mm[1],
                r.translation_mm[2],
                r.train_registered.tip_mm.mean,
                r.test_raw.tip_mm.mean,
                r.test_registered.tip_mm.mean,
                r.test_rows
            ));
        }
    }
    s
}
