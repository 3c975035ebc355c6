//! Running a scene's steps for a command: a progress bar on a terminal, progress lines
//! otherwise, and a warning for selected equilibria that are unconverged or unstable.

use super::loaded::Loaded;
use crate::measurement::markers;
use crate::scene::{self, RunSummary, StepResult, StepSink};
use anyhow::Result;

/// A progress bar on a terminal (hidden otherwise) counting solves.
fn progress_bar() -> indicatif::ProgressBar {
    super::progress::bar("solving {bar:30} {pos}/{len} solves (configurations × models), {per_sec}, {eta} left", 0)
}

/// Runs the scene, handing each step to `sink`; warns about unconverged or unstable selections.
pub fn run(l: &Loaded, markers: Option<Vec<markers::Marker>>, sink: &mut dyn StepSink) -> Result<RunSummary> {
    let bar = progress_bar();
    let mut warn = Warnings { inner: sink, bad: 0, first: None, lines: super::progress::Lines::new(l.origin.as_str()) };
    let ran = scene::run_streaming(
        &l.scene,
        markers,
        &|done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        },
        &mut warn,
    );
    let summary = match ran {
        Ok(s) => s,
        // The sink's own error (it names its output), not a solver failure.
        Err(crate::Error::Sink(e)) => return Err(anyhow::Error::from_boxed(e)),
        Err(e) => return Err(anyhow::Error::new(e).context(format!("{}: solving failed", l.origin))),
    };
    bar.finish_and_clear();
    if let Some(first) = &warn.first {
        eprintln!("warning: {} selected equilibria are unconverged or unstable; first: {first}", warn.bad);
    }
    Ok(summary)
}

/// Passes steps on and notes selected equilibria that are unconverged or unstable (the numbers
/// are still written: the caller decides).
struct Warnings<'a> {
    inner: &'a mut dyn StepSink,
    bad: usize,
    first: Option<String>,
    /// Progress lines when standard error is not a terminal.
    lines: super::progress::Lines<'a>,
}

impl StepSink for Warnings<'_> {
    fn step(&mut self, st: &StepResult, summary: &RunSummary) -> crate::Result<()> {
        let snaps = summary.snaps.len();
        let snaps = format!("{snaps} snap{}", if snaps == 1 { "" } else { "s" });
        self.lines.tick(st.index as u64 + 1, summary.plan.steps as u64, "steps", &snaps);
        for sol in &st.models {
            let e = sol.selected();
            if !e.convergence.converged || !e.stability.stable {
                self.bad += 1;
                self.first.get_or_insert_with(|| {
                    format!(
                        "step {} {}: converged {}, residual {:.1e}, stable {}",
                        st.index,
                        sol.model.name(),
                        e.convergence.converged,
                        e.convergence.residual,
                        e.stability.stable
                    )
                });
            }
        }
        self.inner.step(st, summary)
    }
}
