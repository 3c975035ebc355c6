//! The human-readable table of a report, written step by step with fixed column widths, then
//! the snaps, branch changes, design check and marker errors.

use super::csv::Columns;
use super::schema::{Report, StepReport};
use crate::units::Unit;

/// Width of a column: its header, but at least 9 characters (12 for tip coordinates, 20 for the
/// model name); longer values push the row right rather than being cut.
fn width(name: &str) -> usize {
    let min = match name {
        "model" => 20,
        n if n.starts_with("tip_") && n.ends_with("_m") => 12,
        "theta0_rad" => 13,
        "step" | "eq" => 4,
        _ => 9,
    };
    name.chars().count().max(min)
}

fn line(cols: &Columns, cells: &[String]) -> String {
    let l: Vec<String> = cells.iter().zip(cols.header()).map(|(v, h)| format!("{v:>w$}", w = width(h))).collect();
    l.join("  ").trim_end().to_string() + "\n"
}

/// The title and header lines.
pub fn header(cols: &Columns, scene: &str, steps: usize) -> String {
    format!("scene {scene} ({steps} steps)\n") + &line(cols, cols.header())
}

/// The lines of one step.
pub fn step(cols: &Columns, st: &StepReport) -> String {
    cols.rows(st).iter().map(|r| line(cols, r)).collect()
}

/// What follows the rows: snaps (input values in `swept`'s unit), branch changes, the design
/// check and the marker errors.
pub fn tail(r: &Report, swept: Option<Unit>) -> String {
    let mut s = String::new();
    let unit = swept.unwrap_or(Unit::Rad);
    let angle = |t: Option<f64>| t.map(|v| format!("{v:.4} rad")).unwrap_or_else(|| "–".into());
    for sn in &r.snaps {
        s.push_str(&format!(
            "snap at step {}: fold at {:.7} {} (bracket {:.1e} {}), θ(0) {} → {}, energy released {:.4e} J\n",
            sn.step,
            unit.from_si(sn.at),
            unit.key(),
            unit.from_si(sn.bracket),
            unit.key(),
            angle(sn.theta0_before_rad),
            angle(sn.theta0_after_rad),
            sn.energy_released_j
        ));
    }
    for note in &r.notes {
        s.push_str(&format!("note: {note}\n"));
    }
    if let Some(d) = &r.design {
        s.push_str(&format!(
            "design (first configuration): λ = {:.4}, b = {:.4}, margin {:.4} → {}\n",
            d.lambda,
            d.b,
            d.margin,
            if d.snap_free {
                "snap-free for every Δα"
            } else {
                "NOT snap-free: some Δα has several equilibria and snaps"
            }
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
            m.tangent_error_deg
                .map(|t| format!(", tangent {:.1}/{:.1}/{:.1}°", t.mean, t.median, t.max))
                .unwrap_or_default()
        ));
        if let (Some(r), Some(o), Some(mu)) = (&m.roll_error_deg, &m.orientation_error_deg, m.roll_mount_deg) {
            s.push_str(&format!(
                "  roll about the tangent (mount {:.1}° removed): {:.1}/{:.1}/{:.1}°; tip frame {:.1}/{:.1}/{:.1}°\n",
                mu, r.mean, r.median, r.max, o.mean, o.median, o.max
            ));
        }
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
