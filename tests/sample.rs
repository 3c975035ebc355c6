//! `cannula sample`: shards together are exactly the whole study (same rows, same numbers),
//! the Parquet files read back with the documented columns, bad flags are named and leave no
//! file, a design study with a recording runs end to end, and the integrator chosen for the
//! accuracy is recorded. Under loads: the rows are the loaded model's equilibria (each solved
//! again by `cannula solve`), the plate's wrench per row, shards and pieces of a grid line the
//! same rows.

use arrow_array::{Array, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::path::Path;
use std::process::Command;

mod common;
use common::scratch as dir;

fn sample(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cannula")).arg("sample").args(args).output().unwrap()
}

fn read(path: &Path) -> Vec<RecordBatch> {
    let f = std::fs::File::open(path).unwrap();
    ParquetRecordBatchReaderBuilder::try_new(f).unwrap().build().unwrap().map(|b| b.unwrap()).collect()
}

fn concat(parts: &[Vec<RecordBatch>]) -> RecordBatch {
    let all: Vec<RecordBatch> = parts.iter().flatten().cloned().collect();
    arrow_select::concat::concat_batches(&all[0].schema(), &all).unwrap()
}

#[test]
fn shards_together_are_the_study() {
    let d = dir("shards");
    let common = ["three-tube", "--count", "60", "--seed", "5", "--beta-span-mm", "5"];
    let whole = d.join("whole.parquet");
    let o = sample(&[&common[..], &["-o", whole.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut parts = Vec::new();
    for k in 0..3 {
        let p = d.join(format!("part-{k}.parquet"));
        let shard = format!("{k}/3");
        let o = sample(&[&common[..], &["--shard", &shard, "-o", p.to_str().unwrap()]].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        parts.push(read(&p));
    }
    let (a, b) = (concat(&[read(&whole)]), concat(&parts));
    assert_eq!(a.num_rows(), 60);
    assert_eq!(a, b, "the three shards differ from the whole study");
    // Documented columns, rows numbered 0..60, stable converged tips in front of the plate.
    let rows = a.column_by_name("row").unwrap().as_any().downcast_ref::<UInt64Array>().unwrap();
    assert!(rows.values().iter().copied().eq(0..60));
    let z = a.column_by_name("tip_z_m").unwrap().as_any().downcast_ref::<Float64Array>().unwrap();
    assert!(z.values().iter().all(|&v| v > 0.0 && v < 0.5));
    let conv = a.column_by_name("converged").unwrap().as_any().downcast_ref::<BooleanArray>().unwrap();
    assert_eq!(conv.true_count(), 60);
    let follow = a.column_by_name("follow").unwrap().as_any().downcast_ref::<StringArray>().unwrap();
    assert!((0..60).all(|i| follow.value(i) == "started"), "random rows each start a branch");
    for c in ["alpha_rad_inner", "beta_m_outer", "tip_qw", "energy_j", "stability_margin", "iterations"] {
        assert!(a.column_by_name(c).is_some(), "no column {c}");
    }
    assert_eq!(a.column_by_name("equilibria").unwrap().null_count(), 60);
    assert_eq!(a.column_by_name("design_snap_free").unwrap().null_count(), 60, "three tubes: no design test");
    // Quaternions are unit.
    let q: Vec<&Float64Array> = ["tip_qw", "tip_qx", "tip_qy", "tip_qz"]
        .iter()
        .map(|c| a.column_by_name(c).unwrap().as_any().downcast_ref::<Float64Array>().unwrap())
        .collect();
    assert!((0..60).all(|i| ((0..4).map(|k| q[k].value(i).powi(2)).sum::<f64>() - 1.0).abs() < 1e-12));
    let _ = std::fs::remove_dir_all(&d);
}

/// The integrator and step are chosen for `--accuracy-m` by the work per pass and recorded in
/// the footer: RK4 at 1e-5 m, RK8 at 1e-12 m on the three-tube robot; the coarse study's tips lie
/// within its accuracy of the fine one's.
#[test]
fn the_study_records_the_integrator_chosen_for_its_accuracy() {
    let d = dir("integrator");
    let run = |accuracy: &str| {
        let p = d.join(format!("{accuracy}.parquet"));
        let args = ["three-tube", "--count", "24", "--seed", "3", "--accuracy-m", accuracy, "-o", p.to_str().unwrap()];
        let o = sample(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let f = std::fs::File::open(&p).unwrap();
        let meta = ParquetRecordBatchReaderBuilder::try_new(f).unwrap().metadata().clone();
        let kv = meta.file_metadata().key_value_metadata().unwrap();
        let get = |k: &str| kv.iter().find(|e| e.key == k).and_then(|e| e.value.clone()).unwrap();
        (get("cannula.integrator"), get("cannula.step_m").parse::<f64>().unwrap(), concat(&[read(&p)]))
    };
    let (coarse, h_coarse, a) = run("1e-5");
    let (fine, h_fine, b) = run("1e-12");
    assert_eq!((coarse.as_str(), fine.as_str()), ("RK4", "RK8"), "steps {h_coarse} m and {h_fine} m");
    let (ta, tb) = (
        ["tip_x_m", "tip_y_m", "tip_z_m"].map(|c| floats(&a, c)),
        ["tip_x_m", "tip_y_m", "tip_z_m"].map(|c| floats(&b, c)),
    );
    let miss = (0..24).map(|i| (0..3).map(|k| (ta[k][i] - tb[k][i]).powi(2)).sum::<f64>().sqrt()).fold(0.0, f64::max);
    assert!(miss <= 1e-5, "the 1e-5 m study is {miss:e} m from the 1e-12 m one");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn grid_design_study_with_equilibria_and_recording() {
    let d = dir("design");
    let out = d.join("grid.parquet");
    let rrd = d.join("study.rrd");
    let o = sample(&[
        "snap-sweep",
        "--grid",
        "3",
        "--design",
        "kappa_per_m:inner=5..15",
        "--equilibria",
        "--snap-check",
        "-o",
        out.to_str().unwrap(),
        "--recording",
        rrd.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let b = concat(&[read(&out)]);
    // Two tubes × α on a 3-point grid, one design axis: 3^3 rows.
    assert_eq!(b.num_rows(), 27);
    assert_eq!(b.column_by_name("equilibria").unwrap().null_count(), 0);
    assert_eq!(b.column_by_name("snap_free").unwrap().null_count(), 0);
    assert!(b.column_by_name("kappa_per_m_inner").is_some());
    // Two tubes: the design test per row, monotone in the curvature (λ = A L²/2 grows with κ₂
    // at fixed β: a design that passes at κ passes at every smaller κ).
    let design = b.column_by_name("design_snap_free").unwrap().as_any().downcast_ref::<BooleanArray>().unwrap();
    assert_eq!(design.null_count(), 0);
    let kappa = b.column_by_name("kappa_per_m_inner").unwrap().as_any().downcast_ref::<Float64Array>().unwrap();
    for i in 0..27 {
        for j in 0..27 {
            if design.value(i) && kappa.value(j) < kappa.value(i) {
                assert!(design.value(j), "snap-free at κ = {} but not at {}", kappa.value(i), kappa.value(j));
            }
        }
    }
    assert!(std::fs::metadata(&rrd).unwrap().len() > 1000);
    let _ = std::fs::remove_dir_all(&d);
}

fn floats(b: &RecordBatch, c: &str) -> Vec<f64> {
    b.column_by_name(c)
        .unwrap_or_else(|| panic!("no column {c}"))
        .as_any()
        .downcast_ref::<Float64Array>()
        .unwrap()
        .values()
        .to_vec()
}

#[test]
fn a_study_under_loads_solves_the_loaded_model_row_by_row() {
    // tip-load: three tubes under a 0.3 N tip force and their weight; a 3-point grid over every α
    // in −90°..90° (27 rows, 9 grid lines warm-started along the innermost α in 60° steps).
    let d = dir("loaded");
    let whole = d.join("whole.parquet");
    let grid = ["tip-load", "--grid", "3", "--alpha-deg=-90..90"];
    let o = sample(&[&grid[..], &["-o", whole.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut parts = Vec::new();
    for k in 0..2 {
        let p = d.join(format!("part-{k}.parquet"));
        let o = sample(&[&grid[..], &["--shard", &format!("{k}/2"), "-o", p.to_str().unwrap()]].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        parts.push(read(&p));
    }
    let a = concat(&[read(&whole)]);
    assert_eq!(a, concat(&parts), "the shards differ from the whole study");
    assert_eq!(a.num_rows(), 27);
    let follow = a.column_by_name("follow").unwrap().as_any().downcast_ref::<StringArray>().unwrap();
    assert!((0..27).all(|i| follow.value(i) == if i % 3 == 0 { "started" } else { "continued" }));
    // Each row solved again by `cannula solve` at its configuration (the loaded model at the
    // scene's 0.25 mm step, about 1e-12 m): the same tip within the study's 1e-9 m and the same
    // wrench at the plate.
    let alpha: Vec<Vec<f64>> =
        ["outer", "middle", "inner"].iter().map(|t| floats(&a, &format!("alpha_rad_{t}"))).collect();
    let tip = ["tip_x_m", "tip_y_m", "tip_z_m"].map(|c| floats(&a, c));
    let wrench = WRENCH.map(|c| floats(&a, c));
    let text = common::scene_text("tip-load");
    let scene = d.join("row.toml");
    // `cannula solve --format json` at row i's configuration (it must succeed): its report.
    let solve_at = |alpha: &[Vec<f64>], i: usize| -> serde_json::Value {
        let deg: Vec<f64> = (0..3).map(|t| alpha[t][i].to_degrees()).collect();
        let actuation = format!("[actuation]\nalpha_deg = {deg:?}\nbeta_mm = [-100.0, -130.0, -150.0]\n");
        std::fs::write(&scene, format!("{}{actuation}", &text[..text.find("[actuation]").unwrap()])).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_cannula"))
            .args(["solve", scene.to_str().unwrap(), "--format", "json"])
            .output()
            .unwrap();
        assert!(o.status.success(), "row {i}: {}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    for i in 0..27 {
        let report = solve_at(&alpha, i);
        let m = bending_torsion(&report);
        let e = &m["equilibria"][m["selected"].as_u64().unwrap() as usize];
        let num = |v: &serde_json::Value, k: usize| v[k].as_f64().unwrap();
        let miss = (0..3).map(|k| (num(&e["tip_m"], k) - tip[k][i]).powi(2)).sum::<f64>().sqrt();
        assert!(miss < 1e-9, "row {i}: the study's tip is {miss:e} m from the loaded solve's");
        let l = &report["steps"][0]["loaded"];
        for k in 0..3 {
            assert!((num(&l["base_force_n"], k) - wrench[k][i]).abs() < 1e-9, "row {i}: base force");
            assert!((num(&l["base_moment_nm"], k) - wrench[3 + k][i]).abs() < 1e-9, "row {i}: base moment");
        }
    }
    // Over the full turn (120° steps) every row has a stable state, and each is one of the
    // equilibria `cannula solve` lists at its configuration. Two needed the grids of the loaded
    // search: α = (120°, −120°, 0) lies past a fold of the load ramp (the row was `lost`), and
    // α = (−120°, 120°, 0) continues onto a branch born under load (not listed before).
    let full = d.join("full.parquet");
    let o = sample(&["tip-load", "--grid", "3", "-o", full.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("0 unconverged, 0 unstable, 0 without a stable equilibrium"));
    let b = concat(&[read(&full)]);
    let alpha: Vec<Vec<f64>> =
        ["outer", "middle", "inner"].iter().map(|t| floats(&b, &format!("alpha_rad_{t}"))).collect();
    let [x, y, z] = ["tip_x_m", "tip_y_m", "tip_z_m"].map(|c| floats(&b, c));
    let tips: Vec<[f64; 3]> = (0..27).map(|i| [x[i], y[i], z[i]]).collect();
    for (i, tip) in tips.iter().enumerate() {
        let report = solve_at(&alpha, i);
        let m = bending_torsion(&report);
        let miss = m["equilibria"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| (0..3).map(|k| (e["tip_m"][k].as_f64().unwrap() - tip[k]).powi(2)).sum::<f64>().sqrt())
            .fold(f64::INFINITY, f64::min);
        assert!(miss < 1e-9, "row {i}: the study's tip is {miss:e} m from every equilibrium `solve` lists");
    }
    // The unloaded model's counts and snap checks are refused under loads.
    let o = sample(&["tip-load", "--grid", "3", "--equilibria", "-o", d.join("x.parquet").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--equilibria: counts and snap checks are of the unloaded model")
    );
    assert!(!d.join("x.parquet").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// The bending-and-torsion model's part of the first step of a `cannula solve` JSON report.
fn bending_torsion(report: &serde_json::Value) -> &serde_json::Value {
    report["steps"][0]["models"].as_array().unwrap().iter().find(|m| m["model"] == "bending_torsion").unwrap()
}

/// The base wrench's columns of a study under loads.
const WRENCH: [&str; 6] =
    ["base_force_x_n", "base_force_y_n", "base_force_z_n", "base_moment_x_nm", "base_moment_y_nm", "base_moment_z_nm"];

#[test]
fn pieces_of_a_grid_line_are_the_rows_of_the_whole_line() {
    // Blocks smaller than a grid line (3 rows) cut it in pieces, each continued from the piece
    // before: the same rows as the whole line, loaded and not.
    use cannula::study::{Sampling, Study};
    let scene = common::parse_scene_file(&common::repo("scenes/tip-load.toml"));
    let base = scene.actuation.configurations().swap_remove(0);
    for loads in [None, scene.loads.clone()] {
        let mut study = Study {
            sampling: Sampling::Grid { per_axis: 3 },
            seed: 1,
            alpha: (-1.0, 1.0),
            beta_span: 0.0,
            design: vec![],
            equilibria: false,
            snap_check: false,
            batch: cannula_core::batch::BatchSolver::default(),
            loads: loads.clone(),
        };
        let solver = study.solver_for(&scene.robot, &base, 1e-9).unwrap().unwrap();
        study.batch.solver = solver;
        let whole = study.evaluate(&scene.robot, &base, 0..27, &|_| {}).unwrap();
        let mut pieces = Vec::new();
        study
            .for_each_block((&scene.robot, &base), 0..27, 2, &|_| {}, |b| -> Result<(), cannula_core::Error> {
                pieces.extend(b.iter().map(|e| (e.row.clone(), e.base_wrench)));
                Ok(())
            })
            .unwrap();
        let whole: Vec<_> = whole.iter().map(|e| (e.row.clone(), e.base_wrench)).collect();
        assert_eq!(whole, pieces, "loads {loads:?}");
        assert!(whole.iter().all(|(r, w)| r.solution.stability.stable && w.is_some() == loads.is_some()));
    }
}

#[test]
fn bad_flags_are_named_and_write_nothing() {
    let d = dir("bad");
    let out = d.join("x.parquet");
    for (args, needle) in [
        (vec!["--count", "5", "--shard", "3/3"], "--shard"),
        (vec!["--count", "5", "--alpha-deg", "10..-10"], "--alpha-deg"),
        (vec!["--count", "5", "--design", "kappa_per_m:nosuch=1..2"], "no tube"),
        (vec!["--count", "5", "--accuracy-m", "0"], "--accuracy-m"),
        (vec!["--grid", "0"], "--grid"),
        (vec!["--count", "5", "--design", "kappa_per_m:inner=1..1e9"], "max_bending_turns"),
    ] {
        let o = sample(&[&["three-tube", "-o", out.to_str().unwrap()], &args[..]].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!out.exists());
    }
    let _ = std::fs::remove_dir_all(&d);
}
