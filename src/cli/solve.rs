//! `cannula solve`: the report of a scene (table, CSV or JSON, streamed step by step) and an
//! optional markdown digest.

use super::files::Output;
use super::loaded::{read_markers, Loaded};
use super::stdout::emit;
use super::Format;
use crate::report::{self, Columns, Digest, JsonStream, ReportBuilder};
use crate::scene::{self, RunSummary, StepResult, StepSink};
use anyhow::Result;
use std::path::{Path, PathBuf};

/// The flags of `cannula solve`.
#[derive(clap::Args)]
pub struct SolveArgs {
    /// Scene file (TOML) or the name of an embedded scene.
    pub scene: String,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// With --format json: include the backbone of each selected equilibrium (s, position,
    /// φ, ψ_i, ψ_i').
    #[arg(long)]
    pub shape: bool,
    /// Also write a short markdown digest (tips, snaps, marker errors) to this file.
    #[arg(long)]
    pub summary: Option<PathBuf>,
}

/// Runs `cannula solve` on a loaded scene.
pub fn exec(l: &Loaded, a: &SolveArgs) -> Result<()> {
    solve(l, a.format, a.shape, a.summary.as_deref(), &mut emit)
}

/// The text `cannula solve` prints for `l` in `format` (with the backbones: `shape`).
pub fn report_text(l: &Loaded, format: Format, shape: bool) -> Result<String> {
    let mut text = String::new();
    solve(l, format, shape, None, &mut |t| {
        text.push_str(t);
        Ok(())
    })?;
    Ok(text)
}

/// `solve`: the report written step by step in the chosen format.
struct Printer<'a, 'o> {
    builder: ReportBuilder<'a>,
    format: Format,
    shape: bool,
    columns: Columns,
    json: JsonStream,
    digest: Digest,
    failed: Option<anyhow::Error>,
    out: &'o mut dyn FnMut(&str) -> Result<()>,
}

impl StepSink for Printer<'_, '_> {
    fn step(&mut self, st: &StepResult, _: &RunSummary) -> crate::Result<()> {
        let rep = self.builder.step(st, self.shape && self.format == Format::Json);
        self.digest.step(&rep);
        let text = match self.format {
            Format::Json => self.json.step(&rep),
            Format::Csv => report::csv::step(&self.columns, &rep),
            Format::Table => report::table::step(&self.columns, &rep),
        };
        if let Err(e) = (self.out)(&text) {
            self.failed.get_or_insert(e);
        }
        Ok(())
    }
}

fn solve(
    l: &Loaded,
    format: Format,
    shape: bool,
    summary_file: Option<&Path>,
    out: &mut dyn FnMut(&str) -> Result<()>,
) -> Result<()> {
    l.check_outputs(&[("--summary", summary_file)])?;
    let summary_out = summary_file.map(Output::new).transpose()?;
    let markers = read_markers(l)?;
    let plan = scene::plan(&l.scene, markers.as_deref());
    let empty = |plan: &scene::Plan| {
        ReportBuilder::new(&l.scene).finish(&RunSummary {
            plan: plan.clone(),
            snaps: Vec::new(),
            branch_changes: Vec::new(),
        })
    };
    let mut p = Printer {
        builder: ReportBuilder::new(&l.scene),
        format,
        shape,
        columns: Columns::of(&l.scene, &plan),
        json: JsonStream::default(),
        digest: Digest::default(),
        failed: None,
        out,
    };
    match format {
        Format::Json => (p.out)(&p.json.begin(&empty(&plan)))?,
        Format::Csv => (p.out)(&report::csv::header(&p.columns))?,
        Format::Table => (p.out)(&report::table::header(&p.columns, &l.scene.name, plan.steps))?,
    }
    let summary = super::steps::run(l, markers, &mut p)?;
    if let Some(e) = p.failed.take() {
        return Err(e);
    }
    let rep = p.builder.finish(&summary);
    match format {
        Format::Json => (p.out)(&p.json.finish(&rep))?,
        Format::Csv => {}
        Format::Table => (p.out)(&report::table::tail(&rep, p.columns.swept()))?,
    }
    if let Some(file) = summary_out {
        file.write_all(&p.digest.markdown(&l.scene.name, &rep, p.columns.swept()))?;
    }
    Ok(())
}
