//! A short markdown digest of a run for a CI job page: per model the tip at the last step and
//! how many selected equilibria were unconverged or unstable, the snaps, the design check and
//! the marker errors.

use super::schema::{Report, StepReport};
use crate::units::{number, to_mm, Unit};
use cannula_core::ModelKind;

/// What the digest keeps of the steps (a few numbers per model, whatever the run's length).
#[derive(Debug, Default)]
pub struct Digest {
    steps: usize,
    /// Per model: tip at the last step \[m\], equilibria there, unconverged and unstable
    /// selections over the run.
    models: Vec<(ModelKind, [f64; 3], usize, usize, usize)>,
}

impl Digest {
    /// Takes one step.
    pub fn step(&mut self, st: &StepReport) {
        self.steps += 1;
        for (mi, m) in st.models.iter().enumerate() {
            let e = &m.equilibria[m.selected];
            if self.models.len() <= mi {
                self.models.push((m.model, e.tip_m, 0, 0, 0));
            }
            let d = &mut self.models[mi];
            d.1 = e.tip_m;
            d.2 = m.equilibria.len();
            d.3 += usize::from(!e.converged);
            d.4 += usize::from(!e.stable);
        }
    }

    /// The markdown section of scene `title` (snap inputs in `swept`'s unit).
    pub fn markdown(&self, title: &str, r: &Report, swept: Option<Unit>) -> String {
        let unit = swept.unwrap_or(Unit::Rad);
        let mut md = format!("### {title}\n\n{} steps on `{}`.\n\n", self.steps, r.timeline);
        md.push_str("| model | tip at the last step [mm] | equilibria there | unconverged | unstable |\n|---|---|---|---|---|\n");
        for (model, tip, eqs, unconverged, unstable) in &self.models {
            let t = tip.map(to_mm);
            md.push_str(&format!(
                "| {} | ({:.3}, {:.3}, {:.3}) | {eqs} | {unconverged} | {unstable} |\n",
                model.name(),
                t[0],
                t[1],
                t[2]
            ));
        }
        if !r.snaps.is_empty() {
            let at: Vec<String> = r
                .snaps
                .iter()
                .map(|s| format!("step {} at {} {}", s.step, number(unit.from_si(s.at)), unit.key()))
                .collect();
            md.push_str(&format!("\n**{} snaps**: {}.\n", r.snaps.len(), at.join("; ")));
        }
        if !r.branch_changes.is_empty() {
            md.push_str(&format!("\n**{} branch changes** in the list.\n", r.branch_changes.len()));
        }
        for note in &r.notes {
            md.push_str(&format!("\nNote: {note}.\n"));
        }
        if let Some(d) = &r.design {
            md.push_str(&format!(
                "\nTwo-tube design check: λ = {:.3}, b = {:.3}: {}.\n",
                d.lambda,
                d.b,
                if d.snap_free { "snap-free" } else { "not snap-free" }
            ));
        }
        for m in &r.marker_summary {
            md.push_str(&format!(
                "\n{} vs markers: tip error mean / median / max {:.2} / {:.2} / {:.2} mm over {} rows.\n",
                m.model.name(),
                m.tip_error_mm.mean,
                m.tip_error_mm.median,
                m.tip_error_mm.max,
                m.rows
            ));
        }
        md + "\n"
    }
}
