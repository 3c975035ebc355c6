//! `cannula reach`: a target made by `cannula solve` from a scene configuration is reached (the
//! answer solved forward again lands on it), and bad flags are named with their values in the
//! flag's unit, exit 1, nothing on standard output.

use std::process::Command;

fn cannula(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cannula")).args(args).output().unwrap()
}

fn json(o: &std::process::Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn a_solved_tip_is_reached_and_solves_forward_to_the_target() {
    // The three-tube scene's second configuration, bending + torsion: its selected tip.
    let report = json(&cannula(&["solve", "three-tube", "--format", "json"]));
    let step = &report["steps"][1];
    let model = step["models"].as_array().unwrap().iter().find(|m| m["model"] == "bending_torsion").unwrap();
    let eq = &model["equilibria"][model["selected"].as_u64().unwrap() as usize];
    let tip: Vec<f64> = eq["tip_m"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() * 1e3).collect();
    let target = format!("{},{},{}", tip[0], tip[1], tip[2]);
    let strokes = ["outer=-110..-90", "middle=-140..-120", "inner=-160..-140"];
    let mut args = vec!["reach", "three-tube", "--target-mm", &target, "--format", "json"];
    for s in &strokes {
        args.extend(["--stroke-mm", s]);
    }
    let r = json(&cannula(&args));
    let t = &r["targets"][0];
    assert_eq!(t["status"], "reached", "{t}");
    assert!(t["error_mm"].as_f64().unwrap() < 1e-6, "{t}");
    assert!(t["margin"].as_f64().unwrap() >= 0.05 && t["stable"] == true);
    let beta: Vec<f64> = t["beta_mm"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    for (b, (lo, hi)) in beta.iter().zip([(-110.0, -90.0), (-140.0, -120.0), (-160.0, -140.0)]) {
        assert!((lo - 1e-9..=hi + 1e-9).contains(b), "β {b} outside {lo}..{hi}");
    }
    // The solves ran with the integrator and step chosen for the default 1e-10 m, reported; the
    // answer solved forward at the scene's own step (0.25 mm, about 1e-12 m) lands on the target
    // within that accuracy plus reach's 1e-10 m tolerance.
    let solver = &r["solver"];
    assert!(["RK6", "RK8"].contains(&solver["integrator"].as_str().unwrap()), "{solver}");
    assert!(solver["step_mm"].as_f64().unwrap() > 0.25 && solver["estimated_tip_error_m"].as_f64().unwrap() <= 5e-11);
    let alpha: Vec<f64> = t["alpha_deg"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let text = common::scene_text("three-tube");
    let at = format!("[actuation]\nalpha_deg = {alpha:?}\nbeta_mm = {beta:?}\n");
    let d = common::scratch("reach-forward");
    let scene = d.join("answer.toml");
    std::fs::write(&scene, format!("{}{at}", &text[..text.find("[actuation]").unwrap()])).unwrap();
    let forward = solved_tips(scene.to_str().unwrap(), 1)[0];
    let miss = (0..3).map(|i| (forward[i] - tip[i]).powi(2)).sum::<f64>().sqrt() * 1e-3;
    assert!(miss < 2e-10, "the answer solved forward misses the target by {miss:e} m");
}

#[test]
fn bad_flags_are_named_and_print_nothing() {
    for (args, want) in [
        (vec!["--target-mm", "0,nan,90"], "--target-mm = \"0,nan,90\": y = NaN mm: must be finite"),
        (vec!["--target-mm", "0,90"], "expected three numbers x,y,z [mm]"),
        (vec!["--target-mm", "0,0,90", "--margin", "-0.1"], "--margin = -0.1: must lie in [0, 1)"),
        (
            vec!["--target-mm", "0,0,90", "--stroke-mm", "middle=-125..-120", "--stroke-mm", "inner=-200..-190"],
            "no actuator position satisfies the strokes",
        ),
        (vec!["--target-mm", "-5,0,90", "--weight-mm-per-deg", "-1"], "--weight-mm-per-deg = -1"),
        (vec!["--target-mm", "0,0,90", "--stroke-mm", "outer=-110..5"], "in front of the constraint plate"),
        (vec!["--target-mm", "0,0,90", "--stroke-mm", "nosuch=-1..0"], "no tube \"nosuch\""),
        (vec!["--target-mm", "0,0,90", "--direction", "0,0,0"], "--direction"),
    ] {
        let o = cannula(&[&["reach", "three-tube"][..], &args].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(o.stdout.is_empty());
    }
}

mod common;

/// The selected bending-and-torsion tips of the first `count` steps of `cannula solve SCENE`.
fn solved_tips(scene: &str, count: usize) -> Vec<[f64; 3]> {
    let report = json(&cannula(&["solve", scene, "--format", "json"]));
    report["steps"].as_array().unwrap()[..count]
        .iter()
        .map(|st| {
            let m = st["models"].as_array().unwrap().iter().find(|m| m["model"] == "bending_torsion").unwrap();
            let e = &m["equilibria"][m["selected"].as_u64().unwrap() as usize];
            let t: Vec<f64> = e["tip_m"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() * 1e3).collect();
            [t[0], t[1], t[2]]
        })
        .collect()
}

/// A target CSV in `dir`: the snap-sweep's bending + torsion tips at 0°, 2°, …, 300°.
fn fold_csv(dir: &std::path::Path) -> std::path::PathBuf {
    let csv = dir.join("fold.csv");
    let rows: String =
        solved_tips("snap-sweep", 151).iter().map(|t| format!("{:?},{:?},{:?}\n", t[0], t[1], t[2])).collect();
    std::fs::write(&csv, format!("x_mm,y_mm,z_mm\n{rows}")).unwrap();
    csv
}

#[test]
fn a_path_through_the_fold_stops_at_the_fold() {
    // snap-sweep turns the inner tube by 2° steps; it snaps at 279.55°: targets 0°…278° are
    // followed, 280° is refused (margin).
    let d = common::scratch("reach-path");
    let csv = fold_csv(&d);
    let args = [
        "reach",
        "snap-sweep",
        "--targets",
        csv.to_str().unwrap(),
        "--path",
        "--stroke-mm",
        "outer=-93.5..-93.5",
        "--stroke-mm",
        "inner=-208.5..-208.5",
        "--format",
        "json",
    ];
    let r = json(&cannula(&args));
    let followed = r["followed"].as_array().unwrap();
    assert_eq!(followed.len(), 140, "{}", r["stopped"]);
    assert_eq!(r["stopped"]["target"], 140);
    assert_eq!(r["stopped"]["reason"], "margin");
    for s in followed {
        assert!(s["error_mm"].as_f64().unwrap() < 1e-6 && s["margin"].as_f64().unwrap() >= 0.05, "{s}");
    }
    // The fold it meets, located: the inner tube 279.55° ahead of the outer one (the sweep's
    // snap), stable with a margin near 0.
    let fold = &r["stopped"]["fold"];
    let a: Vec<f64> = fold["alpha_deg"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!((a[1] - a[0] - 279.55).abs() < 0.02, "{fold}");
    let m = fold["margin"].as_f64().unwrap();
    assert!((0.0..0.02).contains(&m), "{fold}");
}

#[test]
fn a_bad_target_file_names_the_file_row_and_column() {
    let d = common::scratch("reach-csv");
    for (name, text, want) in [
        ("nan.csv", "x_mm,y_mm,z_mm\n0,0,90\n0,nan,90\n", "row 3: y_mm = NaN mm: must be finite"),
        ("word.csv", "x_mm,y_mm,z_mm\n0,zero,90\n", "row 2: y_mm = \"zero\" is not a number [mm]"),
        ("header.csv", "x,y,z\n0,0,90\n", "must name x_mm, y_mm and z_mm"),
        ("short.csv", "x_mm,y_mm,z_mm\n0,0\n", "row 2: no z_mm (column 3)"),
        ("dir.csv", "x_mm,y_mm,z_mm,dir_x\n0,0,90,1\n", "give all three or none"),
        ("empty.csv", "x_mm,y_mm,z_mm\n", "no targets below the header"),
    ] {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        let o = cannula(&["reach", "three-tube", "--targets", p.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(err.contains(p.to_str().unwrap()) && err.contains(want), "{name}: {err}");
        assert!(o.stdout.is_empty());
    }
    let o = cannula(&["reach", "three-tube", "--targets", d.join("missing.csv").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.csv: cannot read the target file"));
}

/// The recording's rows of `path` on `timeline` (one per logged step).
fn rows(chunks: &[rerun::log::Chunk], path: &str, timeline: &str) -> usize {
    let tl = rerun::TimelineName::try_new(timeline).unwrap();
    common::rrd::entity(chunks, path).filter_map(|c| c.timelines().get(&tl).map(|t| t.num_rows())).sum()
}

#[test]
fn a_scene_polyline_is_walked_at_its_speed_and_recorded() {
    // timclab-line: 28.28 mm walked at 20 mm/s, 40 Hz: targets 0.5 mm apart, 58 with the end.
    let d = common::scratch("reach-line");
    let out = d.join("line.rrd");
    let scene = common::repo("scenes/timclab-line.toml");
    let r = json(&cannula(&["reach", scene.to_str().unwrap(), "--format", "json", "-o", out.to_str().unwrap()]));
    assert!(r["stopped"].is_null(), "{}", r["stopped"]);
    let followed = r["followed"].as_array().unwrap();
    assert_eq!(followed.len(), 58);
    let at = |k: usize| -> Vec<f64> {
        followed[k]["target_mm"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
    };
    for k in 1..57 {
        let step: f64 = (0..3).map(|i| (at(k)[i] - at(k - 1)[i]).powi(2)).sum::<f64>().sqrt();
        assert!((step - 0.5).abs() < 1e-9, "target {k}: {step} mm from the last");
    }
    assert!((at(57)[0] - 20.0).abs() < 1e-12 && (at(57)[1] + 13.582258).abs() < 1e-12);
    for s in followed {
        // Every target reached to 1e-10 m on a stable branch (the first is the tip where the robot is).
        assert!(s["error_mm"].as_f64().unwrap() <= 1e-7 && s["margin"].as_f64().unwrap() >= 0.05, "{s}");
    }
    let (chunks, _) = common::rrd::read_chunks(&out);
    use cannula::recording::reach::{ERROR_PLOT, MARGIN_PLOT, TARGET, TARGETS};
    let all = common::rrd::entity(&chunks, TARGETS)
        .flat_map(|c| {
            c.iter_component::<rerun::components::Position3D>(rerun::Points3D::descriptor_positions().component)
        })
        .map(|b| b.len())
        .sum::<usize>();
    assert_eq!(all, 58, "every target drawn");
    for p in
        [ERROR_PLOT, MARGIN_PLOT, TARGET, &cannula::recording::paths::backbone(cannula_core::ModelKind::BendingTorsion)]
    {
        assert_eq!(rows(&chunks, p, "target"), 58, "{p}");
    }
    // The walk's clock: the last target 28.28 mm / 20 mm/s = 1.414 s after the first.
    let tl = rerun::TimelineName::try_new("time").unwrap();
    let last = common::rrd::entity(&chunks, TARGET)
        .filter_map(|c| c.timelines().get(&tl).map(|t| t.times_raw().iter().copied().max().unwrap()))
        .max()
        .unwrap();
    assert!((last as f64 * 1e-9 - 20f64.hypot(20.0) / 20.0).abs() < 1e-6, "{last} ns");
}

#[test]
fn one_resolved_rate_step_per_target_tracks_the_line_to_second_order() {
    // 0.5 mm between targets: one step leaves tens of µm, two steps square that.
    let scene = common::repo("scenes/timclab-line.toml");
    let worst = |k: &str| -> f64 {
        let r = json(&cannula(&["reach", scene.to_str().unwrap(), "--format", "json", "--steps-per-target", k]));
        assert!(r["stopped"].is_null(), "{k}: {}", r["stopped"]);
        let f = r["followed"].as_array().unwrap();
        assert_eq!(f.len(), 58);
        f.iter().map(|s| s["error_mm"].as_f64().unwrap()).fold(0.0, f64::max)
    };
    let (one, two) = (worst("1"), worst("2"));
    assert!(one < 0.1 && one > 1e-4 && two < 1e-2 * one, "{one:.2e}, {two:.2e} mm");
    let o = cannula(&["reach", scene.to_str().unwrap(), "--steps-per-target", "0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--steps-per-target = 0: must be at least 1"));
}

#[test]
fn a_path_that_stops_at_a_fold_is_an_event_in_the_recording() {
    let d = common::scratch("reach-fold-rrd");
    let csv = fold_csv(&d);
    let out = d.join("fold.rrd");
    let o =
        cannula(&["reach", "snap-sweep", "--targets", csv.to_str().unwrap(), "--path", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (chunks, _) = common::rrd::read_chunks(&out);
    let texts: Vec<String> = common::rrd::entity(&chunks, cannula::recording::paths::EVENTS)
        .flat_map(|c| c.iter_component::<rerun::components::Text>(rerun::TextLog::descriptor_text().component))
        .flat_map(|b| b.iter().map(|t| t.to_string()).collect::<Vec<_>>())
        .collect();
    assert!(texts.iter().any(|t| t.starts_with("path stops at target 140 (margin)")), "{texts:?}");
    // The fold it meets: in the event, and its tip drawn at the step where the path stops.
    assert!(texts.iter().any(|t| t.contains("; the fold at α = [")), "{texts:?}");
    assert_eq!(rows(&chunks, cannula::recording::reach::FOLD, "target"), 1);
    // 140 followed targets and the closest state toward the 141st.
    assert_eq!(rows(&chunks, cannula::recording::reach::TARGET, "target"), 141);
    assert_eq!(rows(&chunks, cannula::recording::reach::ERROR_PLOT, "target"), 140);
    // The output may not replace the target file.
    let o =
        cannula(&["reach", "snap-sweep", "--targets", csv.to_str().unwrap(), "--path", "-o", csv.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--targets"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read_to_string(&csv).unwrap().starts_with("x_mm,y_mm,z_mm\n"));
}

#[test]
fn a_bad_targets_section_names_the_key_and_value() {
    let d = common::scratch("reach-scene");
    let base = common::scene_text("three-tube");
    std::fs::write(d.join("bad.csv"), "x_mm,y_mm,z_mm\n0,oops,90\n").unwrap();
    for (section, want) in [
        ("positions_mm = [[0.0, nan, 90.0]]", "targets.positions_mm[0][1] = NaN: must be finite"),
        ("positions_mm = [[0.0, 90.0]]", "targets.positions_mm[0]: has 2 numbers, expected three"),
        ("positions_mm = []", "targets.positions_mm: lists no point"),
        ("positions_mm = [[0.0, 0.0, 90.0]]\npolyline_mm = [[0.0, 0.0, 90.0]]", "give exactly one of"),
        ("polyline_mm = [[0.0, 0.0, 90.0], [10.0, 0.0, 90.0]]", "targets.speed_mm_per_s: missing"),
        (
            "polyline_mm = [[0.0, 0.0, 90.0], [10.0, 0.0, 90.0]]\nspeed_mm_per_s = 0.001\nrate_hz = 1000.0",
            "more than limits.max_configurations = 10000",
        ),
        (
            "polyline_mm = [[0.0, 0.0, 90.0], [1.0, 0.0, 90.0]]\nspeed_mm_per_s = 1.0\nrate_hz = 0.0",
            "targets.rate_hz = 0: must be positive",
        ),
        ("polyline_mm = [[0.0, 0.0, 90.0]]\nspeed_mm_per_s = 1.0", "targets.polyline_mm: needs at least two points"),
        ("positions_mm = [[0.0, 0.0, 90.0]]\nmargin = -0.1", "targets.margin = -0.1: must lie in [0, 1)"),
        ("positions_mm = [[0.0, 0.0, 90.0]]\ndirection = [0.0, 0.0, 0.0]", "targets.direction: must not be zero"),
        (
            "positions_mm = [[0.0, 0.0, 90.0]]\nspeed_mm_per_s = 1.0",
            "speed_mm_per_s and rate_hz belong to a polyline_mm",
        ),
        ("file = \"missing.csv\"", "targets.file = missing.csv"),
        ("file = \"bad.csv\"", "targets.file = bad.csv: row 2: y_mm = \"oops\" is not a number [mm]"),
    ] {
        let path = d.join("scene.toml");
        std::fs::write(&path, format!("{base}\n[targets]\n{section}\n")).unwrap();
        let o = cannula(&["reach", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{section}: {err}");
        assert!(err.contains(want), "{section}: {err}");
        assert!(o.stdout.is_empty());
    }
    let o = cannula(&["reach", "three-tube"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no targets"));
}
