//! Study throughput: `cargo bench --bench study [-- ROWS]`. The issue-12 robot
//! (`catalogue::n_tubes(3)`), random α over a full turn and β within ±10 mm, tip only at 1e-9 m,
//! every row solved from the rigid guess (the full search where that is not stable), chunks on
//! rayon's threads. Prints rows/s, the share of rows that needed the search, the machine's
//! thread count.

use cannula::study::{Sampling, Study};
use cannula_core::batch::BatchSolver;
use cannula_core::catalogue::n_tubes;
use std::time::Instant;

fn main() {
    let rows: u64 = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(100_000);
    let (robot, base) = n_tubes(3);
    let mut study = Study {
        sampling: Sampling::Random { count: rows },
        seed: 1,
        alpha: (-std::f64::consts::PI, std::f64::consts::PI),
        beta_span: 0.010,
        design: vec![],
        equilibria: false,
        snap_check: false,
        batch: BatchSolver::default(),
        loads: None,
    };
    let solver = study.solver_for(&robot, &base, 1e-9).unwrap().expect("1e-9 m is reachable");
    study.batch = BatchSolver { solver, search: cannula::study::ROW_SEARCH, ..BatchSolver::default() };
    let t = Instant::now();
    let block = study.evaluate(&robot, &base, 0..rows, &|_| {}).unwrap();
    let secs = t.elapsed().as_secs_f64();

    let unstable = block.iter().filter(|e| !e.row.solution.stability.stable).count();
    let mut hist = std::collections::BTreeMap::new();
    for e in &block {
        *hist.entry(e.row.solution.convergence.iterations).or_insert(0usize) += 1;
    }
    println!("Newton iterations: {hist:?}");
    println!(
        "{rows} rows in {secs:.2} s: {:.0} rows/s ({:.1} µs/row over {} threads), step {:.2} mm ({}); {unstable} unstable",
        rows as f64 / secs,
        secs * 1e6 / rows as f64,
        rayon::current_num_threads(),
        study.batch.solver.max_step * 1e3,
        study.batch.solver.integrator.name()
    );
}
