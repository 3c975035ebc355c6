//! `cannula`: command-line front end. Parses flags, reads files, calls the library, writes
//! outputs atomically, maps errors to a non-zero exit code.

use anyhow::{bail, Context, Result};
use cannula::recording;
use cannula::scene::{self, markers, report, Scene};
use clap::{Parser, Subcommand, ValueEnum};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(name = "cannula", version, about = "Shapes of concentric-tube robots (Rucker & Webster 2008 mechanics) as Rerun recordings")]
#[command(after_help = "Examples:
  cannula render                                # embedded default scene → cannula.rrd
  cannula render scenes/long-cannula.toml -o long.rrd
  cannula solve scenes/snap-sweep.toml --format json > sweep.json
  cannula scenes                                # list the embedded scenes
  rerun cannula.rrd                             # replay (pip install rerun-sdk==0.36.3)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve a scene and write a Rerun recording (.rrd).
    Render {
        /// Scene file (TOML) or the name of an embedded scene; default: the embedded default.
        scene: Option<String>,
        /// Output file.
        #[arg(short, long, default_value = "cannula.rrd")]
        output: PathBuf,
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
    },
    /// List the embedded scenes.
    Scenes,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Table,
    Json,
    Csv,
}

/// A scene with where it came from (for relative marker paths and error messages).
struct Loaded {
    scene: Scene,
    origin: String,
    dir: Option<PathBuf>,
}

fn load(arg: Option<&str>) -> Result<Loaded> {
    let (text, origin, dir) = match arg {
        None => (embedded(scene::DEFAULT)?.to_string(), format!("embedded:{}", scene::DEFAULT), None),
        Some(a) if !Path::new(a).exists() && scene::EMBEDDED.iter().any(|(n, _)| *n == a) => {
            (embedded(a)?.to_string(), format!("embedded:{a}"), None)
        }
        Some(a) => {
            let text = std::fs::read_to_string(a).with_context(|| format!("{a}: cannot read scene file"))?;
            (text, a.to_string(), Path::new(a).parent().map(|p| p.to_path_buf()))
        }
    };
    let scene = scene::parse(&text).with_context(|| format!("{origin}: invalid scene"))?;
    Ok(Loaded { scene, origin, dir })
}

fn embedded(name: &str) -> Result<&'static str> {
    match scene::EMBEDDED.iter().find(|(n, _)| *n == name) {
        Some((_, t)) => Ok(t),
        None => bail!("no embedded scene {name:?} (see `cannula scenes`)"),
    }
}

fn solve(l: &Loaded) -> Result<scene::Run> {
    let markers = match &l.scene.markers {
        None => None,
        Some(m) => {
            let path = match &l.dir {
                Some(d) => d.join(&m.file),
                None => PathBuf::from(&m.file),
            };
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("{}: markers.file {}: cannot read", l.origin, path.display()))?;
            Some(markers::parse(&text, &path.display().to_string(), &m.columns, &l.scene.robot, m.rows.as_deref())?)
        }
    };
    let bar = indicatif::ProgressBar::new(0);
    if !std::io::stderr().is_terminal() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let run = scene::run(&l.scene, markers, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .with_context(|| format!("{}: solving failed", l.origin))?;
    bar.finish_and_clear();
    Ok(run)
}

fn render(l: &Loaded, output: &Path, id: Option<String>) -> Result<()> {
    let run = solve(l)?;
    let id = id.or_else(|| l.scene.recording_id.clone()).unwrap_or_else(|| format!("cannula-{}", l.scene.name));
    let file_name = output.file_name().with_context(|| format!("{}: not a file name", output.display()))?;
    let tmp = output.with_file_name(format!(".{}.tmp-{}", file_name.to_string_lossy(), std::process::id()));
    let result = (|| -> Result<()> {
        let rec = rerun::RecordingStreamBuilder::new(recording::APP_ID)
            .recording_id(id)
            .with_blueprint(recording::blueprint(&run))
            .save(&tmp)
            .with_context(|| format!("{}: cannot create recording", tmp.display()))?;
        rec.set_log_time_enabled(false);
        recording::build(&rec, &l.scene, &run).context("logging failed")?;
        rec.flush_blocking().context("flushing the recording failed")?;
        drop(rec); // writes the footer
        std::fs::rename(&tmp, output).with_context(|| format!("{}: cannot move recording into place", output.display()))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result?;
    eprintln!("wrote {} ({} steps, {} models)", output.display(), run.steps.len(), l.scene.models.len());
    Ok(())
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Render { scene, output, recording_id } => load(scene.as_deref()).and_then(|l| render(&l, &output, recording_id)),
        Command::Solve { scene, format } => load(Some(&scene)).and_then(|l| {
            let run = solve(&l)?;
            let rep = report::report(&l.scene.name, &run);
            match format {
                Format::Json => println!("{}", serde_json::to_string_pretty(&rep)?),
                Format::Csv => print!("{}", report::csv(&rep)),
                Format::Table => print!("{}", report::table(&rep)),
            }
            Ok(())
        }),
        Command::Scenes => {
            for (name, text) in scene::EMBEDDED {
                let desc = scene::parse(text).map(|s| s.description).unwrap_or_else(|e| format!("(invalid: {e})"));
                println!("{name:16} {desc}{}", if *name == scene::DEFAULT { "  [default]" } else { "" });
            }
            Ok(())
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
