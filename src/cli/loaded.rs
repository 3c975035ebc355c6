//! A scene as the command line got it: read from a file (or taken from the embedded scenes), with
//! where it came from, the files it names, and the check that no output replaces one of them.

use super::files::{distinct, read_text, Named};
use crate::measurement::{markers, rows};
use crate::scene::{self, Scene};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// A scene with where it came from (for relative marker paths and error messages).
pub struct Loaded {
    /// The validated scene.
    pub scene: Scene,
    /// Where it came from: its path, `embedded:<name>` or `<string>`.
    pub origin: String,
    /// The directory files it names are relative to.
    pub dir: Option<PathBuf>,
    /// The file's text (None for embedded scenes).
    pub text: Option<String>,
    /// Largest file read [MiB].
    pub max_file_mib: u64,
    /// Files the scene names that were read with it (curvature tables, `targets.file`).
    pub table_files: Vec<PathBuf>,
}

/// A scene argument: an existing path, else the name of an embedded scene.
pub fn load(arg: Option<&str>, max_file_mib: u64) -> Result<Loaded> {
    let embedded = |name: &str| -> Result<Loaded> {
        let text = scene::embedded(name).with_context(|| {
            format!(
                "{name}: no such scene file, and no embedded scene of that name (embedded: {})",
                scene::embedded::names()
            )
        })?;
        let origin = format!("embedded:{name}");
        let scene = scene::parse(text).with_context(|| format!("{origin}: invalid scene"))?;
        Ok(Loaded { scene, origin, dir: None, text: None, max_file_mib, table_files: Vec::new() })
    };
    match arg {
        None => embedded(scene::DEFAULT),
        Some(a) if !Path::new(a).exists() => embedded(a),
        Some(a) => {
            let text = read_text(Path::new(a), "scene file", max_file_mib)?;
            let dir = Path::new(a).parent().map(Path::to_path_buf);
            from_text(text, a.to_string(), dir, max_file_mib)
        }
    }
}

/// A scene from its TOML text read from `origin` (a path, or a name for text from elsewhere),
/// with the files it names (curvature tables) read relative to `dir` under the same size limit.
pub fn from_text(text: String, origin: String, dir: Option<PathBuf>, max_file_mib: u64) -> Result<Loaded> {
    let read_files = std::cell::RefCell::new(Vec::new());
    let reader = |name: &str| -> Result<String, String> {
        let path = dir.as_deref().map_or_else(|| PathBuf::from(name), |d| d.join(name));
        read_files.borrow_mut().push(path.clone());
        read_text(&path, "file named in the scene", max_file_mib).map_err(|e| format!("{e:#}"))
    };
    let scene = scene::parse_with(&text, &reader).with_context(|| format!("{origin}: invalid scene"))?;
    Ok(Loaded { scene, origin, dir, text: Some(text), max_file_mib, table_files: read_files.into_inner() })
}

impl Loaded {
    /// The marker file the scene names (relative to the scene file's directory).
    pub fn marker_path(&self) -> Option<PathBuf> {
        let m = self.scene.markers.as_ref()?;
        Some(match &self.dir {
            Some(d) => d.join(&m.file),
            None => PathBuf::from(&m.file),
        })
    }

    /// Refuses, before any work, outputs (`--flag`, path) that are the scene file, a file it
    /// names, or each other.
    pub fn check_outputs(&self, outputs: &[(&str, Option<&Path>)]) -> Result<()> {
        let scene = self.text.as_ref().map(|_| PathBuf::from(&self.origin));
        let markers = self.marker_path();
        let mut inputs = Vec::new();
        if let Some(p) = &scene {
            inputs.push(Named { what: "the scene file", path: p });
        }
        if let Some(p) = &markers {
            inputs.push(Named { what: "the marker file (markers.file)", path: p });
        }
        for p in &self.table_files {
            inputs.push(Named { what: "a file the scene names (a curvature table or targets.file)", path: p });
        }
        let outputs: Vec<Named> = outputs.iter().filter_map(|(what, p)| p.map(|path| Named { what, path })).collect();
        distinct(&inputs, &outputs)
    }
}

/// The scene's measured markers (`markers.file`), in the robot's frame; None without markers.
pub fn read_markers(l: &Loaded) -> Result<Option<Vec<markers::Marker>>> {
    let (Some(m), Some(path)) = (&l.scene.markers, l.marker_path()) else { return Ok(None) };
    let text = read_text(&path, "marker file (markers.file)", l.max_file_mib).with_context(|| l.origin.clone())?;
    let rows = markers::parse(
        &text,
        &path.display().to_string(),
        &m.columns,
        &l.scene.robot,
        m.rows.as_deref(),
        l.scene.limits.max_configurations,
    )
    .with_context(|| l.origin.clone())?;
    let selections = [
        ("markers.registration_rows", m.registration_rows.as_ref()),
        ("markers.train_rows", m.train_rows.as_ref()),
        ("markers.test_rows", m.test_rows.as_ref()),
    ];
    // From here on the markers are in the robot's frame.
    let rows = rows::in_model_frame(rows, &selections, m.registration.as_ref()).with_context(|| l.origin.clone())?;
    Ok(Some(rows))
}
