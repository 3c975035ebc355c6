//! `cannula sample`: shards together are exactly the whole study (same rows, same numbers),
//! the Parquet files read back with the documented columns, bad flags are named and leave no
//! file, and a design study with a recording runs end to end.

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
