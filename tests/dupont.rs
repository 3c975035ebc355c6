//! The measured three-tube data set in ../shared/data/dupont-ctr-em (not part of the repository).
//! Every test skips with a message when the folder is absent.

use cannula::core::models::bending_torsion::ShootingSolver;
use cannula::core::ModelKind;
use cannula::core::Problem;
use cannula::measurement::{calibrate, input_model::InputModel, markers, markers::Marker, rows};
use cannula::report;
use cannula::scene::{self, Scene};
use std::path::PathBuf;

mod common;

/// The solver the tests' fits use: the scenes' (RK4) at 1 mm.
fn fit_solver() -> ShootingSolver {
    ShootingSolver { max_step: 1e-3, ..cannula::core::SolveOptions::default().solver }
}

fn data_dir() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/dupont-ctr-em");
    if d.join("measured.csv").exists() {
        Some(d)
    } else {
        eprintln!("SKIPPED: {} is absent (the measured data set is not shipped with the repository)", d.display());
        None
    }
}

fn load(dir: &std::path::Path) -> (Scene, Vec<Marker>) {
    let sc =
        scene::parse(&std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/dupont-em.toml")).unwrap())
            .unwrap();
    let m = sc.markers.as_ref().unwrap();
    let text = std::fs::read_to_string(dir.join("measured.csv")).unwrap();
    let markers = markers::parse(&text, "measured.csv", &m.columns, &sc.robot, m.rows.as_deref(), 100_000).unwrap();
    (sc, markers)
}

#[test]
fn reproduces_the_reference_solver_on_every_row() {
    let Some(dir) = data_dir() else { return };
    let (sc, markers) = load(&dir);
    let reference = std::fs::read_to_string(dir.join("reference_nominal.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(reference.as_bytes());
    let h: Vec<String> = rdr.headers().unwrap().iter().map(|s| s.to_string()).collect();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let rows: Vec<Vec<f64>> = rdr.records().map(|r| r.unwrap().iter().map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), markers.len());
    let solver = ShootingSolver { max_step: 1e-3, ..Default::default() };
    let mut prev: Option<Vec<f64>> = None;
    let (mut worst_tip, mut worst_tan, mut worst_ang, mut worst_tau) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (k, (m, r)) in markers.iter().zip(&rows).enumerate() {
        assert_eq!(r[col("row")] as usize, m.row);
        let prob = Problem::new(&sc.robot, &m.config).unwrap();
        let guess = prev.clone().unwrap_or_else(|| m.config.alpha.clone());
        let mut e = solver.solve_from(&prob, &guess);
        if !(e.convergence.converged && e.stability.stable) {
            e = solver.solve_from(&prob, &m.config.alpha);
        }
        assert!(e.convergence.converged && e.stability.stable, "row {k}: {:?}", e.convergence);
        prev = Some(e.tip_angles.clone());
        let tip = e.shape.tip_position() * 1e3;
        let d = (tip - nalgebra::Vector3::new(r[col("px")], r[col("py")], r[col("pz")])).norm();
        let t = e.shape.tip_frame().column(2).into_owned();
        let dt = (t - nalgebra::Vector3::new(r[col("tx")], r[col("ty")], r[col("tz")])).amax();
        worst_tip = worst_tip.max(d);
        worst_tan = worst_tan.max(dt);
        for i in 0..3 {
            let da = e.tip_angles[i] - r[col(&format!("theta{}_tip", i + 1))];
            let da = da - (da / std::f64::consts::TAU).round() * std::f64::consts::TAU;
            worst_ang = worst_ang.max(da.abs());
            worst_tau = worst_tau.max((e.base_twist_rate[i] * 1e-3 - r[col(&format!("tau{}_0", i + 1))]).abs());
        }
    }
    eprintln!("reference: worst tip {worst_tip:.2e} mm, tangent {worst_tan:.2e}, tip angle {worst_ang:.2e} rad, τ(0) {worst_tau:.2e} /mm");
    assert!(worst_tip < 1e-5, "tip differs by {worst_tip} mm");
    assert!(worst_tan < 1e-6, "tangent differs by {worst_tan}");
    assert!(worst_ang < 1e-6, "tube tip angle differs by {worst_ang} rad");
    assert!(worst_tau < 1e-8, "τ(0) differs by {worst_tau} /mm");
}

#[test]
fn nominal_errors_match_the_data_readme_and_models_rank_as_in_the_seed() {
    let Some(dir) = data_dir() else { return };
    let (sc, markers) = load(&dir);
    let run = scene::run(&sc, Some(markers), &|_, _| {}).unwrap();
    let rep = report::report(&sc, &run, false);
    let by = |m: ModelKind| rep.marker_summary.iter().find(|s| s.model == m).unwrap();
    let bt = by(ModelKind::BendingTorsion);
    let bo = by(ModelKind::BendingOnly);
    let tt = by(ModelKind::TransmissionTorsion);
    eprintln!(
        "mean raw tip error: bending-only {:.2} mm, transmission {:.2} mm, bending+torsion {:.2} mm",
        bo.tip_error_mm.mean, tt.tip_error_mm.mean, bt.tip_error_mm.mean
    );
    assert_eq!(bt.rows, 870);
    // README section 8: 5.32–5.40 mm mean raw for the converged nominal model.
    assert!(bt.tip_error_mm.mean > 5.3 && bt.tip_error_mm.mean < 5.45, "{}", bt.tip_error_mm.mean);
    let reg = bt.registration.as_ref().unwrap();
    assert!(reg.angle_deg > 2.0 && reg.angle_deg < 4.5, "registration {}°", reg.angle_deg);
    assert!(reg.test_registered.tip_mm.mean < reg.test_raw.tip_mm.mean);
    // A chosen registration subset: fit on the first half, test on the second.
    let mut halves = sc.clone();
    halves.markers.as_mut().unwrap().registration_rows = Some(markers::RowSelection::Range(0, 435));
    let rep_half = report::report(&halves, &run, false);
    let r = rep_half
        .marker_summary
        .iter()
        .find(|s| s.model == ModelKind::BendingTorsion)
        .unwrap()
        .registration
        .as_ref()
        .unwrap();
    assert_eq!((r.train_rows, r.test_rows), (435, 435));
    assert!(r.train_registered.tip_mm.mean < bt.tip_error_mm.mean);
    // The seed's qualitative claim: torsion-aware models beat the torsionally rigid one.
    assert!(bo.tip_error_mm.mean > bt.tip_error_mm.mean && bo.tip_error_mm.mean > tt.tip_error_mm.mean);
}

#[test]
fn a_fit_on_training_rows_improves_the_test_rows() {
    let Some(dir) = data_dir() else { return };
    let (sc, markers) = load(&dir);
    let (train, test) = rows::default_split(markers.len());
    assert!(train.iter().all(|t| !test.contains(t)));
    let params = ["ratio", "stiffness:tube3", "kappa:tube3"]
        .iter()
        .map(|p| calibrate::Param::parse(p, &sc.robot).unwrap())
        .collect();
    let spec = calibrate::FitSpec {
        params,
        train: train.clone(),
        test: test.clone(),
        register: false,
        solver: fit_solver(),
        orientation_weight: 0.0,
    };
    let out = calibrate::fit(&sc.robot, &InputModel::none(3), &markers, &spec).unwrap();
    eprintln!(
        "test raw mean {:.3} → {:.3} mm; fitted {:?} ± {:?}",
        out.before.test_raw.tip_mm.mean, out.after.test_raw.tip_mm.mean, out.fitted, out.std_error
    );
    assert!(out.after.test_raw.tip_mm.mean < out.before.test_raw.tip_mm.mean - 0.3);
    assert!(out.std_error.iter().all(|s| s.is_finite() && *s > 0.0));
    // The data README's F1 fit wants a torsionally stiffer robot (EI/GJ < 1, i.e. "ν < 0") and a
    // softer tube 3; asked for ν itself, the fit keeps it admissible, pinned at 0, and says so.
    assert!(out.fitted[0] < 1.0 && out.fitted[1] < 0.2857);
    let params = ["nu", "stiffness:tube3", "kappa:tube3"]
        .iter()
        .map(|p| calibrate::Param::parse(p, &sc.robot).unwrap())
        .collect();
    let spec =
        calibrate::FitSpec { params, train, test, register: false, solver: fit_solver(), orientation_weight: 0.0 };
    let nu = calibrate::fit(&sc.robot, &InputModel::none(3), &markers, &spec).unwrap();
    assert!(nu.fitted[0] >= 0.0 && nu.fitted[0] < 1e-6, "ν = {}", nu.fitted[0]);
    assert!(nu.warnings.iter().any(|w| w.starts_with("nu") && w.contains("pinned")), "{:?}", nu.warnings);
}

#[test]
fn the_direction_dependent_lag_helps_on_the_test_rows() {
    let Some(dir) = data_dir() else { return };
    let (sc, markers) = load(&dir);
    let (train, test) = rows::default_split(markers.len());
    let params = vec![calibrate::Param::parse("lag:tube2", &sc.robot).unwrap()];
    let spec =
        calibrate::FitSpec { params, train, test, register: true, solver: fit_solver(), orientation_weight: 0.0 };
    let out = calibrate::fit(&sc.robot, &InputModel::none(3), &markers, &spec).unwrap();
    eprintln!(
        "lag h2 = {:.4} rad; test (training registration) {:.3} → {:.3} mm",
        out.fitted[0], out.before.test_registered.tip_mm.mean, out.after.test_registered.tip_mm.mean
    );
    assert!(out.fitted[0] > 0.03 && out.fitted[0] < 0.2, "h2 = {}", out.fitted[0]);
    assert!(out.after.test_registered.tip_mm.mean < out.before.test_registered.tip_mm.mean - 0.3);
}

/// The drag of the outer tube by the middle one's rotation (friction into a compliant mount):
/// positive (tube 1 turns *with* tube 2; the opposite sign would pin it at 0) and worth more than
/// 0.2 mm on the test rows on top of tube 2's backlash.
/// A fit of the comma-separated parameters `names` with the registration in the loop.
fn fit_registered(
    sc: &Scene,
    markers: &[Marker],
    names: &str,
    split: &(Vec<usize>, Vec<usize>),
    solver: ShootingSolver,
) -> calibrate::FitOutcome {
    let spec = calibrate::FitSpec::registered(names, &sc.robot, split.clone(), solver).unwrap();
    calibrate::fit(&sc.robot, &InputModel::none(3), markers, &spec).unwrap()
}

#[test]
fn the_outer_tube_drag_helps_on_the_test_rows() {
    let Some(dir) = data_dir() else { return };
    let (sc, markers) = load(&dir);
    let split = rows::default_split(markers.len());
    let play = fit_registered(&sc, &markers, "play:tube2", &split, fit_solver());
    let drag = fit_registered(&sc, &markers, "play:tube2,drag:tube1", &split, fit_solver());
    let (a, b) = (play.after.test_registered.tip_mm.mean, drag.after.test_registered.tip_mm.mean);
    eprintln!("test rows: play {a:.3} mm, play + drag {b:.3} mm; fitted {:?} ± {:?}", drag.fitted, drag.std_error);
    assert!(drag.fitted[1] > 0.02 && drag.fitted[1] < 0.15, "drag {} rad", drag.fitted[1]);
    assert!(drag.std_error[1] < 0.3 * drag.fitted[1], "drag determined by the rows");
    assert!(b < a - 0.2, "the drag is worth {:.3} mm on the test rows", a - b);
    assert!(drag.warnings.is_empty(), "{:?}", drag.warnings);
}

/// `cannula solve` on a calibrated scene: the bending + torsion model's mean tip error on its
/// test rows with its stored registration \[mm\].
fn solved_test_error(scene: &std::path::Path) -> f64 {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(["solve", scene.to_str().unwrap(), "--format", "json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let bt = s["marker_summary"].as_array().unwrap().iter().find(|m| m["model"] == "bending_torsion").unwrap();
    bt["registration"]["test_raw"]["tip_mm"]["mean"].as_f64().unwrap()
}

#[test]
fn fit_command_writes_a_calibrated_scene_that_loads() {
    let Some(_) = data_dir() else { return };
    let dir = common::scratch("fit");
    let out = dir.join("calibrated.toml");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/dupont-em.toml");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args([
            "fit",
            scene,
            "--params",
            "lag:tube2,drag:tube1,curved_length:tube3",
            "--register",
            "--format",
            "json",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        v["after"]["test_registered"]["tip_mm"]["mean"].as_f64().unwrap()
            < v["before"]["test_registered"]["tip_mm"]["mean"].as_f64().unwrap()
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let cal = scene::parse(&text).unwrap();
    let lag = cal.markers.as_ref().unwrap().input.alpha_lag[1];
    assert!((lag - v["fitted"][0].as_f64().unwrap()).abs() < 1e-9, "lag {lag} written back");
    let drag = cal.markers.as_ref().unwrap().input.alpha_drag[0];
    assert!((drag - v["fitted"][1].as_f64().unwrap()).abs() < 1e-9, "drag {drag} written back");
    let t3 = &cal.robot.tubes()[2];
    assert!((t3.curved_length - v["fitted"][2].as_f64().unwrap()).abs() < 1e-12, "curved length written back");
    assert!((t3.curved_length + t3.straight_length - 0.2703938).abs() < 1e-6, "at the tube's length");
    // The calibrated scene solves and reproduces the fit's test errors: the registration and
    // the row split are in it.
    let solved = solved_test_error(&out);
    let fitted = v["after"]["test_registered"]["tip_mm"]["mean"].as_f64().unwrap();
    assert!((solved - fitted).abs() < 1e-9, "solve gives {solved} mm on the test rows, the fit reported {fitted} mm");
    assert!(cal.markers.as_ref().unwrap().registration.is_some());
    assert!(!text.contains("poisson_ratio"), "explicit stiffnesses replace the material constants");
    // A user's split: train on the first half of the trajectory, test on the second.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(["fit", scene, "--params", "lag:tube2", "--register", "--format", "json", "--train", "0..435"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["train_row_indices"].as_array().unwrap().len(), 435);
    assert_eq!(v["test_row_indices"].as_array().unwrap().len(), 435);
    assert_eq!(v["test_row_indices"][0], 435);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(["fit", scene, "--params", "lag:tube2,lag:tube2"])
        .output()
        .unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("twice"));
    // Tube 1 is curved over its whole length: at a fixed length its curve cannot move.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(["fit", scene, "--params", "curved_length:tube1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("curved_length:tube1") && err.contains("whole length"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tip_roll_matches_the_data_readme_and_orientation_can_join_the_fit() {
    let Some(_) = data_dir() else { return };
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/dupont-em.toml");
    let run = |args: &[&str]| -> serde_json::Value {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_cannula")).args(args).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let v = run(&["solve", scene, "--format", "json"]);
    let by =
        |model: &str| v["marker_summary"].as_array().unwrap().iter().find(|m| m["model"] == model).unwrap().clone();
    let (bt, bo) = (by("bending_torsion"), by("bending_only"));
    // The data README (section 5): the sensor's y axis sits ~55° (circular mean 55.3°) from
    // tube 3's material frame, and torsion explains the roll better than rigid tubes.
    let mount = bt["roll_mount_deg"].as_f64().unwrap();
    assert!((mount - 55.3).abs() < 1.5, "mounting roll {mount}°");
    let roll = |m: &serde_json::Value| m["roll_error_deg"]["mean"].as_f64().unwrap();
    assert!(roll(&bt) < roll(&bo), "roll error: bending + torsion {} vs bending-only {}", roll(&bt), roll(&bo));
    assert!(bt["orientation_error_deg"]["mean"].as_f64().unwrap() >= bt["tangent_error_deg"]["mean"].as_f64().unwrap());
    // Orientation in the residual (mm per degree) lowers the test rows' tangent error.
    let tangent = |w: &str| {
        let f = run(&[
            "fit",
            scene,
            "--params",
            "ratio,stiffness:tube3,kappa:tube1,kappa:tube2,kappa:tube3,lag:tube2",
            "--register",
            "--format",
            "json",
            "--orientation-weight",
            w,
        ]);
        // The test rows are judged with the training rows' mounting roll, not one of their own.
        let mount = |set: &str| f["after"][set]["roll_mount_deg"].as_f64().unwrap();
        assert_eq!(mount("test_registered"), mount("train_registered"));
        assert_eq!(mount("test_raw"), mount("train_raw"));
        f["after"]["test_registered"]["tangent_deg"]["mean"].as_f64().unwrap()
    };
    let (t0, t1) = (tangent("0"), tangent("0.3"));
    assert!(t1 < t0 - 0.3, "test tangent error {t0}° without, {t1}° with orientation in the fit");
}

/// Issue 23, item 7: the onset width of tube 3's curve and the tracker's latency behind the
/// encoders take the best fit below 1.0 % of the robot's length on the rows that come after
/// every training row (first half → second half) and on the reverse split, where the fit
/// without them stays above (1.12 %, 1.17 %). Both are determined by the rows (standard error
/// below a fifth of the value) and physical (a smoothed end of about 10 mm, some 50 ms).
#[test]
fn onset_width_and_latency_reach_one_percent_on_both_half_splits() {
    let Some(dir) = data_dir() else { return };
    let (sc, markers) = load(&dir);
    let best =
        "ratio,stiffness:tube3,kappa:tube1,kappa:tube2,kappa:tube3,play:tube2,play:tube3,beta_play:tube3,drag:tube1";
    let (first, second): (Vec<usize>, Vec<usize>) = ((0..435).collect(), (435..870).collect());
    for (train, test) in [(&first, &second), (&second, &first)] {
        // The scene's solver (RK4 at 2 mm), as `cannula fit` runs it.
        let solver = sc.options.shooting();
        let split = (train.clone(), test.clone());
        let run = |names: &str| fit_registered(&sc, &markers, names, &split, solver);
        let without = run(best);
        let with = run(&format!("{best},onset:tube3,latency"));
        let pct = |f: &calibrate::FitOutcome| f.after.test_registered.tip_percent_length.mean;
        let n = with.fitted.len();
        let (onset, latency) = (with.fitted[n - 2], with.fitted[n - 1]);
        eprintln!(
            "train {}..: test {:.3} % → {:.3} % of length; onset {:.2} ± {:.2} mm, latency {:.1} ± {:.1} ms",
            train[0],
            pct(&without),
            pct(&with),
            onset * 1e3,
            with.std_error[n - 2] * 1e3,
            latency * 1e3,
            with.std_error[n - 1] * 1e3
        );
        assert!(pct(&without) > 1.0 && pct(&with) <= 1.0, "{} % → {} %", pct(&without), pct(&with));
        assert!((5e-3..20e-3).contains(&onset) && with.std_error[n - 2] < 0.2 * onset, "onset {onset} m");
        assert!((0.02..0.12).contains(&latency) && with.std_error[n - 1] < 0.2 * latency, "latency {latency} s");
        assert!(with.warnings.is_empty(), "{:?}", with.warnings);
    }
}

/// The calibrated scene carries a fitted onset width, latency, axial drag and a table's knot, and
/// solving it reproduces the fit's test errors.
#[test]
fn calibrated_scene_keeps_onset_latency_axial_drag_and_table_knots() {
    let Some(data) = data_dir() else { return };
    let dir = common::scratch("fit-knots");
    // dupont-em with tube 3's arc written as a three-knot table (the data file by absolute path).
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/dupont-em.toml")).unwrap();
    let arc = "curvature_per_mm = 0.01818181818181818     # 1/55\nprecurvature_angle_deg = 90.0\n";
    assert!(text.contains(arc));
    let (head, tail) = text.split_once(arc).unwrap();
    let (tube3, rest) = tail.split_once("\n[models]").unwrap();
    let table = "[tubes.curvature_table]\ns_mm = [0.0, 43.19689898685966, 86.39379797371932]\nx_per_mm = [0.0, 0.0, 0.0]\ny_per_mm = [0.01818181818181818, 0.01818181818181818, 0.01818181818181818]\n";
    let scene_text = format!("{head}{tube3}\n{table}\n[models]{rest}")
        .replace("../../shared/data/dupont-ctr-em/measured.csv", data.join("measured.csv").to_str().unwrap());
    let scene = dir.join("table.toml");
    std::fs::write(&scene, scene_text).unwrap();
    let out = dir.join("calibrated.toml");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(["fit", scene.to_str().unwrap(), "--params", "knot:tube3:1,onset:tube3,latency,beta_drag:tube2"])
        .args(["--register", "--format", "json", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let fitted: Vec<f64> = v["fitted"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let cal = scene::parse(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let t3 = &cal.robot.tubes()[2];
    let cannula::core::Curve::Table(t) = &t3.curve else { panic!("tube 3 keeps its table") };
    assert!((t.values()[1].y - fitted[0]).abs() < 1e-9, "knot 1 written back: {:?} vs {}", t.values(), fitted[0]);
    assert!((t.values()[0].y - 1.0 / 55e-3).abs() < 1e-9, "the other knots kept");
    assert!((t3.onset_width - fitted[1]).abs() < 1e-12, "onset written back");
    let input = &cal.markers.as_ref().unwrap().input;
    assert!((input.latency - fitted[2]).abs() < 1e-12 && (input.beta_drag[1] - fitted[3]).abs() < 1e-12);
    let solved = solved_test_error(&out);
    let want = v["after"]["test_registered"]["tip_mm"]["mean"].as_f64().unwrap();
    assert!((solved - want).abs() < 1e-9, "solve gives {solved} mm on the test rows, the fit reported {want} mm");
}
