//! External loads end to end: the `[loads]` section of a scene, the loaded model in `solve`'s
//! JSON (against the force balance and the unloaded limit), the load sweep up and back, the
//! load entities of the recording, and clear errors for bad loads.

mod common;

use common::{bin, repo, scratch};
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use std::io::BufReader;
use std::path::{Path, PathBuf};

fn vec3(v: &serde_json::Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap()]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn load_sweep_json_balances_forces_and_returns_to_the_unloaded_shape() {
    let o = bin().args(["solve", "tip-load", "--format", "json"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["timeline"], "load");
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 21, "0 → 1 → 0 in steps of 0.1");
    let tip = |k: usize| {
        let m = &steps[k]["models"][1];
        assert_eq!(m["model"], "bending_torsion");
        let e = &m["equilibria"][m["selected"].as_u64().unwrap() as usize];
        assert_eq!(e["method"], "loaded_shooting");
        assert_eq!(e["converged"], true);
        assert_eq!(e["stable"], true);
        vec3(&e["tip_m"])
    };
    // Scale 0 is the unloaded model.
    let l0 = &steps[0]["loaded"];
    assert!(dist(tip(0), vec3(&l0["unloaded_tip_m"])) < 1e-9, "no load: loaded and unloaded tips differ");
    // Full load: the plate carries the tip force and the weights, the tip moves with the force.
    let l = &steps[10]["loaded"];
    assert_eq!(steps[10]["input_value"], 1.0);
    let f = vec3(&l["tip_force_n"]);
    assert_eq!(f, [0.3, 0.0, 0.0]);
    let base = vec3(&l["base_force_n"]);
    let weights: f64 = l["distributed_n_per_m"].as_array().unwrap().iter().map(|w| vec3(w)[2]).sum();
    assert!((base[0] + 0.3).abs() < 1e-12, "plate reaction x {}", base[0]);
    assert!(base[2] > 0.0 && base[2] < -weights * 0.3, "the plate holds the weight of < 300 mm of tube: {}", base[2]);
    let moved = tip(10)[0] - tip(0)[0];
    assert!(moved > 1e-3, "a 0.3 N force along +x moves the tip along +x: {moved} m");
    // Linear response at the start: the compliance predicts the first step's motion to 10 %.
    let c: Vec<Vec<f64>> = l0["compliance"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
        .collect();
    let predicted = c[0][0] * 0.03;
    let step1 = tip(1)[0] - tip(0)[0];
    assert!((step1 / predicted - 1.0).abs() < 0.1, "first step {step1} m vs C·F {predicted} m");
    for i in 0..3 {
        for j in 0..3 {
            assert!((c[i][j] - c[j][i]).abs() < 1e-8 * c[0][0].abs(), "unloaded compliance must be symmetric");
        }
    }
    assert_eq!(l0["tip_jacobian_alpha"].as_array().unwrap().len(), 6);
    assert_eq!(l0["tip_jacobian_alpha"][0].as_array().unwrap().len(), 3);
    // Up and back: no fold, so no hysteresis: the same load gives the same shape.
    for k in 0..10 {
        assert!(dist(tip(k), tip(20 - k)) < 1e-9, "step {k} and {} differ", 20 - k);
    }
    assert!(v["snaps"].as_array().unwrap().is_empty());
}

/// The `tip-load` scene with its tip force line replaced by `load` (a TOML line of `[loads]`),
/// written into `dir`.
fn tip_load_with(dir: &Path, load: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo("scenes/tip-load.toml")).unwrap();
    let edited = text.replace("tip_force_n = [0.3, 0.0, 0.0]", load);
    assert_ne!(edited, text, "tip-load has a 0.3 N tip force");
    let s = dir.join("edited.toml");
    std::fs::write(&s, edited).unwrap();
    s
}

/// A force ramp that folds nothing reports no snap, and the way back stays on the branch: the
/// −1 N case of `tip-load` (load number well under the limit) reported two "snaps" whose states
/// agreed to 1e-6 rad, from steps refused because the predictor missed.
#[test]
fn a_snap_free_force_ramp_reports_no_snap() {
    let dir = scratch("no-false-snap");
    let s = tip_load_with(&dir, "tip_force_n = [-1.0, 0.0, 0.0]");
    let o = bin().args(["solve", s.to_str().unwrap(), "--format", "json"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["snaps"].as_array().unwrap().is_empty(), "snaps: {}", v["snaps"]);
    let steps = v["steps"].as_array().unwrap();
    let tip = |k: usize| {
        let m = &steps[k]["models"][1];
        vec3(&m["equilibria"][m["selected"].as_u64().unwrap() as usize]["tip_m"])
    };
    for k in 0..10 {
        assert!(dist(tip(k), tip(20 - k)) < 1e-9, "step {k} and {} differ: the way back left the branch", 20 - k);
    }
}

/// Every text of a recording (documents and log lines) of `render` of `scene`.
fn texts(dir: &Path, scene: &Path) -> Vec<String> {
    let out = dir.join("texts.rrd");
    let o = bin().arg("render").arg(scene).arg("-o").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let decoder = DecoderApp::decode_eager(BufReader::new(std::fs::File::open(&out).unwrap())).unwrap();
    let ids = [rerun::TextDocument::descriptor_text().component, rerun::TextLog::descriptor_text().component];
    let mut out = Vec::new();
    for msg in decoder {
        if let LogMsg::ArrowMsg(_, a) = msg.unwrap() {
            let c = Chunk::from_arrow_msg(&a).unwrap();
            for id in ids {
                for b in c.iter_component::<rerun::components::Text>(id) {
                    out.extend(b.iter().map(|t| t.as_str().to_string()));
                }
            }
        }
    }
    out
}

/// A dead tip moment has no potential: its snaps say so in words, never "NaN", and draw no
/// energy point.
#[test]
fn snaps_under_a_tip_moment_say_there_is_no_potential() {
    let dir = scratch("moment-text");
    let s = tip_load_with(&dir, "tip_moment_nm = [0.05, 0.0, 0.0]");
    let all = texts(&dir, &s);
    assert!(!all.is_empty());
    for t in &all {
        assert!(!t.contains("NaN") && !t.contains("nan J"), "a text with NaN: {t}");
    }
    assert!(all.iter().any(|t| t.contains("snap at load") && t.contains("no potential (tip moment)")), "{all:?}");
}

#[test]
fn the_recording_draws_loads_compliance_and_the_unloaded_shape() {
    let dir = scratch("rec");
    let out = dir.join("tip-load.rrd");
    let o = bin().args(["render", "tip-load", "-o"]).arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let decoder = DecoderApp::decode_eager(BufReader::new(std::fs::File::open(&out).unwrap())).unwrap();
    let mut chunks: Vec<Chunk> = Vec::new();
    for msg in decoder {
        if let LogMsg::ArrowMsg(_, a) = msg.unwrap() {
            chunks.push(Chunk::from_arrow_msg(&a).unwrap());
        }
    }
    use cannula::recording::paths;
    for (path, what) in [
        (paths::LOAD_FORCE, "tip force arrow"),
        (paths::LOAD_WEIGHT, "weights"),
        (paths::COMPLIANCE, "compliance ellipsoid"),
        (paths::UNLOADED, "unloaded shape"),
    ] {
        let p = rerun::EntityPath::from(path);
        assert!(chunks.iter().any(|c| c.entity_path() == &p), "no {what} at {path}");
    }
    // The force arrow is labelled in N (on a point past its head).
    let p = rerun::EntityPath::from(format!("{}/label", paths::LOAD_FORCE));
    let id = rerun::Points3D::descriptor_labels().component;
    let labels: Vec<String> = chunks
        .iter()
        .filter(|c| c.entity_path() == &p)
        .flat_map(|c| {
            c.iter_component::<rerun::components::Text>(id)
                .flat_map(|b| b.iter().map(|t| t.to_string()).collect::<Vec<_>>())
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(labels.iter().any(|l| l.contains("0.300 N")), "labels {labels:?}");
}

fn expect_failure(name: &str, text: &str, needle: &str) {
    let dir = scratch(name);
    let scene = dir.join("bad.toml");
    std::fs::write(&scene, text).unwrap();
    let out = dir.join("out.rrd");
    let o = bin().arg("render").arg(&scene).arg("-o").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{name} must fail");
    assert!(err.contains("bad.toml") && err.contains(needle), "{name}: {err}");
    assert!(!out.exists(), "{name}: no output on failure");
}

#[test]
fn bad_loads_name_the_key_and_the_reason() {
    let good = std::fs::read_to_string(repo("scenes/tip-load.toml")).unwrap();
    expect_failure(
        "short",
        &good.replace("tip_force_n = [0.3, 0.0, 0.0]", "tip_force_n = [0.3, 0.0]"),
        "loads.tip_force_n",
    );
    expect_failure("nan", &good.replace("tip_force_n = [0.3, 0.0, 0.0]", "tip_force_n = [nan, 0.0, 0.0]"), "finite");
    expect_failure(
        "density",
        &good.replace("# density_kg_per_m3 defaults", "density_kg_per_m3 = [6450.0, -1.0, 6450.0]\n#"),
        "loads.density_kg_per_m3",
    );
    expect_failure("unknown", &good.replace("[loads]", "[loads]\nwind = 3"), "unknown field `wind`");
    expect_failure(
        "huge",
        &good.replace("tip_force_n = [0.3, 0.0, 0.0]", "tip_force_n = [3e6, 0.0, 0.0]"),
        "limits.max_load_number",
    );
    let three = std::fs::read_to_string(repo("scenes/three-tube.toml")).unwrap();
    let no_loads = three.replace(
        "[actuation]",
        "[actuation]\nsweep = { input = \"load\", unit = \"scale\", from = 0.0, to = 1.0, step = 0.5 }",
    );
    let no_loads = no_loads[..no_loads.find("configurations = [").unwrap()].to_string();
    expect_failure("no-loads", &no_loads, "needs a [loads] section");
}
