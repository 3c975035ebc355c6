//! `cannula diff OLD NEW`: two recordings (.rrd) or `solve --format json` reports, or two
//! directories of them matched by file name; prints what changed (`crate::diff`) and exits 0
//! when the runs agree within the thresholds, 1 when they differ, 2 when they cannot be read.

use super::files::read_text;
use crate::diff::{self, render, Digest, Thresholds};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// The flags of `cannula diff`.
#[derive(clap::Args)]
pub struct DiffArgs {
    /// The old run: an .rrd, a .json report, or a directory of them.
    pub old: PathBuf,
    /// The new run (the same kind as OLD).
    pub new: PathBuf,
    /// Largest tip displacement that counts as the same \[mm\].
    #[arg(long, default_value_t = 1e-6)]
    pub tip_mm: f64,
    /// Largest snap displacement that counts as the same, in the sweep's unit (deg, mm, scale).
    #[arg(long, default_value_t = 1e-6)]
    pub snap: f64,
    /// Largest change of a marker tip error that counts as the same \[mm\].
    #[arg(long, default_value_t = 1e-6)]
    pub marker_mm: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = DiffFormat::Table)]
    pub format: DiffFormat,
    /// Also write the markdown to this file (e.g. a CI job summary).
    #[arg(long)]
    pub markdown: Option<PathBuf>,
}

/// Output formats of `cannula diff`.
#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
pub enum DiffFormat {
    /// Plain text.
    Table,
    /// Markdown.
    Markdown,
    /// JSON.
    Json,
}

/// Reads one run's digest by its extension.
fn digest(path: &Path, max_mib: u64) -> Result<Digest, String> {
    let shown = path.display();
    match path.extension().and_then(|e| e.to_str()) {
        Some("rrd") => {
            let f = std::fs::File::open(path).map_err(|e| format!("{shown}: cannot read: {e}"))?;
            diff::recording::digest(std::io::BufReader::new(f)).map_err(|e| format!("{shown}: {e}"))
        }
        Some("json") => {
            let text = read_text(path, "report", max_mib).map_err(|e| format!("{e:#}"))?;
            diff::report::digest(&text).map_err(|e| format!("{shown}: {e}"))
        }
        _ => Err(format!("{shown}: neither a recording (.rrd) nor a report (.json)")),
    }
}

/// The .rrd and .json files of a directory, by file name.
fn runs(dir: &Path) -> Result<Vec<String>> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot read the directory", dir.display()))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".rrd") || n.ends_with(".json"))
        .collect();
    names.sort();
    Ok(names)
}

/// Runs `cannula diff`; `Ok(true)` when the runs differ.
pub fn run(a: &DiffArgs, max_mib: u64) -> Result<bool> {
    for (flag, v) in [("--tip-mm", a.tip_mm), ("--snap", a.snap), ("--marker-mm", a.marker_mm)] {
        if !(v.is_finite() && v >= 0.0) {
            bail!("{flag} {v}: must be a finite number ≥ 0");
        }
    }
    let th = Thresholds { tip: a.tip_mm * 1e-3, snap: a.snap, marker_mm: a.marker_mm };
    let pair = |o: &Path, n: &Path| -> Result<diff::SceneChange, String> {
        let (d0, d1) = (digest(o, max_mib)?, digest(n, max_mib)?);
        let mut c = diff::compare(&d0, &d1, &th);
        if d0.source != d1.source {
            c.notes.push(format!(
                "old is a {}, new a {}: tips compared at the recording's f32 precision",
                d0.source, d1.source
            ));
        }
        Ok(c)
    };
    let entries: Vec<render::Entry> = match (a.old.is_dir(), a.new.is_dir()) {
        (true, true) => {
            let (old, new) = (runs(&a.old)?, runs(&a.new)?);
            let mut all: Vec<&String> = old.iter().chain(new.iter()).collect();
            all.sort();
            all.dedup();
            all.into_iter()
                .map(|name| {
                    let r = match (old.contains(name), new.contains(name)) {
                        (true, true) => pair(&a.old.join(name), &a.new.join(name)),
                        (true, false) => Err(format!("only in {} (missing from {})", a.old.display(), a.new.display())),
                        _ => Err(format!("only in {} (missing from {})", a.new.display(), a.old.display())),
                    };
                    (name.clone(), r)
                })
                .collect()
        }
        (false, false) => {
            let r = pair(&a.old, &a.new);
            if let Err(e) = &r {
                bail!("{e}");
            }
            let name = a.new.file_name().map_or("run".into(), |n| n.to_string_lossy().into_owned());
            vec![(name, r)]
        }
        _ => bail!("{} and {}: compare two files or two directories", a.old.display(), a.new.display()),
    };
    let out = match a.format {
        DiffFormat::Table => render::table(&entries),
        DiffFormat::Markdown => render::markdown(&entries),
        DiffFormat::Json => serde_json::to_string_pretty(&render::json(&entries))? + "\n",
    };
    super::stdout::emit(&out)?;
    if let Some(path) = &a.markdown {
        super::files::Output::new(path)?.write_all(&render::markdown(&entries))?;
    }
    Ok(entries.iter().any(|(_, r)| !matches!(r, Ok(c) if !c.differs)))
}
