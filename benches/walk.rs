//! The Rust side of the Python benchmark (`crates/cannula-py/benches/bench_batch.py` runs both
//! in one run): the embedded `three-tube` scene's robot on a walk that moves every α and β,
//! through the batch exactly as `cannula.Robot.batch` runs it (`BatchSolver::for_accuracy`, tip
//! only, chunks of 64 in parallel on rayon's pool), and one warm `BatchSolver::next` per row on
//! one thread as `cannula.Follower.solve` runs it.
//!
//! `cargo bench --bench walk -- [--rows N] [--reps R] [--write PATH]`: prints the median batch
//! time and the median warm-solve time per call as `key=value` lines; `--write` stores the walk
//! as little-endian f64 rows (α_1..α_n [rad], β_1..β_n [m]) for the Python side.

use cannula_core::batch::{BatchSolver, Output, Row};
use cannula_core::Configuration;
use rayon::prelude::*;
use std::time::Instant;

/// Row `k` of the walk from the scene's first configuration: every α swings over ±60° and every
/// β over ±5 mm, at incommensurate rates (at most 0.14° and 0.02 mm per row). (Over ±180° the
/// rows that start a chunk find their state by the full search, ~19 ms each, which then
/// dominates both sides alike.)
fn walk(base: &Configuration, k: usize) -> Configuration {
    let t = k as f64;
    let alpha = (0..base.alpha.len())
        .map(|i| base.alpha[i] + std::f64::consts::FRAC_PI_3 * (1.7e-3 * (1.0 + 0.31 * i as f64) * t).sin())
        .collect();
    let beta = (0..base.beta.len()).map(|i| base.beta[i] + 5e-3 * (4e-3 * (1.0 - 0.23 * i as f64) * t).sin()).collect();
    Configuration { alpha, beta }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let flag = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let rows: usize = flag("--rows").map_or(100_000, |v| v.parse().expect("--rows N"));
    let reps: usize = flag("--reps").map_or(3, |v| v.parse().expect("--reps R"));
    let l = cannula::cli::loaded::load(Some("three-tube"), 64).expect("the embedded three-tube scene");
    let robot = &l.scene.robot;
    let base = l.scene.actuation.configurations()[0].clone();
    let cfgs: Vec<Configuration> = (0..rows).map(|k| walk(&base, k)).collect();
    cannula_core::batch::validate(robot, &cfgs).expect("the walk stays within the actuator limits");
    if let Some(path) = flag("--write") {
        let bytes: Vec<u8> = cfgs
            .iter()
            .flat_map(|c| c.alpha.iter().chain(&c.beta).flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>())
            .collect();
        std::fs::write(&path, bytes).expect("write the walk");
    }
    let mut solver = BatchSolver::for_accuracy(robot, &cfgs, 1e-9).expect("1e-9 m is reachable");
    solver.output = Output::Tip;

    let mut batch = Vec::new();
    let mut last: Vec<Row> = Vec::new();
    for _ in 0..reps {
        let t = Instant::now();
        last = cfgs.par_chunks(solver.chunk).flat_map_iter(|c| solver.solve_chunk(robot, c)).collect();
        batch.push(t.elapsed().as_secs_f64());
    }
    let tip_sum: f64 = last.iter().map(|r| r.solution.tip.position.sum()).sum();

    // Warm solves one at a time, each from the previous one (the first starts the branch).
    let warm = rows.min(20_000);
    let mut per_call = Vec::new();
    for _ in 0..reps {
        let mut prev: Option<Row> = None;
        let t = Instant::now();
        for k in 0..warm {
            let p = prev.as_ref().map(|r| (&cfgs[k - 1], r.solution.linearisation()));
            prev = Some(solver.next(robot, p, &cfgs[k]).expect("validated"));
        }
        per_call.push(t.elapsed().as_secs_f64() / warm as f64);
    }
    println!("rows={rows}");
    println!("threads={}", rayon::current_num_threads());
    println!("step_m={}", solver.solver.max_step);
    println!("batch_median_s={}", median(batch));
    println!("tip_checksum_m={tip_sum:.17e}");
    println!("warm_calls={warm}");
    println!("warm_median_us={}", median(per_call) * 1e6);
}
