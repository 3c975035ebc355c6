//! Helpers shared by the integration tests that run the release binary (each test crate uses
//! some of them).
#![allow(dead_code)]

pub mod rrd;

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Peak resident memory [kB] of a run of the binary (VmHWM read from /proc while it runs; its
/// last value before exit), with the status.
pub fn peak_kb<S: AsRef<OsStr>>(args: &[S]) -> (u64, ExitStatus) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    let start = Instant::now();
    loop {
        if let Ok(text) = std::fs::read_to_string(&status_file) {
            if let Some(v) = text.lines().find_map(|l| l.strip_prefix("VmHWM:")) {
                peak = peak.max(v.trim().trim_end_matches("kB").trim().parse().unwrap_or(0));
            }
        }
        if let Some(status) = child.try_wait().unwrap() {
            return (peak, status);
        }
        assert!(start.elapsed() < Duration::from_secs(300), "a run took too long");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The text of the shipped scene `scenes/<name>.toml`.
pub fn scene_text(name: &str) -> String {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap()
}

/// The full-overlap robot with bending-only alone over a list of `n` configurations (a long,
/// cheap run), or None where /proc cannot tell memory (the memory tests then skip).
pub fn long_list_scene(n: usize) -> Option<String> {
    if !std::path::Path::new("/proc/self/status").exists() {
        eprintln!("skipped: no /proc to read peak memory from");
        return None;
    }
    let text = scene_text("full-overlap");
    let head = text[..text.find("configurations").unwrap()]
        .replace(r#"run = ["bending_only", "transmission_torsion", "bending_torsion"]"#, r#"run = ["bending_only"]"#);
    let list: Vec<String> = (0..n).map(|k| format!("{{ alpha_deg = [0.0, {}] }}", k % 360)).collect();
    Some(format!("{head}configurations = [{}]\n", list.join(", ")))
}

/// The release binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cannula"))
}

/// A fresh, empty scratch directory for this test process (named after the test crate, the
/// process and `name`), removed when the test ends, kept when it fails (to look at).
pub fn scratch(name: &str) -> Scratch {
    let d = std::env::temp_dir().join(format!("cannula-{}-{}-{name}", env!("CARGO_CRATE_NAME"), std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Scratch(d)
}

/// A scratch directory (see [`scratch`]); derefs to its path.
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = PathBuf;
    fn deref(&self) -> &PathBuf {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// A path inside the repository.
pub fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A shipped scene file parsed as the CLI does, files it names (curvature tables) read beside it.
pub fn parse_scene_file(path: &std::path::Path) -> cannula::scene::Scene {
    let text = std::fs::read_to_string(path).unwrap();
    let dir = path.parent().unwrap().to_path_buf();
    cannula::scene::parse_with(&text, &|name| std::fs::read_to_string(dir.join(name)).map_err(|e| e.to_string()))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
