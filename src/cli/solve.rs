//! `cannula solve`: the report of a scene (table, CSV or JSON, streamed step by step) and an
//! optional markdown digest.

use super::files::Output;
use super::loaded::{read_markers, Loaded};
use super::stdout::emit;
use super::Format;
use anyhow::Result;
use cannula::report::{self, Columns, Digest, JsonStream, ReportBuilder};
use cannula::scene::{self, RunSummary, StepResult, StepSink};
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
    solve(l, a.format, a.shape, a.summary.as_deref())
}

/// `solve`: the report written step by step in the chosen format.
struct Printer<'a> {
    builder: ReportBuilder<'a>,
    format: Format,
    shape: bool,
    columns: Columns,
    json: JsonStream,
    digest: Digest,
    failed: Option<anyhow::Error>,
}

impl StepSink for Printer<'_> {
    fn step(&mut self, st: &StepResult, _: &RunSummary) -> cannula::Result<()> {
        let rep = self.builder.step(st, self.shape && self.format == Format::Json);
        self.digest.step(&rep);
        let text = match self.format {
            Format::Json => self.json.step(&rep),
            Format::Csv => report::csv::step(&self.columns, &rep),
            Format::Table => report::table::step(&self.columns, &rep),
        };
        if let Err(e) = emit(&text) {
            self.failed.get_or_insert(e);
        }
        Ok(())
    }
}

fn solve(l: &Loaded, format: Format, shape: bool, summary_file: Option<&Path>) -> Result<()> {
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
    };
    match format {
        Format::Json => emit(&p.json.begin(&empty(&plan)))?,
        Format::Csv => emit(&report::csv::header(&p.columns))?,
        Format::Table => emit(&report::table::header(&p.columns, &l.scene.name, plan.steps))?,
    }
    let summary = super::steps::run(l, markers, &mut p)?;
    if let Some(e) = p.failed.take() {
        return Err(e);
    }
    let rep = p.builder.finish(&summary);
    match format {
        Format::Json => emit(&p.json.finish(&rep))?,
        Format::Csv => {}
        Format::Table => emit(&report::table::tail(&rep, p.columns.swept()))?,
    }
    if let Some(file) = summary_out {
        file.write_all(&p.digest.markdown(&l.scene.name, &rep, p.columns.swept()))?;
    }
    Ok(())
}
