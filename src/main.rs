//! `cannula`: command-line front end. Parses flags, reads files (regular files of bounded size),
//! streams the solved steps into the recording or the report, writes outputs atomically, and maps
//! errors to exit codes: 0 success, 1 bad input or failed solve or write, 2 usage error (clap),
//! 130 interrupted.

mod cli;

use anyhow::{bail, Context, Result};
use cannula::measurement::registration::Rigid;
use cannula::measurement::{fit, markers};
use cannula::recording;
use cannula::report::{self, Columns, Digest, JsonStream, ReportBuilder};
use cannula::scene::{self, RunSummary, StepResult, StepSink};
use clap::{Parser, Subcommand, ValueEnum};
use cli::files::{Output, DEFAULT_MAX_FILE_MIB};
use cli::loaded::{load, read_markers, Loaded};
use cli::stdout::emit;
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "cannula",
    version,
    about = "Shapes of concentric-tube robots (Rucker & Webster 2008 mechanics) as Rerun recordings"
)]
#[command(after_help = "Examples:
  cannula render                                # embedded default scene → full-overlap.rrd
  cannula render snap-sweep --spawn             # stream to a new viewer
  cannula render scenes/long-cannula.toml -o long.rrd
  cannula solve scenes/snap-sweep.toml --format json > sweep.json
  cannula scenes                                # list the embedded scenes
  cannula fit scenes/dupont-em.toml --params ratio,stiffness:tube3,kappa:tube3,lag:tube2,lag:tube3 --register -o calibrated.toml
  cannula fit scenes/dupont-em.toml --params lag:tube2 --train 0..435   # test on the rest
  cannula sample three-tube --count 1000000 --beta-span-mm 10 --shard 0/4 -o part-0.parquet
  cannula sample snap-sweep --grid 8 --design kappa_per_m:outer=2..12 --design kappa_per_m:inner=2..12 --recording study.rrd
  rerun full-overlap.rrd                        # replay (pip install rerun-sdk==0.36.3)

  cannula diff old-artifacts/ new-artifacts/ --format markdown   # what changed between two CI runs

Exit status: 0 success; 1 bad input, failed solve or failed write; 2 usage error; 130 interrupted.
diff: 0 same within the thresholds, 1 differs, 2 cannot compare.")]
struct Cli {
    /// Largest scene or marker file read [MiB].
    #[arg(long, global = true, default_value_t = DEFAULT_MAX_FILE_MIB)]
    max_file_mib: u64,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve a scene and write a Rerun recording (.rrd), or stream it to a viewer.
    Render {
        /// Scene file (TOML) or the name of an embedded scene; default: the embedded default.
        scene: Option<String>,
        /// Output file (default: `<scene name>.rrd` in the current directory).
        #[arg(short, long, conflicts_with_all = ["spawn", "connect"])]
        output: Option<PathBuf>,
        /// Stream to a new Rerun viewer (the `rerun` executable on PATH) instead of a file.
        #[arg(long)]
        spawn: bool,
        /// Stream to a running Rerun viewer instead of a file (default address: the viewer's own).
        #[arg(long, num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy", conflicts_with = "spawn", value_parser = cli::viewer::parse_url)]
        connect: Option<String>,
        /// Render only steps 0 ..= K (e.g. to look at the state just before a snap).
        #[arg(long, value_name = "K")]
        until_step: Option<usize>,
        /// Fixed recording id (default: `cannula-<scene name>`, so outputs are reproducible).
        #[arg(long)]
        recording_id: Option<String>,
    },
    /// Solve a scene and print tips, equilibria, stability, convergence and snaps.
    Solve {
        /// Scene file (TOML) or the name of an embedded scene.
        scene: String,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
        /// With --format json: include the backbone of each selected equilibrium (s, position,
        /// φ, ψ_i, ψ_i').
        #[arg(long)]
        shape: bool,
        /// Also write a short markdown digest (tips, snaps, marker errors) to this file.
        #[arg(long)]
        summary: Option<PathBuf>,
    },
    /// Calibrate robot and input parameters on the scene's measured markers (Levenberg–Marquardt):
    /// fit on a training subset, report a disjoint test subset, write the calibrated scene.
    Fit {
        /// Scene file with a [markers] section.
        scene: String,
        /// Comma-separated parameters: nu (kept in (0, 0.5)), ratio (effective EI/GJ), kappa:<tube>, stiffness:<tube>, curved_length:<tube> (where the curve starts, at a fixed tube length), offset:<tube>, lag:<tube>, beta_lag:<tube>, play:<tube>, beta_play:<tube> (backlash, kept in [0, 45°) / [0, 5 mm)), drag:<tube> (turned by the tube inside it through friction, up to a limit kept in [0, 45°); not the innermost tube).
        #[arg(long, value_delimiter = ',', required = true)]
        params: Vec<String>,
        /// Fit a rigid registration inside the loop (test errors use the training registration);
        /// without it a `[markers.registration]` of the scene is held fixed.
        #[arg(long)]
        register: bool,
        /// Training rows (`a..b` or `i,j,k`, indices into the selected marker rows); default
        /// `markers.train_rows`, else every ~10th row (or the rows --test leaves).
        #[arg(long)]
        train: Option<String>,
        /// Test rows (same syntax); default `markers.test_rows`, else the row 5 after each
        /// training row (or the rows --train leaves).
        #[arg(long)]
        test: Option<String>,
        /// Weight of the tip orientation (tangent and roll errors) in the fit's residual [mm per
        /// degree]; 0 (default): tip positions only.
        #[arg(long, default_value_t = 0.0)]
        orientation_weight: f64,
        /// Calibrated scene to write.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Output format of the report.
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
    /// A study: the scene's robot over many configurations (random or grid over α, β and
    /// design parameters), one deterministic shard per process, written as Parquet.
    Sample(cli::sample::SampleArgs),
    /// What changed between two runs: recordings (.rrd), `solve --format json` reports, or
    /// directories of them. Exit 0 same within the thresholds, 1 differs, 2 cannot compare.
    Diff(cli::diff::DiffArgs),
    /// List the embedded scenes.
    Scenes,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum Format {
    Table,
    Json,
    Csv,
}

fn fit(
    l: &Loaded,
    params: &[String],
    (register, orientation_weight): (bool, f64),
    (train, test): (Option<&str>, Option<&str>),
    output: Option<&Path>,
    format: Format,
) -> Result<()> {
    l.check_outputs(&[("--output", output)])?;
    if l.scene.loads.is_some() {
        bail!(
            "{}: fit calibrates the unloaded model, and this scene has [loads] (which `solve` applies): its errors \
             would not be the ones `solve` reports; remove [loads] to calibrate, then add them back",
            l.origin
        );
    }
    let markers = read_markers(l)?.with_context(|| format!("{}: the scene has no [markers] section", l.origin))?;
    let (Some(original), Some(source)) = (&l.text, &l.scene.markers) else {
        bail!("{}: fit needs a scene file with a [markers] section", l.origin);
    };
    // Checked before the fit runs: a bad output is not found out after minutes of work.
    let out_file = output.map(Output::new).transpose()?;
    let params = params.iter().map(|p| fit::Param::parse(p.trim(), &l.scene.robot)).collect::<Result<Vec<_>, _>>()?;
    let chosen = |flag: &str,
                  cli: Option<&str>,
                  scene: &Option<markers::RowSelection>|
     -> Result<Option<markers::RowSelection>> {
        let sel = match cli {
            Some(t) => Some(markers::RowSelection::parse(t).map_err(|r| anyhow::anyhow!("--{flag} {t:?}: {r}"))?),
            None => scene.clone(),
        };
        if let Some(s) = &sel {
            s.within(markers.len(), "the selected marker rows")
                .map_err(|r| anyhow::anyhow!("--{flag} / markers.{flag}_rows {r}"))?;
        }
        Ok(sel)
    };
    let (train_sel, test_sel) = (chosen("train", train, &source.train_rows)?, chosen("test", test, &source.test_rows)?);
    let (train, test) =
        fit::split(markers.len(), train_sel.as_ref(), test_sel.as_ref()).with_context(|| l.origin.clone())?;
    if !(orientation_weight.is_finite() && orientation_weight >= 0.0) {
        bail!("--orientation-weight {orientation_weight}: must be a finite number ≥ 0 [mm per degree]");
    }
    let spec = fit::FitSpec { params, train, test, register, solver: l.scene.options.shooting(), orientation_weight };
    let out = fit::fit(&l.scene.robot, &source.input, &markers, &spec)
        .with_context(|| format!("{}: fit failed", l.origin))?;
    let text = report::fit::table(&out, &spec);
    match format {
        Format::Json => emit(&(serde_json::to_string_pretty(&report::fit::json(&out, &spec))? + "\n"))?,
        _ => emit(&text)?,
    }
    if let Some(file) = out_file {
        // The marker path is made absolute: the calibrated scene may live elsewhere.
        let markers_path = l.marker_path().unwrap_or_default();
        let markers_path = markers_path.canonicalize().ok().map(|p| p.display().to_string());
        // The registration the comparison needs: the fitted one after the scene's fixed one.
        let fixed = source.registration.unwrap_or_else(Rigid::identity);
        let registration = if register { Some(out.after.registration.then(&fixed)) } else { source.registration };
        let calibrated = scene::write::Calibrated {
            robot: &out.robot,
            input: &out.input,
            markers_file: markers_path.as_deref(),
            registration: registration.as_ref(),
            rows: (&spec.train, &spec.test),
        };
        let toml = scene::write::calibrated_toml(original, &calibrated, &text)?;
        let shown = file.target().display().to_string();
        file.write_all(&toml)?;
        eprintln!("wrote {shown}");
    }
    Ok(())
}

/// A progress bar on a terminal (hidden otherwise) counting solves.
fn progress_bar() -> indicatif::ProgressBar {
    cli::progress::bar("solving {bar:30} {pos}/{len} solves (configurations × models), {per_sec}, {eta} left", 0)
}

/// Runs the scene, handing each step to `sink`; warns about unconverged or unstable selections.
fn run(l: &Loaded, markers: Option<Vec<markers::Marker>>, sink: &mut dyn StepSink) -> Result<RunSummary> {
    let bar = progress_bar();
    let mut warn = Warnings { inner: sink, bad: 0, first: None, lines: cli::progress::Lines::new(l.origin.as_str()) };
    let summary = scene::run_streaming(
        &l.scene,
        markers,
        &|done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        },
        &mut warn,
    )
    .with_context(|| format!("{}: solving failed", l.origin))?;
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
    lines: cli::progress::Lines<'a>,
}

impl StepSink for Warnings<'_> {
    fn step(&mut self, st: &StepResult, summary: &RunSummary) -> cannula::Result<()> {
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
    let summary = run(l, markers, &mut p)?;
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

/// Steps between waits for Rerun's file writer: the recording held in memory stays bounded by
/// this many steps however slowly the writer drains (chunks are cut at fixed step counts, so the
/// content does not depend on timing).
const DRAIN_EVERY: usize = 256;

/// `render`: steps logged into the recording as they are solved.
struct Logger<'a> {
    recorder: recording::Recorder<'a>,
    stream: &'a rerun::RecordingStream,
    file: Option<&'a Output>,
    /// The viewer streamed to (`--connect`), checked at every drain.
    viewer: Option<&'a str>,
    steps: usize,
    /// Why the output stopped taking data, if it did.
    failed: Option<anyhow::Error>,
}

impl StepSink for Logger<'_> {
    fn step(&mut self, st: &StepResult, summary: &RunSummary) -> cannula::Result<()> {
        self.recorder.step(st, summary)?;
        self.steps += 1;
        if !self.steps.is_multiple_of(DRAIN_EVERY) {
            return Ok(());
        }
        let drained = match (self.file, self.viewer) {
            (Some(file), _) => drain(self.stream, file),
            (None, Some(url)) => match self.stream.flush_with_timeout(std::time::Duration::from_secs(10)) {
                Err(rerun::sink::SinkFlushError::Timeout) | Ok(()) => Ok(()),
                Err(e) => Err(anyhow::anyhow!("--connect {url}: the viewer went away ({e}); nothing more was sent")),
            },
            (None, None) => Ok(()),
        };
        if let Err(e) = drained {
            let msg = e.to_string();
            self.failed = Some(e);
            return Err(cannula::Error::Stopped(msg));
        }
        Ok(())
    }
}

/// Waits until Rerun's file writer has written everything logged so far. Its writer can stop on
/// a write error and leave a flush waiting for it: wait in short slices, and between them check
/// that the directory still takes data; if it does not, the diagnosis (the stream is then dead).
fn drain(rec: &rerun::RecordingStream, file: &Output) -> Result<()> {
    loop {
        match rec.flush_with_timeout(std::time::Duration::from_secs(2)) {
            Ok(()) => return Ok(()),
            Err(rerun::sink::SinkFlushError::Timeout) if file.writable() => continue,
            Err(_) => return Err(file.diagnose()),
        }
    }
}

/// Where a recording goes.
enum Sink {
    File(PathBuf),
    Spawn,
    Connect(String),
}

fn render(l: &Loaded, sink: Sink, until: Option<usize>, id: Option<String>) -> Result<()> {
    let file = match &sink {
        Sink::File(p) => {
            l.check_outputs(&[("--output", Some(p))])?;
            Some(Output::new(p)?)
        }
        Sink::Connect(url) => {
            cli::viewer::check_listening(url)?;
            None
        }
        Sink::Spawn => None,
    };
    let viewer = match &sink {
        Sink::Connect(url) => Some(url.as_str()),
        _ => None,
    };
    let mut markers = read_markers(l)?;
    let scene = match until {
        Some(k) => {
            if let Some(m) = markers.as_mut() {
                m.truncate(k + 1);
            }
            l.scene.truncated(k + 1)
        }
        None => l.scene.clone(),
    };
    let plan = scene::plan(&scene, markers.as_deref());
    let id = id.or_else(|| l.scene.recording_id.clone()).unwrap_or_else(|| format!("cannula-{}", l.scene.name));
    let builder = rerun::RecordingStreamBuilder::new(recording::APP_ID)
        .recording_id(id)
        .batcher_config(recording::batcher_config());
    let rec = match (&sink, &file) {
        (_, Some(file)) => builder.save(file.tmp()).map_err(|_| file.diagnose())?,
        (Sink::Spawn, _) => builder.spawn().context("cannot start a Rerun viewer (is `rerun` on PATH?)")?,
        (Sink::Connect(url), _) => builder
            .connect_grpc_opts(url.clone())
            .with_context(|| format!("cannot connect to a Rerun viewer at {url}"))?,
        (Sink::File(_), None) => unreachable!("a file sink has an output"),
    };
    let l = &Loaded { scene, origin: l.origin.clone(), dir: l.dir.clone(), text: None, max_file_mib: l.max_file_mib };
    rec.set_log_time_enabled(false);
    let recorder = recording::Recorder::begin(&rec, &l.scene, &plan).context("logging failed")?;
    let mut logger = Logger { recorder, stream: &rec, file: file.as_ref(), viewer, steps: 0, failed: None };
    let ran = run(l, markers, &mut logger);
    if let Some(e) = logger.failed.take() {
        std::mem::forget(rec); // its writer is gone; the process ends now
        return Err(e);
    }
    let summary = ran?;
    logger.recorder.finish(&summary).context("logging failed")?;
    match file {
        Some(file) => {
            if let Err(e) = drain(&rec, &file) {
                std::mem::forget(rec); // its writer is gone; the process ends now
                return Err(e);
            }
            drop(rec); // writes the footer
            let shown = file.target().display().to_string();
            file.commit()?;
            eprintln!("wrote {shown} ({} steps, {} models)", summary.plan.steps, l.scene.models.len());
        }
        None => {
            if let Err(e) = rec.flush_with_timeout(std::time::Duration::from_secs(30)) {
                std::mem::forget(rec); // its client may wait for a viewer that is gone
                bail!("sending to the viewer failed: {e}");
            }
            eprintln!("sent {} steps, {} models to the viewer", summary.plan.steps, l.scene.models.len());
        }
    }
    Ok(())
}

fn main() -> std::process::ExitCode {
    cli::files::install_interrupt_cleanup();
    let cli = Cli::parse();
    let max = cli.max_file_mib;
    let r = match cli.command {
        Command::Render { scene, output, spawn, connect, until_step, recording_id } => load(scene.as_deref(), max)
            .and_then(|l| {
                let sink = match (spawn, connect) {
                    (true, _) => Sink::Spawn,
                    (_, Some(url)) => Sink::Connect(url),
                    _ => Sink::File(output.unwrap_or_else(|| PathBuf::from(format!("{}.rrd", l.scene.name)))),
                };
                render(&l, sink, until_step, recording_id)
            }),
        Command::Solve { scene, format, shape, summary } => {
            load(Some(&scene), max).and_then(|l| solve(&l, format, shape, summary.as_deref()))
        }
        Command::Fit { scene, params, register, train, test, orientation_weight, output, format } => {
            load(Some(&scene), max).and_then(|l| {
                let split = (train.as_deref(), test.as_deref());
                fit(&l, &params, (register, orientation_weight), split, output.as_deref(), format)
            })
        }
        Command::Sample(args) => load(Some(&args.scene), max).and_then(|l| cli::sample::run(&l, &args)),
        Command::Diff(args) => {
            return match cli::diff::run(&args, max) {
                Ok(false) => std::process::ExitCode::SUCCESS,
                Ok(true) => std::process::ExitCode::from(1),
                Err(e) => {
                    eprintln!("error: {e:#}");
                    std::process::ExitCode::from(2)
                }
            }
        }
        Command::Scenes => {
            let mut text = String::new();
            for (name, body) in scene::EMBEDDED {
                let desc = scene::parse(body).map(|s| s.description).unwrap_or_else(|e| format!("(invalid: {e})"));
                text.push_str(&format!(
                    "{name:16} {desc}{}\n",
                    if *name == scene::DEFAULT { "  [default]" } else { "" }
                ));
            }
            emit(&text)
        }
    };
    match r {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
