//! Hostile and clumsy input against the release binary: every case must end within seconds with
//! exit status 1 (2 for usage errors), a message that names the file, the key and the value, no
//! panic, no file left behind and an existing output intact.

mod common;

use common::{repo, scratch};

use common::scene_text;

use common::peak_kb;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs the binary with a wall-clock limit (its output is drained while it runs).
fn run(args: &[&str], limit: Duration) -> Output {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            let _ = r.read_to_end(&mut v);
            v
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("{args:?} ran longer than {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output { status, stdout: out.join().unwrap(), stderr: err.join().unwrap() }
}

/// The case must fail with status 1 and a message containing every `needle`; nothing is left in
/// `dir` but `keep`.
fn refused(args: &[&str], needles: &[&str], dir: &Path, keep: &[&str]) {
    let out = run(args, Duration::from_secs(20));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: status {:?}, stderr {err}", out.status);
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: message lacks {n:?}: {err}");
    }
    let left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !keep.contains(&n.as_str()))
        .collect();
    assert!(left.is_empty(), "{args:?} left {left:?}");
}

/// Writes `text` as `name` in `dir` and returns its path as a string.
fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn absurd_numbers_are_refused_before_any_work() {
    let dir = scratch("numbers");
    let base = scene_text("full-overlap");
    let out = dir.join("out.rrd").display().to_string();
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            base.replace("max_step_mm = 0.25", "max_step_mm = 1e-9"),
            vec!["models.max_step_mm", "1e-9 mm", "max_nodes_per_shape"],
        ),
        (
            base.replace("curvature_per_mm = 0.0099", "curvature_per_mm = 1e30"),
            vec!["tubes[0] (outer).curvature_per_mm", "1e30 1/mm", "max_bending_turns"],
        ),
        (
            base.replace("inner_diameter_mm = 2.01", "inner_diameter_mm = 2.5"),
            vec!["tubes[0] (outer).inner_diameter_mm", "= 2.5 mm"],
        ),
        (
            base.replace("youngs_modulus_gpa = 58.0", "youngs_modulus_gpa = 1e308"),
            vec!["youngs_modulus_gpa", "not a finite number"],
        ),
    ];
    for (k, (text, needles)) in cases.iter().enumerate() {
        let s = write(&dir, &format!("s{k}.toml"), text);
        refused(&["render", &s, "-o", &out], needles, &dir, &[&format!("s{k}.toml")]);
        std::fs::remove_file(&s).unwrap();
    }
}

#[test]
fn unbounded_lists_and_sweeps_are_refused() {
    let dir = scratch("sweeps");
    let sweep = scene_text("snap-sweep");
    let out = dir.join("out.rrd").display().to_string();
    let step = |v: &str| sweep.replace("step = 2.0", &format!("step = {v}"));
    assert_ne!(step("1e-9"), sweep, "the snap-sweep scene has `step = 2.0`");
    for v in ["1e-9", "1e-300"] {
        let s = write(&dir, "s.toml", &step(v));
        refused(&["render", &s, "-o", &out], &["actuation.sweep.step", "max_configurations"], &dir, &["s.toml"]);
    }
    let s = write(&dir, "s.toml", &sweep.replace("to = 360.0", "to = 1e300"));
    refused(&["solve", &s], &["actuation.sweep.step", "max_configurations"], &dir, &["s.toml"]);
    // 10^5 configurations in a list.
    let list: Vec<String> = (0..100_000).map(|k| format!("{{ alpha_deg = [0.0, {}] }}", k % 360)).collect();
    let text = scene_text("full-overlap");
    let head = &text[..text.find("configurations").unwrap()];
    let s = write(&dir, "s.toml", &format!("{head}configurations = [{}]\n", list.join(", ")));
    refused(&["solve", &s], &["actuation.configurations", "100000 entries", "max_configurations"], &dir, &["s.toml"]);
    // The limit can be raised: 12,000 bending-only configurations pass with [limits].
    let fast = head
        .replace(r#"run = ["bending_only", "transmission_torsion", "bending_torsion"]"#, r#"run = ["bending_only"]"#);
    assert_ne!(fast, head);
    let list: Vec<String> = (0..12_000).map(|k| format!("{{ alpha_deg = [0.0, {}] }}", k % 360)).collect();
    let body = format!("{fast}configurations = [{}]\n", list.join(", "));
    let s = write(&dir, "s.toml", &body);
    refused(&["solve", &s], &["12000 entries", "max_configurations = 10000"], &dir, &["s.toml"]);
    let ok = write(&dir, "ok.toml", &format!("{body}\n[limits]\nmax_configurations = 20000\n"));
    let out = run(&["solve", &ok, "--format", "csv"], Duration::from_secs(120));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 12_001, "header + one row per configuration");
}

#[test]
fn only_regular_files_are_read() {
    let dir = scratch("files");
    refused(&["solve", "/dev/zero"], &["/dev/zero", "not a regular file"], &dir, &[]);
    let fifo = dir.join("fifo.toml");
    let made = Command::new("mkfifo").arg(&fifo).status().map(|s| s.success()).unwrap_or(false);
    if made {
        refused(&["solve", &fifo.display().to_string()], &["not a regular file"], &dir, &["fifo.toml"]);
    }
    // A misspelt embedded scene names the embedded ones.
    refused(
        &["solve", "full-overlp"],
        &["full-overlp", "embedded: full-overlap, partial-overlap"],
        &dir,
        &["fifo.toml"],
    );
    // A marker file of zero tangents.
    let csv = "alpha_deg_outer,alpha_deg_inner,beta_mm_outer,beta_mm_inner,tip_x_mm,tip_y_mm,tip_z_mm,tx,ty,tz\n0,0,-93.5,-208.5,1,2,150,0,0,0\n";
    write(&dir, "m.csv", csv);
    let text = scene_text("full-overlap");
    let head = &text[..text.find("configurations").unwrap()];
    let s = write(
        &dir,
        "m.toml",
        &format!("{head}\n[markers]\nfile = \"m.csv\"\n[markers.columns]\ntangent = [\"tx\", \"ty\", \"tz\"]\n"),
    );
    refused(&["solve", &s], &["m.csv", "row 0", "tangent is zero"], &dir, &["fifo.toml", "m.csv", "m.toml"]);
    // Row selections beyond the data are errors.
    let s2 = write(&dir, "r.toml", &format!("{head}\n[markers]\nfile = \"m.csv\"\nregistration_rows = \"0..40\"\n"));
    refused(
        &["solve", &s2],
        &["markers.registration_rows", "selects row 39"],
        &dir,
        &["fifo.toml", "m.csv", "m.toml", "r.toml"],
    );
    let s3 = write(&dir, "q.toml", &format!("{head}\n[markers]\nfile = \"m.csv\"\nrows = \"0..5\"\n"));
    refused(
        &["solve", &s3],
        &["markers.rows", "selects row 4"],
        &dir,
        &["fifo.toml", "m.csv", "m.toml", "r.toml", "q.toml"],
    );
    // A drag needs a tube turning inside: none for the innermost tube, and no negative limit.
    let mut files = vec!["fifo.toml", "m.csv", "m.toml", "r.toml", "q.toml"];
    for (name, key, value, why) in [
        ("d1.toml", "alpha_drag_deg", "[0.0, 3.0]", "innermost tube has no inner neighbour"),
        ("d2.toml", "alpha_drag_deg", "[-1.0, 0.0]", "cannot be negative"),
        ("d3.toml", "beta_drag_mm", "[0.0, 0.5]", "innermost tube has no inner neighbour"),
        ("d4.toml", "beta_drag_mm", "[-0.5, 0.0]", "cannot be negative"),
        // A latency needs the rows' times; this marker file has no time column.
        ("d5.toml", "latency_s", "0.05", "needs the rows' times"),
        ("d6.toml", "latency_s", "-0.05", "finite number ≥ 0"),
    ] {
        let d = write(&dir, name, &format!("{head}\n[markers]\nfile = \"m.csv\"\n{key} = {value}\n"));
        files.push(name);
        refused(&["solve", &d], &[format!("markers.{key}").as_str(), why], &dir, &files);
    }
}

#[test]
fn outputs_are_never_clobbered_or_left_half_written() {
    let dir = scratch("outputs");
    // A device is not replaced.
    refused(&["render", "-o", "/dev/null"], &["/dev/null", "not a regular file"], &dir, &[]);
    assert!(!std::fs::metadata("/dev/null").unwrap().is_file(), "/dev/null must still be a device");
    // A directory is not an output; an existing output survives a failed run.
    let sub = dir.join("sub");
    std::fs::create_dir(&sub).unwrap();
    refused(&["render", "-o", &sub.display().to_string()], &["is a directory"], &dir, &["sub"]);
    let keep = dir.join("keep.rrd");
    std::fs::write(&keep, b"previous").unwrap();
    let bad = write(&dir, "bad.toml", "name = \"x\"\n");
    refused(
        &["render", &bad, "-o", &keep.display().to_string()],
        &["bad.toml"],
        &dir,
        &["sub", "keep.rrd", "bad.toml"],
    );
    assert_eq!(std::fs::read(&keep).unwrap(), b"previous");
    // Usage errors exit with 2.
    let out = run(&["render", "--no-such-flag"], Duration::from_secs(10));
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn interrupted_render_leaves_no_temporary_file() {
    let dir = scratch("interrupt");
    let sweep = scene_text("snap-sweep").replace("step = 2.0", "step = 0.25");
    let s = write(&dir, "long.toml", &sweep);
    let out = dir.join("long.rrd");
    let child = Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(["render", &s, "-o", &out.display().to_string()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the temporary file exists, then interrupt.
    let start = Instant::now();
    while !std::fs::read_dir(&dir).unwrap().any(|e| e.unwrap().file_name().to_string_lossy().contains(".tmp-")) {
        assert!(start.elapsed() < Duration::from_secs(30), "no temporary file appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    terminated_leaving_only(child, &dir, "long.toml");
}

/// Sends SIGTERM to `child`, which must exit with 130 and leave only `keep` in `dir`.
fn terminated_leaving_only(mut child: std::process::Child, dir: &Path, keep: &str) {
    let killed = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "status {status:?}");
    let left: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(left, vec![keep.to_string()], "left behind: {left:?}");
}

#[test]
fn a_closed_pipe_ends_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(["solve", "snap-sweep", "--format", "csv"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Read;
        let mut first = [0u8; 64];
        let mut stdout = child.stdout.take().unwrap();
        stdout.read_exact(&mut first).unwrap();
        // Dropping the pipe here is `| head -c 64`.
    }
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "status {:?}: {err}", out.status);
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{err}");
}

/// `render` and `solve` stream: 10^4 configurations need about the memory of 10^3.
#[test]
fn memory_does_not_grow_with_the_number_of_steps() {
    let dir = scratch("memory");
    let mut peaks = Vec::new();
    for n in [1_000usize, 10_000] {
        let Some(body) = common::long_list_scene(n) else { return };
        let s = write(&dir, &format!("n{n}.toml"), &body);
        let out = dir.join(format!("n{n}.rrd")).display().to_string();
        let (render, st) = peak_kb(&["render", &s, "-o", &out]);
        assert!(st.success());
        let (solve, st) = peak_kb(&["solve", &s, "--format", "json"]);
        assert!(st.success());
        eprintln!("{n} configurations: peak {render} kB (render), {solve} kB (solve --format json)");
        peaks.push((render, solve));
    }
    let (small, large) = (peaks[0], peaks[1]);
    // Holding every step took about 120 kB per configuration of this robot (1.26 GB for 10^4).
    // What remains is the scene itself (its 10^4-entry list, about 2 kB per entry) and Rerun's
    // writer queue, which depends on how far the file writer lags: under 10 kB per step.
    let per_step = |a: u64, b: u64| b.saturating_sub(a) as f64 / 9_000.0;
    assert!(per_step(small.0, large.0) < 10.0, "render: {} kB for 10^4 steps vs {} kB for 10^3", large.0, small.0);
    assert!(per_step(small.1, large.1) < 10.0, "solve: {} kB for 10^4 steps vs {} kB for 10^3", large.1, small.1);
}

/// A full disk is said as such, names the requested output and leaves nothing behind (needs
/// root to mount a small tmpfs; skipped otherwise).
#[test]
fn a_full_disk_is_reported_as_such() {
    let dir = scratch("disk");
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=200k", "tmpfs"])
        .arg(&dir)
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !mounted {
        eprintln!("skipped: cannot mount a small tmpfs here (needs root)");
        return;
    }
    let target = dir.join("x.rrd").display().to_string();
    let out = run(&["render", "-o", &target], Duration::from_secs(60));
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    let _ = Command::new("umount").arg(&dir).status();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains(&target) && err.contains("no space left on device"), "{err}");
    assert!(left.is_empty(), "left {left:?}");
}

/// Bytes of every regular file in `dir` by name (to show inputs untouched and nothing added).
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| std::fs::symlink_metadata(p).map(|m| m.is_file()).unwrap_or(false))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    v
}

/// A two-tube scene (the full-overlap robot) with six synthetic marker rows in `m.csv`.
fn scene_with_markers(dir: &Path) -> String {
    let mut csv =
        String::from("alpha_deg_outer,alpha_deg_inner,beta_mm_outer,beta_mm_inner,tip_x_mm,tip_y_mm,tip_z_mm\n");
    for k in 0..6 {
        csv.push_str(&format!("0,{},-93.5,-208.5,{},{},150\n", 30 * k, k, 2 * k));
    }
    write(dir, "m.csv", &csv);
    let text = scene_text("full-overlap");
    let head = &text[..text.find("configurations").unwrap()];
    write(dir, "scene.toml", &format!("{head}\n[markers]\nfile = \"m.csv\"\n"))
}

/// The item-1 cases of the hardening issue: every way of naming an input (or another output of
/// the same run) as an output is refused before any work, with both files named; the inputs are
/// byte-identical afterwards and nothing is left behind.
#[test]
fn an_output_never_replaces_an_input_or_another_output() {
    let dir = scratch("clobber");
    let scene = scene_with_markers(&dir);
    let d = |name: &str| dir.join(name).display().to_string();
    std::os::unix::fs::symlink(dir.join("scene.toml"), dir.join("link.toml")).unwrap();
    std::fs::hard_link(dir.join("m.csv"), dir.join("hard.csv")).unwrap();
    let dotted = format!("{}/./scene.toml", dir.display());
    let up = format!("{}/../{}/m.csv", dir.display(), dir.file_name().unwrap().to_string_lossy());
    let before = snapshot(&dir);
    let fit = |out: &str| {
        vec!["fit".to_string(), scene.clone(), "--params".into(), "kappa:inner".into(), "-o".into(), out.into()]
    };
    // A study whose Parquet file is same.out and whose recording is `recording`.
    let both = |recording: String| -> Vec<String> {
        let out = d("same.out");
        let args = ["sample", "three-tube", "--count", "100", "-o", out.as_str(), "--recording"];
        args.iter().map(|a| a.to_string()).chain([recording]).collect()
    };
    let cases: Vec<(Vec<String>, Vec<String>)> = vec![
        (fit(&d("m.csv")), vec!["marker file (markers.file)".into(), d("m.csv")]),
        (fit(&up), vec!["marker file".into()]),
        (fit(&d("hard.csv")), vec!["marker file".into()]),
        (fit(&scene), vec!["the scene file".into()]),
        (fit(&dotted), vec!["the scene file".into(), scene.clone()]),
        (fit(&d("link.toml")), vec!["the scene file".into()]),
        (
            vec!["sample".into(), scene.clone(), "--count".into(), "10".into(), "-o".into(), scene.clone()],
            vec!["--output".into(), "the scene file".into()],
        ),
        (
            vec!["render".into(), scene.clone(), "-o".into(), d("link.toml")],
            vec!["--output".into(), "the scene file".into()],
        ),
        (
            vec!["solve".into(), scene.clone(), "--summary".into(), d("m.csv")],
            vec!["--summary".into(), "marker file".into()],
        ),
        (both(d("same.out")), vec!["--output and --recording".into(), d("same.out")]),
        (both(format!("{}/./same.out", dir.display())), vec!["name the same file".into()]),
    ];
    for (args, needles) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let needles: Vec<&str> = needles.iter().map(String::as_str).collect();
        let start = Instant::now();
        refused(&args, &needles, &dir, &["scene.toml", "m.csv", "link.toml", "hard.csv"]);
        assert!(start.elapsed() < Duration::from_secs(5), "{args:?}: refused only after {:?}", start.elapsed());
        assert_eq!(snapshot(&dir), before, "{args:?} changed an input");
    }
    // The files are intact and still the scene's inputs: a normal solve reads them.
    let out = run(&["solve", &scene, "--format", "csv"], Duration::from_secs(120));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 48, ..Default::default() })]

    /// Output paths drawn among the run's own inputs, spelled in many ways, for every command
    /// that writes: always refused (exit 1, both files named), inputs byte-identical.
    #[test]
    fn outputs_drawn_among_the_inputs_are_refused(cmd in 0usize..6, which in 0usize..8) {
        let dir = scratch(&format!("prop-{cmd}-{which}"));
        let scene = scene_with_markers(&dir);
        std::os::unix::fs::symlink(dir.join("scene.toml"), dir.join("link.toml")).unwrap();
        std::os::unix::fs::symlink(dir.join("m.csv"), dir.join("mlink.csv")).unwrap();
        std::fs::hard_link(dir.join("scene.toml"), dir.join("hard.toml")).unwrap();
        let base = dir.display().to_string();
        let last = dir.file_name().unwrap().to_string_lossy().into_owned();
        let spellings = [
            format!("{base}/scene.toml"),
            format!("{base}/./scene.toml"),
            format!("{base}/../{last}/scene.toml"),
            format!("{base}/link.toml"),
            format!("{base}/hard.toml"),
            format!("{base}/m.csv"),
            format!("{base}//./m.csv"),
            format!("{base}/mlink.csv"),
        ];
        let target = spellings[which].clone();
        let args: Vec<String> = match cmd {
            0 => vec!["render".into(), scene.clone(), "-o".into(), target],
            1 => vec!["solve".into(), scene.clone(), "--summary".into(), target],
            2 => vec!["fit".into(), scene.clone(), "--params".into(), "kappa:inner".into(), "-o".into(), target],
            3 => vec!["sample".into(), scene.clone(), "--count".into(), "10".into(), "-o".into(), target],
            4 => vec!["reach".into(), scene.clone(), "--target-mm".into(), "0,0,90".into(), "-o".into(), target],
            _ => vec!["sample".into(), scene.clone(), "--count".into(), "10".into(), "-o".into(), format!("{base}/s.parquet"), "--recording".into(), target],
        };
        let before = snapshot(&dir);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let what = if which >= 5 { "the marker file" } else { "the scene file" };
        refused(&args, &[what, "refusing to replace an input"], &dir, &["scene.toml", "m.csv", "link.toml", "mlink.csv", "hard.toml"]);
        proptest::prop_assert_eq!(snapshot(&dir), before);
    }
}

/// A one-tube scene (the full-overlap outer tube alone).
fn one_tube(dir: &Path) -> String {
    let text = scene_text("full-overlap");
    let outer = &text[text.find("[[tubes]]").unwrap()..text.find("[[tubes]]\nname = \"inner\"").unwrap()];
    write(
        dir,
        "one.toml",
        &format!(
            "name = \"one\"\n{outer}\n[models]\nrun = [\"bending_torsion\"]\n\n[actuation]\nalpha_deg = [0.0]\nbeta_mm = [-93.5]\n"
        ),
    )
}

/// A shard of 10¹⁰ rows on one grid line (one tube): memory stays bounded while it runs (it is
/// written in blocks as they are solved), and an interrupt leaves no temporary file.
#[test]
fn a_huge_shard_runs_in_bounded_memory_and_leaves_nothing_when_stopped() {
    if !Path::new("/proc/self/status").exists() {
        eprintln!("skipped: no /proc to read memory from");
        return;
    }
    let dir = scratch("huge");
    let one = one_tube(&dir);
    let out = dir.join("s.parquet").display().to_string();
    let mut child = Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(["sample", &one, "--grid", "10000000000", "-o", &out])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let status_file = format!("/proc/{}/status", child.id());
    let start = Instant::now();
    let mut peak_kb = 0u64;
    let mut saw_tmp = false;
    while start.elapsed() < Duration::from_secs(12) {
        if let Some(st) = child.try_wait().unwrap() {
            let mut err = String::new();
            use std::io::Read;
            child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
            panic!("the 10^10-row shard ended early ({st:?}): {err}");
        }
        if let Ok(text) = std::fs::read_to_string(&status_file) {
            if let Some(v) = text.lines().find_map(|l| l.strip_prefix("VmHWM:")) {
                peak_kb = peak_kb.max(v.trim().trim_end_matches("kB").trim().parse().unwrap_or(0));
            }
        }
        saw_tmp |= std::fs::read_dir(&dir).unwrap().any(|e| e.unwrap().file_name().to_string_lossy().contains(".tmp-"));
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(saw_tmp, "the shard was not being written");
    // Rows held at once: a 2^16-row block and a Parquet row group (2^20 rows of ~200 bytes).
    assert!(peak_kb < 600_000, "peak memory {peak_kb} kB: grows with the shard");
    terminated_leaving_only(child, &dir, "one.toml");
}

/// Everything that can be checked is checked before the first solve: bad outputs, accuracies
/// below the integrator's reach, empty or oversized studies, a design axis given twice, each with
/// a message that says what is wrong (no saturated counts, no NaN).
#[test]
fn sample_checks_everything_before_solving() {
    let dir = scratch("sample-checks");
    let sub = dir.join("sub");
    std::fs::create_dir(&sub).unwrap();
    let pq = dir.join("s.parquet").display().to_string();
    let keep = ["sub"];
    let quick = |args: &[&str], needles: &[&str]| {
        let start = Instant::now();
        refused(args, needles, &dir, &keep);
        assert!(start.elapsed() < Duration::from_secs(3), "{args:?}: refused only after {:?}", start.elapsed());
    };
    let s = sub.display().to_string();
    quick(&["sample", "three-tube", "--count", "2000", "-o", &pq, "--recording", &s], &[&s, "is a directory"]);
    quick(
        &["sample", "three-tube", "--count", "2000", "-o", &pq, "--recording", "/dev/null"],
        &["/dev/null", "not a regular file"],
    );
    quick(
        &["sample", "three-tube", "-o", &pq, "--accuracy-m", "1e-30"],
        &["--accuracy-m = 1e-30", "for this robot", "rounding"],
    );
    // Just above the floor (5e-14 m per metre of the longest tube: 1.35e-14 m here) is reached.
    let ok =
        run(&["sample", "three-tube", "--count", "20", "-o", &pq, "--accuracy-m", "2e-14"], Duration::from_secs(60));
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    std::fs::remove_file(&pq).unwrap();
    let out = run(&["sample", "three-tube", "--count", "0", "-o", &pq], Duration::from_secs(5));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--count = 0") && !err.contains("accuracy"), "{err}");
    quick(
        &[
            "sample",
            "snap-sweep",
            "--grid",
            "100000",
            "--design",
            "kappa_per_m:outer=2..12",
            "--design",
            "kappa_per_m:inner=2..12",
            "--design",
            "curved_length_mm:inner=10..50",
            "-o",
            &pq,
        ],
        &["100000^5 rows", "more than the limit of 10^10"],
    );
    let out = run(
        &["sample", "snap-sweep", "--grid", "100000", "--design", "kappa_per_m:outer=2..12", "-o", &pq],
        Duration::from_secs(5),
    );
    assert!(!String::from_utf8_lossy(&out.stderr).contains("18446744073709551615"));
    quick(
        &[
            "sample",
            "snap-sweep",
            "--grid",
            "3",
            "--design",
            "kappa_per_m:inner=2..12",
            "--design",
            "kappa_per_m:inner=3..4",
            "-o",
            &pq,
        ],
        &["kappa_per_m_inner", "already given", "kappa_per_m:inner=2..12"],
    );
    quick(
        &[
            "sample",
            "three-tube",
            "--count",
            "3000000",
            "-o",
            &pq,
            "--recording",
            &dir.join("r.rrd").display().to_string(),
        ],
        &["--recording", "3000000 rows", "at most 2000000"],
    );
}

/// `fit` refuses an underdetermined problem, naming both counts, before it solves anything.
#[test]
fn an_underdetermined_fit_is_refused() {
    let dir = scratch("underdetermined");
    let scene = scene_with_markers(&dir);
    let params = "ratio,kappa:outer,kappa:inner,stiffness:inner,offset:inner,lag:inner,beta_lag:inner,play:inner,beta_play:inner";
    refused(
        &["fit", &scene, "--params", params, "--register", "--train", "0..3", "--test", "3..6"],
        &["underdetermined", "15 unknowns", "9 parameters", "6 of the registration", "9 residuals", "3 training rows"],
        &dir,
        &["scene.toml", "m.csv"],
    );
}

/// A load sweep is bounded by `limits.max_load_number` at the largest scale it reaches, as a
/// direct load of that size is (0.3 N × 20 = 6 N is refused either way).
#[test]
fn a_load_sweep_is_limited_at_its_largest_scale() {
    let dir = scratch("load-sweep");
    let text = scene_text("tip-load");
    let swept = text.replace("to = 1.0, step = 0.1", "to = 20.0, step = 1.0");
    assert_ne!(swept, text, "tip-load sweeps the load scale to 1.0 in steps of 0.1");
    let s = write(&dir, "s.toml", &swept);
    refused(
        &["solve", &s],
        &["loads.tip_force_n", "× 20 (actuation.sweep.to)", "limits.max_load_number"],
        &dir,
        &["s.toml"],
    );
    let direct = write(&dir, "d.toml", &text.replace("tip_force_n = [0.3, 0.0, 0.0]", "tip_force_n = [6.0, 0.0, 0.0]"));
    refused(&["solve", &direct], &["loads.tip_force_n", "limits.max_load_number"], &dir, &["s.toml", "d.toml"]);
    let huge = write(&dir, "h.toml", &text.replace("to = 1.0, step = 0.1", "to = 1e6, step = 1e5"));
    refused(&["solve", &huge], &["× 1000000 (actuation.sweep.to)"], &dir, &["s.toml", "d.toml", "h.toml"]);
}

/// `--connect` to an address where no viewer listens ends at once with a message saying what
/// to do; a malformed address is a usage error.
#[test]
fn connecting_to_no_viewer_fails_fast() {
    let dir = scratch("connect");
    // A port that nothing listens on: bind one, note it, close it.
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let start = Instant::now();
    refused(&["render", "three-tube", "--connect", &url], &[&url, "no Rerun viewer answers", "--spawn"], &dir, &[]);
    assert!(start.elapsed() < Duration::from_secs(5), "took {:?}", start.elapsed());
    let out = run(&["render", "three-tube", "--connect", "http//nonsense"], Duration::from_secs(5));
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("rerun+http://HOST:PORT/proxy"));
}

/// `fit` calibrates the unloaded model: a scene with [loads] is refused, not fitted without
/// them (its errors would differ from what `solve` reports for the same scene).
#[test]
fn fit_refuses_a_loaded_scene() {
    let dir = scratch("fit-loads");
    let scene = scene_with_markers(&dir);
    let text = std::fs::read_to_string(&scene).unwrap();
    let loaded = write(&dir, "loaded.toml", &format!("{text}\n[loads]\ntip_force_n = [0.0, 0.0, 0.01]\n"));
    refused(
        &["fit", &loaded, "--params", "kappa:inner"],
        &["loaded.toml", "[loads]", "unloaded model"],
        &dir,
        &["scene.toml", "m.csv", "loaded.toml"],
    );
}

/// Without a terminal, long work shows itself: plain progress lines on stderr (step k of n,
/// elapsed, time left, snaps so far) at the interval `CANNULA_PROGRESS_SECS` (10 s by default).
#[test]
fn progress_lines_without_a_terminal() {
    let out = Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(["solve", "snap-sweep", "--format", "csv"])
        .env("CANNULA_PROGRESS_SECS", "0")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("embedded:snap-sweep: ")).collect();
    assert!(lines.len() > 100, "{err}");
    let last = lines.last().unwrap();
    assert!(last.contains("of 361 steps") && last.contains("s elapsed") && last.contains("2 snaps"), "{last}");
}

#[test]
fn bad_curvature_tables_and_curve_keys_are_refused() {
    let dir = scratch("tables");
    let base = scene_text("shape-set");
    let out = dir.join("out.rrd").display().to_string();
    let csv = std::fs::read_to_string(repo("scenes/shape-set.csv")).unwrap();
    let good = write(&dir, "shape-set.csv", &csv);
    let inline = |arrays: &str| {
        base.replace(
            "file = \"shape-set.csv\"                 # columns s_mm, x_per_mm, y_per_mm (z_per_mm optional)",
            arrays,
        )
    };
    assert_ne!(inline("x"), base, "the shape-set scene names shape-set.csv");
    // (scene text, a table file to write beside it, what the message must say)
    type Case<'a> = (String, Option<(&'a str, String)>, Vec<&'a str>);
    let cases: Vec<Case> = vec![
        // Knots not increasing (the value in mm), NaN, one value short, beyond the curve.
        (
            inline("s_mm = [0.0, 20.0, 10.0]\nx_per_mm = [0.01, 0.02, 0.03]"),
            None,
            vec!["curvature_table.s_mm[2]", "10 mm", "increase"],
        ),
        (
            inline("s_mm = [0.0, 20.0, 40.0]\nx_per_mm = [0.01, nan, 0.03]"),
            None,
            vec!["curvature_table.s_mm[1]", "not a finite number"],
        ),
        (
            inline("s_mm = [0.0, 20.0, 40.0]\nx_per_mm = [0.01, 0.02]"),
            None,
            vec!["curvature_table.x_per_mm", "one value per knot"],
        ),
        (
            inline("s_mm = [0.0, 20.0, 90.0]\nx_per_mm = [0.01, 0.02, 0.03]"),
            None,
            vec!["curvature_table.s_mm", "90 mm", "beyond the tube"],
        ),
        // Files: missing, unreadable rows, too many rows for [limits].
        (
            base.replace("shape-set.csv\"", "missing.csv\""),
            None,
            vec!["curvature_table.file", "missing.csv", "cannot read"],
        ),
        (
            base.clone(),
            Some(("shape-set.csv", "s_mm,x_per_mm\n0,0.01\n10,abc\n".into())),
            vec!["row 1 (x_per_mm)", "abc", "not a number"],
        ),
        (
            base.replace("[models]", "[limits]\nmax_table_knots = 4\n\n[models]"),
            None,
            vec!["curvature_table", "max_table_knots = 4"],
        ),
        // Curve keys: an onset wider than half the curve, a negative one, both a table and a curvature.
        (
            base.replace("onset_width_mm = 3.0", "onset_width_mm = 31.0"),
            None,
            vec!["tubes[1] (middle).onset_width_mm", "31 mm", "wider than half the curve"],
        ),
        (
            base.replace("onset_width_mm = 3.0", "onset_width_mm = -1.0"),
            None,
            vec!["onset_width_mm", "-1 mm", "negative"],
        ),
        (
            base.replace("[tubes.curvature_table]", "curvature_per_mm = 0.01\n[tubes.curvature_table]"),
            None,
            vec!["tubes[2] (inner).curvature_per_mm", "not both"],
        ),
        (
            base.replace("onset_width_mm = 3.0", "torsion_per_mm = nan"),
            None,
            vec!["tubes[1] (middle).torsion_per_mm", "finite"],
        ),
    ];
    for (k, (text, table, needles)) in cases.iter().enumerate() {
        let s = write(&dir, &format!("s{k}.toml"), text);
        if let Some((name, body)) = table {
            std::fs::write(dir.join(name), body).unwrap();
        }
        refused(&["render", &s, "-o", &out], needles, &dir, &[&format!("s{k}.toml"), "shape-set.csv"]);
        std::fs::remove_file(&s).unwrap();
        std::fs::write(&good, &csv).unwrap();
    }
    // The table file is an input: no output may replace it.
    let s = write(&dir, "ok.toml", &base);
    refused(&["render", &s, "-o", &good], &["curvature table", "shape-set.csv"], &dir, &["ok.toml", "shape-set.csv"]);
    assert_eq!(std::fs::read_to_string(&good).unwrap(), csv, "the table is untouched");
}

#[test]
fn bad_stiffness_steps_are_refused() {
    let dir = scratch("steps");
    let base = scene_text("three-tube");
    let out = dir.join("out.rrd").display().to_string();
    let step = |body: &str| {
        base.replacen(
            "poisson_ratio = 0.33\n",
            &format!("poisson_ratio = 0.33\n[[tubes.stiffness_steps]]\n{body}\n"),
            1,
        )
    };
    let cases = [
        (
            step("from_mm = 200.0\nbending_stiffness_nm2 = 0.01"),
            vec!["tubes[0] (outer).stiffness_steps[0].from_mm", "200 mm", "inside the tube"],
        ),
        (
            step("from_mm = 120.0\nbending_stiffness_nm2 = -1.0"),
            vec!["stiffness_steps[0].bending_stiffness_nm2", "positive"],
        ),
        (
            step("from_mm = 120.0\nouter_diameter_mm = 2.0\ninner_diameter_mm = 2.2"),
            vec!["stiffness_steps[0].inner_diameter_mm", "2.2 mm"],
        ),
        (step("from_mm = 120.0"), vec!["stiffness_steps[0].from_mm", "give bending_stiffness_nm2"]),
    ];
    for (k, (text, needles)) in cases.iter().enumerate() {
        let s = write(&dir, &format!("s{k}.toml"), text);
        refused(&["render", &s, "-o", &out], needles, &dir, &[&format!("s{k}.toml")]);
        std::fs::remove_file(&s).unwrap();
    }
}
