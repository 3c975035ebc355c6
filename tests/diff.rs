//! `cannula diff` against independent evidence: two renders of a scene are the same; a change of
//! one tube's curvature moves the tips by the amount the solve reports show, linearly in the
//! change; unreadable inputs say why (exit 2); directories are matched by name; recordings are
//! read streamed (memory does not grow with the steps beyond their tips).

mod common;

use common::{bin, scratch};

use common::scene_text;

use std::path::Path;
use std::process::Output;

fn ok(out: Output) -> Output {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    out
}

/// Renders `scene` to `<dir>/<name>.rrd` and solves it to `<dir>/<name>.json`.
fn run_scene(dir: &Path, name: &str, text: &str) {
    let s = dir.join(format!("{name}.toml"));
    std::fs::write(&s, text).unwrap();
    ok(bin()
        .args(["render", s.to_str().unwrap(), "-o", dir.join(format!("{name}.rrd")).to_str().unwrap()])
        .output()
        .unwrap());
    let json = ok(bin().args(["solve", s.to_str().unwrap(), "--format", "json"]).output().unwrap());
    std::fs::write(dir.join(format!("{name}.json")), json.stdout).unwrap();
    std::fs::remove_file(s).unwrap();
}

fn diff(args: &[&Path], extra: &[&str]) -> (i32, serde_json::Value, String) {
    let out = bin().arg("diff").args(args).args(["--format", "json"]).args(extra).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    let v = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out.status.code().unwrap(), v, err)
}

/// The largest tip displacement of `model` between two solve reports [m], computed here.
fn report_displacement(a: &Path, b: &Path, model: &str) -> f64 {
    let read = |p: &Path| -> serde_json::Value { serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap() };
    let (a, b) = (read(a), read(b));
    let tips = |v: &serde_json::Value| -> Vec<[f64; 3]> {
        v["steps"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                let m = s["models"].as_array().unwrap().iter().find(|m| m["model"] == model).unwrap();
                let e = &m["equilibria"][m["selected"].as_u64().unwrap() as usize];
                let t: Vec<f64> = e["tip_m"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
                [t[0], t[1], t[2]]
            })
            .collect()
    };
    tips(&a)
        .iter()
        .zip(tips(&b))
        .map(|(x, y)| ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt())
        .fold(0.0, f64::max)
}

fn max_tip(v: &serde_json::Value, model: &str) -> f64 {
    let m = v["entries"][0]["models"].as_array().unwrap().iter().find(|m| m["model"] == model).unwrap();
    m["max_tip_displacement_m"].as_f64().unwrap()
}

#[test]
fn same_scene_is_same_and_a_curvature_change_moves_the_tip_by_what_the_reports_say() {
    let dir = scratch("curvature");
    let base = scene_text("full-overlap");
    run_scene(&dir, "a", &base);
    run_scene(&dir, "a2", &base);
    for kind in ["rrd", "json"] {
        let (code, v, err) = diff(&[&dir.join(format!("a.{kind}")), &dir.join(format!("a2.{kind}"))], &[]);
        assert_eq!(code, 0, "two runs of one scene ({kind}) must diff as the same: {v} {err}");
        assert_eq!(v["entries"][0]["verdict"], "same");
    }
    // The inner wire's curvature 0.0138 /mm, changed by 1e-6 /mm and by 2e-6 /mm.
    assert!(base.contains("curvature_per_mm = 0.0138"));
    run_scene(&dir, "b", &base.replace("curvature_per_mm = 0.0138", "curvature_per_mm = 0.013801"));
    run_scene(&dir, "c", &base.replace("curvature_per_mm = 0.0138", "curvature_per_mm = 0.013802"));
    let model = "bending_only";
    let (code, v, _) = diff(&[&dir.join("a.rrd"), &dir.join("b.rrd")], &[]);
    assert_eq!(code, 1, "{v}");
    let d1 = max_tip(&v, model);
    let expected = report_displacement(&dir.join("a.json"), &dir.join("b.json"), model);
    assert!(expected > 1e-7, "the change must move the tip: {expected} m");
    // The recording holds f32 positions (~1e-8 m at 0.2 m).
    assert!((d1 - expected).abs() < 5e-8 + 1e-3 * expected, "recording diff {d1} m vs reports {expected} m");
    let (_, vj, _) = diff(&[&dir.join("a.json"), &dir.join("b.json")], &[]);
    assert!((max_tip(&vj, model) - expected).abs() < 1e-15, "report diff = the displacement computed here");
    // First order: twice the change moves the tip twice as far.
    let (_, v2, _) = diff(&[&dir.join("a.json"), &dir.join("c.json")], &[]);
    let ratio = max_tip(&v2, model) / expected;
    assert!((ratio - 2.0).abs() < 0.01, "displacement ratio {ratio} for a doubled change");
    // The parameter that differs is named, in the file's unit.
    let params = v["entries"][0]["parameters"].as_array().unwrap();
    assert_eq!(params.len(), 1, "{params:?}");
    assert_eq!(params[0]["key"], "tubes[1].curvature_per_mm");
    assert_eq!((params[0]["old"].as_str(), params[0]["new"].as_str()), (Some("0.0138"), Some("0.013801")));
    // A threshold above the displacement: only the parameter differs, and the tip is within.
    let (code, v3, _) = diff(&[&dir.join("a.json"), &dir.join("b.json")], &["--tip-mm", "1"]);
    assert_eq!(code, 1, "the parameter still differs: {v3}");
    // Markdown for a job page.
    let md =
        bin().args(["diff", "--format", "markdown"]).arg(dir.join("a.rrd")).arg(dir.join("b.rrd")).output().unwrap();
    let md = String::from_utf8_lossy(&md.stdout);
    assert!(
        md.contains("| scene | verdict |") && md.contains("differs") && md.contains("tubes[1].curvature_per_mm"),
        "{md}"
    );
}

#[test]
fn snaps_that_move_are_reported_in_the_sweeps_unit() {
    let dir = scratch("snaps");
    let base = scene_text("snap-sweep");
    run_scene(&dir, "a", &base);
    // A stiffer outer tube (the first modulus in the file): the folds move.
    let edited = base.replacen("youngs_modulus_gpa = 58.0", "youngs_modulus_gpa = 60.0", 1);
    assert_ne!(edited, base);
    run_scene(&dir, "b", &edited);
    for kind in ["rrd", "json"] {
        let (code, v, _) = diff(&[&dir.join(format!("a.{kind}")), &dir.join(format!("b.{kind}"))], &[]);
        assert_eq!(code, 1);
        let snaps = v["entries"][0]["snaps"].as_array().unwrap();
        assert!(!snaps.is_empty(), "{kind}: {v}");
        // In degrees: the up-sweep snap sits near 279.5°.
        let old = snaps[0]["old"].as_f64().unwrap();
        assert!(old > 200.0 && old < 360.0, "{kind}: snap at {old} (degrees expected)");
    }
}

#[test]
fn unreadable_inputs_say_why_and_directories_match_by_name() {
    let dir = scratch("bad");
    run_scene(&dir, "a", &scene_text("partial-overlap"));
    // A recording cut in the middle.
    let bytes = std::fs::read(dir.join("a.rrd")).unwrap();
    std::fs::write(dir.join("cut.rrd"), &bytes[..bytes.len() / 2]).unwrap();
    let (code, _, err) = diff(&[&dir.join("a.rrd"), &dir.join("cut.rrd")], &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cut.rrd") && (err.contains("truncated") || err.contains("corrupt")), "{err}");
    // Not a recording at all.
    std::fs::write(dir.join("junk.rrd"), b"hello").unwrap();
    let (code, _, err) = diff(&[&dir.join("a.rrd"), &dir.join("junk.rrd")], &[]);
    assert_eq!(code, 2);
    assert!(err.contains("junk.rrd") && err.contains("not a Rerun recording"), "{err}");
    // A report of another schema version.
    let text = std::fs::read_to_string(dir.join("a.json")).unwrap();
    std::fs::write(dir.join("v2.json"), text.replacen("\"schema_version\": 1", "\"schema_version\": 2", 1)).unwrap();
    let (code, _, err) = diff(&[&dir.join("a.json"), &dir.join("v2.json")], &[]);
    assert_eq!(code, 2);
    assert!(
        err.contains("v2.json") && err.contains("schema_version 2") && err.contains("reads schema_version 1"),
        "{err}"
    );
    // Directories: a scene missing from one side is named; the others compare.
    let (old, new) = (dir.join("old"), dir.join("new"));
    std::fs::create_dir_all(&old).unwrap();
    std::fs::create_dir_all(&new).unwrap();
    for d in [&old, &new] {
        std::fs::copy(dir.join("a.rrd"), d.join("a.rrd")).unwrap();
        std::fs::copy(dir.join("a.json"), d.join("a.json")).unwrap();
    }
    std::fs::copy(dir.join("a.json"), old.join("gone.json")).unwrap();
    let (code, v, _) = diff(&[&old, &new], &[]);
    assert_eq!(code, 1, "{v}");
    let e = v["entries"].as_array().unwrap();
    assert_eq!(e.len(), 3);
    let gone = e.iter().find(|x| x["name"] == "gone.json").unwrap();
    assert_eq!(gone["verdict"], "cannot compare");
    assert!(gone["reason"].as_str().unwrap().contains("only in"));
    assert!(e.iter().filter(|x| x["verdict"] == "same").count() == 2);
    // A file against a directory is a usage error.
    let (code, _, err) = diff(&[&dir.join("a.rrd"), &new], &[]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn recordings_are_compared_streamed() {
    let dir = scratch("memory");
    let mut peaks = Vec::new();
    for n in [1_000usize, 10_000] {
        let Some(body) = common::long_list_scene(n) else { return };
        let s = dir.join(format!("n{n}.toml"));
        std::fs::write(&s, body).unwrap();
        let out = dir.join(format!("n{n}.rrd"));
        ok(bin().arg("render").arg(&s).arg("-o").arg(&out).output().unwrap());
        let size = std::fs::metadata(&out).unwrap().len() / 1024;
        let (p, st) = common::peak_kb(&["diff".as_ref(), out.as_os_str(), out.as_os_str()]);
        assert!(st.success());
        eprintln!("{n} steps: recording {size} kB, diff peak {p} kB");
        peaks.push((p, size));
    }
    // Growth per step well below what holding the recording would take (its size grows by the
    // difference of the two files).
    let grown = peaks[1].0.saturating_sub(peaks[0].0);
    let file_growth = peaks[1].1 - peaks[0].1;
    assert!(grown < file_growth, "diff memory grew {grown} kB for {file_growth} kB more recording");
}
