//! `cannula`: command-line front end. Parses flags, reads files, calls the library, writes
//! outputs atomically, maps errors to a non-zero exit code.

use anyhow::{bail, Context, Result};
use cannula::recording;
use cannula::measurement::{fit, markers};
use cannula::report;
use cannula::scene::{self, Scene};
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
  cannula fit scenes/dupont-em.toml --params nu,stiffness:tube3,kappa:tube3,offset:tube2,offset:tube3,lag:tube2,lag:tube3 --register -o calibrated.toml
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
        /// With --format json: include the backbone of each selected equilibrium (s, position,
        /// φ, ψ_i, ψ_i').
        #[arg(long)]
        shape: bool,
    },
    /// Calibrate robot and input parameters on the scene's measured markers (Levenberg–Marquardt):
    /// fit on a training subset, report a disjoint test subset, write the calibrated scene.
    Fit {
        /// Scene file with a [markers] section.
        scene: String,
        /// Comma-separated parameters: nu, kappa:<tube>, stiffness:<tube>, offset:<tube>, lag:<tube>, beta_lag:<tube>.
        #[arg(long, value_delimiter = ',', required = true)]
        params: Vec<String>,
        /// Fit a rigid registration inside the loop (test errors use the training registration).
        #[arg(long)]
        register: bool,
        /// Calibrated scene to write.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Output format of the report.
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
    match scene::embedded(name) {
        Some(t) => Ok(t),
        None => bail!("no embedded scene {name:?} (embedded: {})", scene::embedded::names()),
    }
}

fn read_markers(l: &Loaded) -> Result<Option<Vec<markers::Marker>>> {
    let Some(m) = &l.scene.markers else { return Ok(None) };
    let path = match &l.dir {
        Some(d) => d.join(&m.file),
        None => PathBuf::from(&m.file),
    };
    let text = std::fs::read_to_string(&path).with_context(|| format!("{}: markers.file {}: cannot read", l.origin, path.display()))?;
    Ok(Some(markers::parse(&text, &path.display().to_string(), &m.columns, &l.scene.robot, m.rows.as_deref())?))
}

fn fit(l: &Loaded, params: &[String], register: bool, output: Option<&Path>, format: Format) -> Result<()> {
    let markers = read_markers(l)?.with_context(|| format!("{}: the scene has no [markers] section", l.origin))?;
    let params = params.iter().map(|p| fit::Param::parse(p.trim(), &l.scene.robot)).collect::<Result<Vec<_>, _>>()?;
    let (train, test) = fit::default_split(markers.len());
    let spec = fit::FitSpec { params, train, test, register, max_step: l.scene.options.max_step };
    let input = l.scene.markers.as_ref().map(|m| m.input.clone()).unwrap();
    let out = fit::fit(&l.scene.robot, &input, &markers, &spec).with_context(|| format!("{}: fit failed", l.origin))?;
    let text = fit_report(&out, &spec);
    match format {
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "parameters": out.names, "nominal": out.nominal, "fitted": out.fitted, "std_error": out.std_error,
                "train_rows": spec.train.len(), "test_rows": spec.test.len(), "register": register,
                "before": out.before, "after": out.after, "termination": out.termination, "evaluations": out.evaluations,
                "input_model": out.input,
            }))?
        ),
        _ => print!("{text}"),
    }
    if let Some(path) = output {
        let original = std::fs::read_to_string(&l.origin).with_context(|| format!("{}: cannot re-read", l.origin))?;
        // The marker path is made absolute: the calibrated scene may live elsewhere.
        let markers_path = l.scene.markers.as_ref().map(|m| l.dir.clone().unwrap_or_default().join(&m.file));
        let markers_path = markers_path.and_then(|p| p.canonicalize().ok()).map(|p| p.display().to_string());
        let toml = scene::write::calibrated_toml(&original, &out.robot, &out.input, markers_path.as_deref(), &text)?;
        let tmp = path.with_extension("toml.tmp");
        std::fs::write(&tmp, toml).with_context(|| format!("{}: cannot write", tmp.display()))?;
        std::fs::rename(&tmp, path).with_context(|| format!("{}: cannot write", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

fn fit_report(out: &fit::FitOutcome, spec: &fit::FitSpec) -> String {
    let mut s = format!(
        "cannula fit: {} training rows, {} test rows, registration inside the loop: {}\n",
        spec.train.len(),
        spec.test.len(),
        spec.register
    );
    for k in 0..out.names.len() {
        s.push_str(&format!("  {:28} {:>14.6e} → {:>14.6e} ± {:.2e}\n", out.names[k], out.nominal[k], out.fitted[k], out.std_error[k]));
    }
    for (label, e) in [("before", &out.before), ("after", &out.after)] {
        s.push_str(&format!(
            "{label}: train raw {:.2} mm, registered {:.2} mm | test raw {:.2}/{:.2}/{:.2} mm, test with training registration {:.2}/{:.2}/{:.2} mm ({:.2} % L mean)\n",
            e.train_raw.tip_mm.mean,
            e.train_registered.tip_mm.mean,
            e.test_raw.tip_mm.mean,
            e.test_raw.tip_mm.median,
            e.test_raw.tip_mm.max,
            e.test_registered.tip_mm.mean,
            e.test_registered.tip_mm.median,
            e.test_registered.tip_mm.max,
            e.test_registered.tip_percent_length.mean
        ));
    }
    s.push_str(&format!("LM: {}, {} residual evaluations\n", out.termination, out.evaluations));
    s
}

fn solve(l: &Loaded) -> Result<scene::Run> {
    let markers = read_markers(l)?;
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
    warn_about(&run);
    Ok(run)
}

/// Says on stderr when a selected equilibrium is unconverged or unstable (the numbers are still
/// written: the caller decides).
fn warn_about(run: &scene::Run) {
    let mut bad: Vec<String> = Vec::new();
    for st in &run.steps {
        for sol in &st.models {
            let e = sol.selected();
            if !e.convergence.converged || !e.stability.stable {
                bad.push(format!(
                    "step {} {}: converged {}, residual {:.1e}, stable {}",
                    st.index,
                    sol.model.name(),
                    e.convergence.converged,
                    e.convergence.residual,
                    e.stability.stable
                ));
            }
        }
    }
    if !bad.is_empty() {
        eprintln!("warning: {} selected equilibria are unconverged or unstable; first: {}", bad.len(), bad[0]);
    }
}

fn render(l: &Loaded, output: &Path, id: Option<String>) -> Result<()> {
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            bail!("{}: output directory {} does not exist", output.display(), dir.display());
        }
    }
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
        Command::Solve { scene, format, shape } => load(Some(&scene)).and_then(|l| {
            let run = solve(&l)?;
            let mut rep = report::report(&l.scene, &run);
            if shape {
                report::attach_shapes(&mut rep, &run);
            }
            match format {
                Format::Json => println!("{}", serde_json::to_string_pretty(&rep)?),
                Format::Csv => print!("{}", report::csv(&rep)),
                Format::Table => print!("{}", report::table(&rep)),
            }
            Ok(())
        }),
        Command::Fit { scene, params, register, output, format } => {
            load(Some(&scene)).and_then(|l| fit(&l, &params, register, output.as_deref(), format))
        }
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
