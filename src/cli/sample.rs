//! `cannula sample`: a study of a scene over many configurations, one shard at a time, written as
//! Parquet (and optionally a recording of the reachable tips). Parses the study flags, streams
//! blocks of rows from the study (`crate::study`) into the Parquet writer, writes atomically.

use super::files::Output;
use super::loaded::Loaded;
use crate::recording::study::{self as rec_study, Cloud};
use crate::report::parquet::StudyWriter;
use crate::scene::Scene;
use crate::study::{min_accuracy, DesignAxis, DesignParam, Sampling, Study};
use anyhow::{bail, Context, Result};
use cannula_core::batch::{BatchSolver, Continuity};
use std::path::PathBuf;
use std::time::Instant;

/// Rows evaluated and written per block (bounds memory, whatever the shard's size).
pub const BLOCK_ROWS: u64 = 1 << 16;

/// Largest study (rows over all shards): 10¹⁰.
pub const MAX_ROWS: u64 = 10_000_000_000;

/// The flags of `cannula sample`.
#[derive(clap::Args)]
pub struct SampleArgs {
    /// Scene file (TOML) or the name of an embedded scene (its robot, and its first
    /// configuration as the base of the β ranges).
    pub scene: String,
    /// Random rows (default 10000), drawn from the seeded stream.
    #[arg(long, conflicts_with = "grid")]
    pub count: Option<u64>,
    /// A full grid with this many points per axis instead of random rows.
    #[arg(long)]
    pub grid: Option<usize>,
    /// Seed of the random stream.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// This process's shard `k/n` (0-based k): the study's rows split on chunk boundaries.
    #[arg(long, default_value = "0/1")]
    pub shard: String,
    /// Range of every α_i \[deg\], `lo..hi`.
    #[arg(long, default_value = "-180..180", allow_hyphen_values = true)]
    pub alpha_deg: String,
    /// Half-width of every β_i's range around the scene's β_i \[mm\] (0: β fixed).
    #[arg(long, default_value_t = 0.0)]
    pub beta_span_mm: f64,
    /// A design axis: `kappa_per_m:<tube>=lo..hi` or `curved_length_mm:<tube>=lo..hi`
    /// (repeatable; the first two span the design plane of the recording).
    #[arg(long)]
    pub design: Vec<String>,
    /// Count every equilibrium of each row (full search: about 1 ms per row and more).
    #[arg(long)]
    pub equilibria: bool,
    /// Check per row whether a full turn of the innermost tube snaps (72 steps: slow).
    #[arg(long)]
    pub snap_check: bool,
    /// Tip accuracy the solver's step is chosen for \[m\].
    #[arg(long, default_value_t = 1e-9)]
    pub accuracy_m: f64,
    /// Parquet file (default `<scene>-<k>-of-<n>.parquet`).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Also write a recording of this shard's tips (and design plane) to this .rrd file.
    #[arg(long)]
    pub recording: Option<PathBuf>,
}

fn range(text: &str, flag: &str, unit: &str) -> Result<(f64, f64)> {
    let (a, b) = text.split_once("..").with_context(|| format!("{flag} = {text:?}: expected lo..hi [{unit}]"))?;
    let parse = |v: &str| v.trim().parse::<f64>().ok().filter(|x| x.is_finite());
    match (parse(a), parse(b)) {
        (Some(lo), Some(hi)) if lo < hi => Ok((lo, hi)),
        _ => bail!("{flag} = {text:?}: expected lo..hi with finite lo < hi [{unit}]"),
    }
}

fn design_axis(scene: &Scene, text: &str) -> Result<DesignAxis> {
    let flag = "--design";
    let (key, span) =
        text.split_once('=').with_context(|| format!("{flag} {text:?}: expected <parameter>:<tube>=lo..hi"))?;
    let (param, tube) = key.split_once(':').with_context(|| format!("{flag} {text:?}: expected <parameter>:<tube>"))?;
    let names: Vec<&str> = scene.robot.tubes().iter().map(|t| t.name.as_str()).collect();
    let i = names
        .iter()
        .position(|n| *n == tube)
        .with_context(|| format!("{flag} {text:?}: no tube {tube:?} (tubes: {})", names.join(", ")))?;
    let (unit, scale, p) = match param {
        "kappa_per_m" if scene.robot.tubes()[i].curve != cannula_core::Curve::Arc => {
            bail!("{flag} {text:?}: tube {tube:?} has a curvature_table, not one curvature to vary")
        }
        "kappa_per_m" => ("1/m", 1.0, DesignParam::Precurvature(i)),
        "curved_length_mm" => ("mm", 1e-3, DesignParam::CurvedLength(i)),
        _ => bail!("{flag} {text:?}: unknown parameter {param:?} (kappa_per_m, curved_length_mm)"),
    };
    let (lo, hi) = range(span, &format!("{flag} {key}"), unit)?;
    if lo < 0.0 || (param == "curved_length_mm" && lo <= 0.0) {
        bail!("{flag} {text:?}: the range must be positive [{unit}]");
    }
    Ok(DesignAxis { param: p, column: format!("{param}_{tube}"), lo: lo * scale, hi: hi * scale })
}

fn shard(text: &str) -> Result<(u64, u64)> {
    let bad = || format!("--shard {text:?}: expected k/n with 0 ≤ k < n");
    let (k, n) = text.split_once('/').with_context(bad)?;
    let (k, n): (u64, u64) = (k.trim().parse().with_context(bad)?, n.trim().parse().with_context(bad)?);
    if n == 0 || k >= n {
        bail!(bad());
    }
    Ok((k, n))
}

/// Runs `cannula sample` on a loaded scene. Everything that can be checked without solving —
/// flags, the study's size, both outputs — is checked before the first solve.
pub fn run(l: &Loaded, a: &SampleArgs) -> Result<()> {
    let (scene, origin) = (&l.scene, l.origin.as_str());
    if scene.loads.is_some() && (a.equilibria || a.snap_check) {
        let flag = if a.equilibria { "--equilibria" } else { "--snap-check" };
        bail!("{flag}: counts and snap checks are of the unloaded model, and {origin} has [loads]");
    }
    let (k, n) = shard(&a.shard)?;
    let target = a.output.clone().unwrap_or_else(|| PathBuf::from(format!("{}-{k}-of-{n}.parquet", scene.name)));
    l.check_outputs(&[("--output", Some(&target)), ("--recording", a.recording.as_deref())])?;
    let out = Output::new(&target)?;
    let recording = a.recording.as_deref().map(Output::new).transpose()?;
    let (lo, hi) = range(&a.alpha_deg, "--alpha-deg", "deg")?;
    if !(a.beta_span_mm.is_finite() && a.beta_span_mm >= 0.0) {
        bail!("--beta-span-mm = {}: must be finite and ≥ 0 [mm]", a.beta_span_mm);
    }
    let finest = min_accuracy(&scene.robot);
    if !(a.accuracy_m.is_finite() && a.accuracy_m >= finest) {
        bail!(
            "--accuracy-m = {:e}: must be a finite number ≥ {finest:.1e} [m] for this robot (finer is below what \
             the integrator's rounding error lets it reach)",
            a.accuracy_m
        );
    }
    let sampling = match (a.grid, a.count) {
        (Some(0), _) => bail!("--grid = 0: need at least one point per axis"),
        (None, Some(0)) => bail!("--count = 0: need at least one row"),
        (Some(p), _) => Sampling::Grid { per_axis: p },
        (None, c) => Sampling::Random { count: c.unwrap_or(10_000) },
    };
    let design = a.design.iter().map(|d| design_axis(scene, d)).collect::<Result<Vec<_>>>()?;
    for (j, d) in design.iter().enumerate() {
        if let Some(first) = design[..j].iter().position(|e| e.param == d.param) {
            bail!(
                "--design {:?}: the axis {} is already given by --design {:?}; each design parameter is one axis",
                a.design[j],
                d.column,
                a.design[first]
            );
        }
    }
    // The scene's bound on how far a curve may bend holds over the design ranges too.
    for (i, t) in scene.robot.tubes().iter().enumerate() {
        let widest = |pick: &dyn Fn(&DesignParam) -> bool, own: f64| {
            design.iter().filter(|d| pick(&d.param)).map(|d| d.hi.abs().max(d.lo.abs())).fold(own.abs(), f64::max)
        };
        let kappa = widest(&|p| *p == DesignParam::Precurvature(i), t.precurvature);
        let length = widest(&|p| *p == DesignParam::CurvedLength(i), t.curved_length);
        let turns = kappa * length / std::f64::consts::TAU;
        if turns > scene.limits.max_bending_turns {
            bail!(
                "--design: tube {} would bend through {turns:.3e} turns, more than limits.max_bending_turns = {} of {origin}",
                t.name,
                scene.limits.max_bending_turns
            );
        }
    }
    let base = scene.actuation.configurations().into_iter().next().context("the scene has no configuration")?;
    let mut study = Study {
        sampling,
        seed: a.seed,
        alpha: (lo.to_radians(), hi.to_radians()),
        beta_span: a.beta_span_mm * 1e-3,
        design,
        equilibria: a.equilibria,
        snap_check: a.snap_check,
        batch: BatchSolver::default(),
        loads: scene.loads.clone(),
    };
    let robot = &scene.robot;
    let total = study.count(robot);
    if total > MAX_ROWS {
        let rows = match sampling {
            Sampling::Grid { per_axis } => format!("{per_axis}^{} rows", study.axes(robot)),
            Sampling::Random { count } => format!("{count} rows"),
        };
        bail!("the study has {rows}, more than the limit of 10^10; lower --count or --grid");
    }
    let rows = study.shard(robot, k, n);
    if recording.is_some() && rows.end - rows.start > rec_study::MAX_TIPS {
        bail!(
            "--recording: this shard has {} rows; a recording of the tip cloud holds at most {} (split the study \
             with --shard, or leave out --recording)",
            rows.end - rows.start,
            rec_study::MAX_TIPS
        );
    }
    // The step for the accuracy, chosen on rows spread over the whole study (the same in every
    // shard).
    let solver = study
        .solver_for(robot, &base, a.accuracy_m)?
        .with_context(|| format!("--accuracy-m {}: not reached with steps ≥ 10 µm [m]", a.accuracy_m))?;
    study.batch = BatchSolver { solver, search: crate::study::ROW_SEARCH, ..BatchSolver::default() };
    let file = std::fs::File::create(out.tmp()).map_err(|e| out.explain(e))?;
    let mut meta = vec![
        ("cannula.scene".to_string(), scene.name.clone()),
        ("cannula.sampling".to_string(), format!("{:?}", study.sampling)),
        ("cannula.seed".to_string(), study.seed.to_string()),
        ("cannula.rows".to_string(), total.to_string()),
        ("cannula.shard".to_string(), format!("{k}/{n} rows {}..{}", rows.start, rows.end)),
        ("cannula.step_m".to_string(), format!("{:e}", study.batch.solver.max_step)),
        ("cannula.integrator".to_string(), study.batch.solver.integrator.name().to_string()),
        ("cannula.accuracy_m".to_string(), format!("{:e}", a.accuracy_m)),
    ];
    if let Some(l) = &study.loads {
        let v = |x: &nalgebra::Vector3<f64>| format!("[{:e}, {:e}, {:e}]", x.x, x.y, x.z);
        meta.push(("cannula.tip_force_n".to_string(), v(&l.tip_force)));
        meta.push(("cannula.tip_moment_nm".to_string(), v(&l.tip_moment)));
        let per_tube: Vec<String> = l.distributed.iter().map(v).collect();
        meta.push(("cannula.distributed_n_per_m".to_string(), format!("[{}]", per_tube.join(", "))));
    }
    let mut writer = StudyWriter::new(std::io::BufWriter::new(file), robot, &study, meta)?;
    let bar = super::progress::bar("sampling {bar:30} {pos}/{len} rows, {per_sec}, {eta} left", rows.end - rows.start);
    let started = Instant::now();
    let lines = super::progress::Lines::new("sample");
    let shard_rows = rows.end - rows.start;
    let done = std::sync::atomic::AtomicU64::new(0);
    let mut cloud = Cloud::default();
    let (mut unstable, mut lost, mut unconverged) = (0u64, 0u64, 0u64);
    let write_err = |e: parquet::errors::ParquetError| anyhow::anyhow!("{}: cannot write: {e}", target.display());
    study.for_each_block(
        (robot, &base),
        rows.clone(),
        BLOCK_ROWS,
        &|d| {
            bar.inc(d);
            let now = done.fetch_add(d, std::sync::atomic::Ordering::Relaxed) + d;
            lines.tick(now, shard_rows, "rows", "");
        },
        |block| -> Result<()> {
            for e in block {
                let s = &e.row.solution;
                unstable += u64::from(!s.stability.stable);
                unconverged += u64::from(!s.convergence.converged);
                lost += u64::from(e.row.continuity == Continuity::Lost);
            }
            writer.write(block).map_err(write_err)?;
            if recording.is_some() {
                cloud.extend(block);
            }
            Ok(())
        },
    )?;
    bar.finish_and_clear();
    use std::io::Write;
    let mut buf = writer.finish().map_err(write_err)?;
    buf.flush().map_err(|e| out.explain(e))?;
    drop(buf);
    let secs = started.elapsed().as_secs_f64();
    let count = rows.end - rows.start;
    out.commit()?;
    eprintln!(
        "wrote {} ({count} of {total} rows, shard {k}/{n}) in {secs:.1} s ({:.0} rows/s, step {:.2} mm for {:e} m); \
         {unconverged} unconverged, {unstable} unstable, {lost} without a stable equilibrium",
        target.display(),
        count as f64 / secs.max(1e-9),
        study.batch.solver.max_step * 1e3,
        a.accuracy_m
    );
    if let Some(out) = recording {
        write_recording(scene, &study, &cloud, out, (k, n))?;
    }
    Ok(())
}

fn write_recording(scene: &Scene, study: &Study, cloud: &Cloud, out: Output, (k, n): (u64, u64)) -> Result<()> {
    let rec = rerun::RecordingStreamBuilder::new(crate::recording::APP_ID)
        .recording_id(format!("cannula-study-{}-{k}-of-{n}", scene.name))
        .batcher_config(crate::recording::batcher_config())
        .save(out.tmp())
        .map_err(|_| out.diagnose())?;
    rec.set_log_time_enabled(false);
    let axes: Vec<String> = study.design.iter().map(|d| d.column.clone()).collect();
    let title = format!("study of {} (shard {k}/{n})", scene.name);
    rec_study::log(&rec, &title, cloud, &axes).context("logging failed")?;
    rec.flush_blocking().map_err(|_| out.diagnose())?;
    drop(rec);
    let shown = out.target().display().to_string();
    out.commit()?;
    eprintln!("wrote {shown}");
    Ok(())
}
