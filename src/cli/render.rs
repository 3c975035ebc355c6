//! `cannula render`: a scene's recording, written to an .rrd file (atomically, with bounded
//! memory) or streamed to a viewer (`--spawn`, `--connect`).

use super::files::Output;
use super::loaded::{read_markers, Loaded};
use crate::recording;
use crate::scene::{self, RunSummary, StepResult, StepSink};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

/// The flags of `cannula render`.
#[derive(clap::Args)]
pub struct RenderArgs {
    /// Scene file (TOML) or the name of an embedded scene; default: the embedded default.
    pub scene: Option<String>,
    /// Output file (default: `<scene name>.rrd` in the current directory).
    #[arg(short, long, conflicts_with_all = ["spawn", "connect"])]
    pub output: Option<PathBuf>,
    /// Stream to a new Rerun viewer (the `rerun` executable on PATH) instead of a file.
    #[arg(long)]
    pub spawn: bool,
    /// Stream to a running Rerun viewer instead of a file (default address: the viewer's own).
    #[arg(long, num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy", conflicts_with = "spawn", value_parser = super::viewer::parse_url)]
    pub connect: Option<String>,
    /// Render only steps 0 ..= K (e.g. to look at the state just before a snap).
    #[arg(long, value_name = "K")]
    pub until_step: Option<usize>,
    /// Fixed recording id (default: `cannula-<scene name>`, so outputs are reproducible).
    #[arg(long)]
    pub recording_id: Option<String>,
}

/// Runs `cannula render` on a loaded scene.
pub fn exec(l: &Loaded, a: RenderArgs) -> Result<()> {
    let sink = match (a.spawn, a.connect) {
        (true, _) => Sink::Spawn,
        (_, Some(url)) => Sink::Connect(url),
        _ => Sink::File(a.output.unwrap_or_else(|| PathBuf::from(format!("{}.rrd", l.scene.name)))),
    };
    render(l, sink, a.until_step, a.recording_id)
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
    /// The output stopped taking data (its writer is gone; the error travels as `Error::Sink`).
    failed: bool,
}

impl StepSink for Logger<'_> {
    fn step(&mut self, st: &StepResult, summary: &RunSummary) -> crate::Result<()> {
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
            self.failed = true;
            return Err(crate::Error::Sink(e.into()));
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

/// Writes a recording built at once by `build` into `out` (atomically: the file appears whole or
/// not at all), with recording id `id`.
pub fn write_recording(
    out: Output,
    id: String,
    build: impl FnOnce(&rerun::RecordingStream) -> recording::RecResult<()>,
) -> Result<()> {
    let rec = rerun::RecordingStreamBuilder::new(recording::APP_ID)
        .recording_id(id)
        .batcher_config(recording::batcher_config())
        .save(out.tmp())
        .map_err(|_| out.diagnose())?;
    rec.set_log_time_enabled(false);
    build(&rec).context("logging failed")?;
    let shown = close(rec, out)?;
    eprintln!("wrote {shown}");
    Ok(())
}

/// Waits for the file writer of `rec`, writes the footer and moves `out` into place; returns
/// the file's name as shown.
fn close(rec: rerun::RecordingStream, out: Output) -> Result<String> {
    if let Err(e) = drain(&rec, &out) {
        std::mem::forget(rec); // its writer is gone; the process ends now
        return Err(e);
    }
    drop(rec); // writes the footer
    let shown = out.target().display().to_string();
    out.commit()?;
    Ok(shown)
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
            super::viewer::check_listening(url)?;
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
    // The recorder lays out the whole scene (the same views for every --until-step).
    let whole = &l.scene;
    let l = &Loaded {
        scene,
        origin: l.origin.clone(),
        dir: l.dir.clone(),
        text: None,
        max_file_mib: l.max_file_mib,
        table_files: l.table_files.clone(),
    };
    rec.set_log_time_enabled(false);
    let recorder = recording::Recorder::begin(&rec, whole, &plan).context("logging failed")?;
    let mut logger = Logger { recorder, stream: &rec, file: file.as_ref(), viewer, steps: 0, failed: false };
    let ran = super::steps::run(l, markers, &mut logger);
    if logger.failed {
        let e = ran.err().unwrap_or_else(|| anyhow::anyhow!("the output stopped taking data"));
        std::mem::forget(rec); // its writer is gone; the process ends now
        return Err(e);
    }
    let summary = ran?;
    logger.recorder.finish(&summary).context("logging failed")?;
    match file {
        Some(file) => {
            let shown = close(rec, file)?;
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
