//! End-to-end: the built binary renders every shipped scene; the .rrd is read back with Rerun's
//! own decoder and holds the expected entities and values; bad input fails cleanly.

mod common;

use cannula::recording::paths;
use common::rrd::{entity, points, read_chunks};
use common::{bin, parse_scene_file, repo, scratch};
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use std::io::BufReader;
use std::path::Path;

fn render(scene: Option<&Path>, out: &Path) -> std::process::Output {
    let mut cmd = bin();
    cmd.arg("render");
    if let Some(s) = scene {
        cmd.arg(s);
    }
    cmd.arg("-o").arg(out).output().unwrap()
}

#[test]
fn every_shipped_scene_renders_and_reads_back() {
    let dir = scratch("scenes");
    for entry in std::fs::read_dir(repo("scenes")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let scene = parse_scene_file(&path);
        if scene.markers.is_some() && !repo("../shared/data").exists() {
            eprintln!("skipping {}: it needs ../shared/data, which is absent", path.display());
            continue;
        }
        let out = dir.join(format!("{}.rrd", scene.name));
        let o = render(Some(&path), &out);
        assert!(o.status.success(), "{}: {}", path.display(), String::from_utf8_lossy(&o.stderr));
        let (chunks, ids) = read_chunks(&out);
        assert_eq!(ids.len(), 1, "one recording store");
        assert!(ids[0].contains(&format!("cannula-{}", scene.name)), "reproducible recording id, got {}", ids[0]);
        for m in &scene.models {
            for what in ["backbone", "tip"] {
                let p = format!("world/{}/{what}", m.name());
                assert!(entity(&chunks, &p).next().is_some(), "{}: missing {p}", scene.name);
            }
            assert!(entity(&chunks, &paths::tip_plot('x', *m)).next().is_some());
            assert!(entity(&chunks, &paths::profile("phi_deg", m.name())).next().is_some());
        }
        assert!(entity(&chunks, "summary").next().is_some());
        assert!(entity(&chunks, "world").all(|c| c.is_static()));
    }
}

#[test]
fn logged_tip_equals_the_solvers_tip() {
    let dir = scratch("tip");
    let out = dir.join("default.rrd");
    let o = render(None, &out); // the embedded default scene
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (chunks, _) = read_chunks(&out);
    let scene = cannula::scene::parse(cannula::scene::embedded(cannula::scene::DEFAULT).unwrap()).unwrap();
    let run = cannula::scene::run(&scene, None, &|_, _| {}).unwrap();
    for (mi, m) in scene.models.iter().enumerate() {
        let logged = points(&chunks, &format!("world/{}/tip", m.name()), "config");
        assert_eq!(logged.len(), run.steps.len(), "one tip per configuration");
        for (k, (t, p)) in logged.iter().enumerate() {
            assert_eq!(*t, k as i64);
            let want = run.steps[k].models[mi].selected().shape.tip_position();
            for a in 0..3 {
                assert!(
                    (p[0][a] as f64 - want[a]).abs() < 1e-6,
                    "{} step {k}: logged {:?} vs solver {want:?}",
                    m.name(),
                    p[0]
                );
            }
        }
    }
}

#[test]
fn same_scene_gives_the_same_recording_content() {
    let dir = scratch("determinism");
    let (a, b) = (dir.join("a.rrd"), dir.join("b.rrd"));
    let scene = repo("scenes/snap-sweep.toml");
    assert!(render(Some(&scene), &a).status.success());
    assert!(render(Some(&scene), &b).status.success());
    let (ca, _) = read_chunks(&a);
    let (cb, _) = read_chunks(&b);
    for path in ["world/bending_torsion/tip", "world/bending_only/tip", paths::SNAP_TIPS] {
        let (pa, pb) = (points(&ca, path, "step"), points(&cb, path, "step"));
        assert!(!pa.is_empty(), "{path} is empty");
        assert_eq!(pa, pb, "{path} differs between two runs");
    }
}

fn expect_failure(name: &str, scene_text: &str, needle: &str) {
    let dir = scratch(name);
    let scene = dir.join("bad.toml");
    std::fs::write(&scene, scene_text).unwrap();
    let out = dir.join("out.rrd");
    let o = render(Some(&scene), &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{name}: must fail");
    assert!(err.contains("bad.toml"), "{name}: error must name the file: {err}");
    assert!(err.contains(needle), "{name}: error must mention {needle:?}: {err}");
    assert!(!out.exists(), "{name}: no output on failure");
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(leftovers.len(), 1, "{name}: stray files {leftovers:?}");
}

#[test]
fn bad_scenes_fail_with_file_field_and_reason_and_no_output() {
    let good = std::fs::read_to_string(repo("scenes/full-overlap.toml")).unwrap();
    expect_failure(
        "unknown-key",
        &good.replace("poisson_ratio = 0.33\n\n[[tubes]]", "poisson_ratio = 0.33\ncolour = 3\n\n[[tubes]]"),
        "unknown field `colour`",
    );
    expect_failure(
        "id-ge-od",
        &good.replace("inner_diameter_mm = 2.01", "inner_diameter_mm = 2.50"),
        "tubes[0] (outer).inner_diameter_mm",
    );
    expect_failure(
        "nan",
        &good.replace("curvature_per_mm = 0.0099", "curvature_per_mm = nan"),
        "tubes[0] (outer).curvature_per_mm: must be a finite number",
    );
    expect_failure(
        "not-nested",
        &good.replace("outer_diameter_mm = 1.60", "outer_diameter_mm = 2.2"),
        "does not fit inside",
    );
    expect_failure(
        "tip-behind-plate",
        &good.replace("beta_mm = [-93.5, -208.5]", "beta_mm = [-93.5, -400.0]"),
        "behind the constraint plate",
    );
    expect_failure(
        "actuator-in-front",
        &good.replace("beta_mm = [-93.5, -208.5]", "beta_mm = [5.0, -208.5]"),
        "beta_mm[0]",
    );
    expect_failure("bad-toml", "name = \"x\"\n[[tubes]\n", "invalid scene");
    expect_failure(
        "bad-registration-rows",
        &good.replace("[models]", "[markers]\nfile = \"m.csv\"\nregistration_rows = \"a..b\"\n\n[models]"),
        "markers.registration_rows",
    );
    expect_failure(
        "missing-markers",
        &good.replace("[models]", "[markers]\nfile = \"no-such-file.csv\"\n\n[models]"),
        "no-such-file.csv",
    );
}

#[test]
fn missing_output_directory_is_an_error() {
    let dir = scratch("nodir");
    let out = dir.join("no/such/dir/x.rrd");
    let o = render(None, &out);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("output directory"), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn missing_scene_file_is_an_error() {
    let dir = scratch("missing");
    let out = dir.join("x.rrd");
    let o = render(Some(&dir.join("nope.toml")), &out);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("nope.toml"));
    assert!(!out.exists());
}

#[test]
fn solve_json_is_documented_shape() {
    let o =
        bin().args(["solve", repo("scenes/snap-sweep.toml").to_str().unwrap(), "--format", "json"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["schema_version"], 1);
    assert_eq!(v["timeline"], "alpha_inner");
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 361);
    let m = &steps[10]["models"][1];
    assert_eq!(m["model"], "bending_torsion");
    let e = &m["equilibria"][m["selected"].as_u64().unwrap() as usize];
    for key in ["tip_m", "theta0_rad", "energy_j", "stable", "residual", "iterations", "converged", "stability_measure"]
    {
        assert!(!e[key].is_null(), "missing {key}");
    }
    assert_eq!(v["design"]["snap_free"], false, "the snap-sweep robot fails the snap-free test");
    let snaps = v["snaps"].as_array().unwrap();
    assert!(snaps.len() >= 2, "the snap-sweep scene snaps going up and coming back");
    for s in snaps {
        assert!(s["energy_released_j"].as_f64().unwrap() > 0.0);
        assert!(s["bracket"].as_f64().unwrap() <= 1e-6);
    }
    // --shape adds the backbone of the selected equilibrium, ending at the reported tip.
    let o = bin()
        .args(["solve", repo("scenes/long-cannula.toml").to_str().unwrap(), "--format", "json", "--shape"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = &v["steps"][70]["models"][1];
    let pos = m["shape"]["position_m"].as_array().unwrap();
    let tip = &m["equilibria"][m["selected"].as_u64().unwrap() as usize]["tip_m"];
    assert_eq!(pos.last().unwrap(), tip);
    assert_eq!(m["shape"]["s_m"].as_array().unwrap().len(), pos.len());
    assert_eq!(m["shape"]["psi_rad"].as_array().unwrap().len(), 2);
    // CSV and table formats work too.
    for f in ["csv", "table"] {
        let o =
            bin().args(["solve", repo("scenes/three-tube.toml").to_str().unwrap(), "--format", f]).output().unwrap();
        assert!(o.status.success() && !o.stdout.is_empty());
    }
}

#[test]
fn scenes_lists_the_embedded_scenes() {
    let o = bin().arg("scenes").output().unwrap();
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    for (name, _) in cannula::scene::EMBEDDED {
        assert!(s.contains(name));
    }
    assert!(s.contains("[default]"));
}

#[test]
fn list_branch_changes_agree_with_a_sweep_between_the_entries() {
    use cannula::core::sweep::{ramp, Continuation, Input};
    use cannula::core::ModelKind;
    let sc = cannula::scene::parse(&std::fs::read_to_string(repo("scenes/full-overlap.toml")).unwrap()).unwrap();
    let run = cannula::scene::run(&sc, None, &|_, _| {}).unwrap();
    let bt: Vec<usize> =
        run.branch_changes.iter().filter(|(_, m)| *m == ModelKind::BendingTorsion).map(|(k, _)| *k).collect();
    assert_eq!(bt, vec![14], "the bending-torsion branch of the 0°…260° entries ends before 280°");
    // Independent: sweep the wire from the 260° entry's equilibrium to 280°: exactly one snap.
    let cont = Continuation::default();
    let (a, b) = (run.steps[13].config.alpha[1], run.steps[14].config.alpha[1]);
    let start = run.steps[13].models[2].selected().clone();
    let base = run.steps[13].config.clone();
    // The closed form's equilibrium has no Jacobian: re-solve it numerically as the start.
    let start = {
        let prob = cannula::core::Problem::new(&sc.robot, &base).unwrap();
        cont.solver.solve_from(&prob, &start.tip_angles)
    };
    let sw = cont.sweep(&sc.robot, &base, Input::Alpha(1), &ramp(a, b, 0.5f64.to_radians(), false), start).unwrap();
    assert_eq!(sw.snaps.len(), 1);
    assert!(sw.snaps[0].at > a && sw.snaps[0].at < b);
    // And no sweep between earlier entries snaps (spot check 240° → 260°).
    let base = run.steps[12].config.clone();
    let prob = cannula::core::Problem::new(&sc.robot, &base).unwrap();
    let start = cont.solver.solve_from(&prob, &run.steps[12].models[2].selected().tip_angles);
    let sw = cont
        .sweep(
            &sc.robot,
            &base,
            Input::Alpha(1),
            &ramp(run.steps[12].config.alpha[1], a, 0.5f64.to_radians(), false),
            start,
        )
        .unwrap();
    assert!(sw.snaps.is_empty());
}

/// Every chunk of the blueprint store.
fn read_blueprint(path: &Path) -> Vec<Chunk> {
    let file = std::fs::File::open(path).unwrap();
    DecoderApp::decode_eager(BufReader::new(file))
        .unwrap()
        .filter_map(|m| match m.unwrap() {
            LogMsg::ArrowMsg(store, a) if store.is_blueprint() => Some(Chunk::from_arrow_msg(&a).unwrap()),
            _ => None,
        })
        .collect()
}

/// The layout: the camera looks at the robot from outside it, and the profile, hysteresis and
/// event views exist with the right origins.
#[test]
fn the_layout_frames_the_robot_and_has_every_view() {
    use rerun::external::re_sdk_types::blueprint::archetypes::{EyeControls3D, ViewBlueprint};
    use rerun::external::re_sdk_types::blueprint::components::{ViewClass, ViewOrigin};
    let dir = scratch("layout");
    let out = dir.join("snap.rrd");
    let o = bin().args(["render", "snap-sweep", "-o"]).arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bp = read_blueprint(&out);
    let view3d = format!("/view/{}", cannula::recording::blueprint::id(cannula::recording::blueprint::VIEW_3D));
    let eye = bp
        .iter()
        .rev()
        .find(|c| c.entity_path().to_string() == format!("{view3d}/EyeControls3D"))
        .expect("the 3D view has a camera");
    let pos: rerun::components::Position3D =
        eye.component_mono(EyeControls3D::descriptor_position().component, 0).unwrap().unwrap();
    let target: rerun::components::Position3D =
        eye.component_mono(EyeControls3D::descriptor_look_target().component, 0).unwrap().unwrap();
    // The solver's tips over the sweep: the target is among them, the eye outside their box.
    let scene = cannula::scene::parse(cannula::scene::embedded("snap-sweep").unwrap()).unwrap();
    let run = cannula::scene::run(&scene, None, &|_, _| {}).unwrap();
    let (mut lo, mut hi) = ([0.0f64; 3], [0.0f64; 3]);
    for st in &run.steps {
        for sol in &st.models {
            for p in &sol.selected().shape.position {
                for i in 0..3 {
                    lo[i] = lo[i].min(p[i]);
                    hi[i] = hi[i].max(p[i]);
                }
            }
        }
    }
    let t = target.0 .0;
    let e = pos.0 .0;
    for i in 0..3 {
        assert!(
            (t[i] as f64) >= lo[i] - 1e-6 && (t[i] as f64) <= hi[i] + 1e-6,
            "look target {t:?} outside {lo:?}..{hi:?}"
        );
    }
    let r = (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt() / 2.0;
    let d = (0..3).map(|i| (e[i] as f64 - t[i] as f64).powi(2)).sum::<f64>().sqrt();
    assert!(d > r && d < 4.0 * r, "eye {d} m from the target, robot radius {r} m");
    // Views by class and origin.
    let mut views: Vec<(String, String)> = Vec::new();
    for c in &bp {
        let class: Option<ViewClass> =
            c.component_mono(ViewBlueprint::descriptor_class_identifier().component, 0).and_then(|r| r.ok());
        let origin: Option<ViewOrigin> =
            c.component_mono(ViewBlueprint::descriptor_space_origin().component, 0).and_then(|r| r.ok());
        if let (Some(class), Some(origin)) = (class, origin) {
            views.push((class.0.to_string(), origin.0.to_string()));
        }
    }
    for (class, origin) in [
        ("2D", "/profiles/phi_deg"),
        ("2D", "/profiles/theta_deg"),
        ("2D", "/profiles/psi_deg"),
        ("2D", "/profiles/curvature_per_m"),
        ("2D", "/hysteresis"),
        ("TextLog", "/events"),
        ("2D", "/key"),
        ("TimeSeries", "/plots/tip_x_mm"),
        ("TimeSeries", "/plots/snap_energy_j"),
    ] {
        assert!(
            views.iter().any(|(c, o)| c == class && o.trim_start_matches('/') == origin.trim_start_matches('/')),
            "no {class} view of {origin}: {views:?}"
        );
    }
}

/// The φ(s) profile logged for the last step is the solver's φ(s) at the logged s, and the snap
/// markers are cleared the step after their snap.
#[test]
fn profiles_hold_the_solvers_phi_and_snap_markers_are_cleared() {
    let dir = scratch("profile");
    let out = dir.join("snap.rrd");
    let o = bin().args(["render", "snap-sweep", "-o"]).arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (chunks, _) = read_chunks(&out);
    let scene = cannula::scene::parse(cannula::scene::embedded("snap-sweep").unwrap()).unwrap();
    let run = cannula::scene::run(&scene, None, &|_, _| {}).unwrap();
    let charts = cannula::recording::profile_charts(&scene);
    let chart = &charts.iter().find(|c| c.0 == "phi_deg").unwrap().2;
    // The bending + torsion φ strips at one step (here the last one), mapped back to (s, φ).
    let tl = rerun::TimelineName::try_new("step").unwrap();
    let id = rerun::LineStrips2D::descriptor_strips().component;
    let k = run.steps.len() as i64 - 1;
    let mut logged: Vec<(f64, f64)> = Vec::new();
    for c in entity(&chunks, &paths::profile("phi_deg", "bending_torsion")) {
        let times: Vec<i64> = c.iter_component_indices(tl, id).map(|(t, _)| t.as_i64()).collect();
        for (t, batch) in times.iter().zip(c.iter_component::<rerun::components::LineStrip2D>(id)) {
            if *t == k {
                for strip in batch.iter() {
                    logged.extend(strip.0.iter().map(|p| chart.unmap([p.x(), p.y()])));
                }
            }
        }
    }
    let sh = &run.steps[k as usize].models[1].selected().shape;
    assert!(logged.len() > 50, "{} profile points", logged.len());
    let phi = sh.phi();
    for (s_mm, phi_deg) in logged {
        let j = sh.s.iter().position(|&s| (s * 1e3 - s_mm).abs() < 1e-3).expect("a logged s is a node of the shape");
        let want = phi[j].to_degrees();
        let d = ((phi_deg - want + 540.0).rem_euclid(360.0) - 180.0).abs();
        assert!(d < 1e-3, "φ({s_mm} mm): logged {phi_deg}°, solver {want}°");
    }
    // Snap markers: drawn at each snap's step, cleared at the next.
    assert!(!run.snaps.is_empty());
    let clear = rerun::Clear::descriptor_is_recursive().component;
    let cleared: Vec<i64> = entity(&chunks, paths::SNAP_TIPS)
        .flat_map(|c| c.iter_component_indices(tl, clear).map(|(t, _)| t.as_i64()).collect::<Vec<_>>())
        .collect();
    let shown: Vec<i64> = points(&chunks, paths::SNAP_TIPS, "step").into_iter().map(|(t, _)| t).collect();
    for s in &run.snaps {
        assert!(shown.contains(&(s.step as i64)), "snap at step {} not drawn: {shown:?}", s.step);
        assert!(cleared.contains(&(s.step as i64 + 1)), "snap at step {} not cleared after: {cleared:?}", s.step);
    }
}
