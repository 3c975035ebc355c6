//! The batch solver against the sweep continuation (fold location and snapping, an independent
//! code path) on the paper's bistable robot, and tip-only rows against rows with the shape.

use cannula_core::batch::{BatchSolver, Continuity, Output};
use cannula_core::catalogue::paper;
use cannula_core::models::bending_torsion::ShootingSolver;
use cannula_core::sweep::{Continuation, Input};
use cannula_core::Configuration;
use std::f64::consts::PI;

/// A full turn of the inner tube in 2° steps on the bistable robot: the batch stays on the stable
/// branch (every row stable), restarts exactly where the continuation snaps, and its tips agree
/// with the continuation's at every row.
#[test]
fn batch_follows_the_stable_branch_and_restarts_where_the_sweep_snaps() {
    let (robot, cfg) = paper(10.0);
    let values: Vec<f64> = (0..=180).map(|k| 2.0 * PI * k as f64 / 180.0).collect();
    let cfgs: Vec<Configuration> = values.iter().map(|&v| Input::Alpha(1).apply(&cfg, v)).collect();
    let solver = ShootingSolver { max_step: 1e-3, ..Default::default() };
    let batch = BatchSolver { solver, chunk: cfgs.len(), ..Default::default() };
    let rows = batch.solve(&robot, &cfgs).unwrap();
    assert!(rows.iter().all(|r| r.solution.convergence.converged && r.solution.stability.stable));
    let restarts: Vec<usize> = (0..rows.len()).filter(|&k| rows[k].continuity == Continuity::Restarted).collect();

    let c = Continuation { solver, ..Continuation::default() };
    let start = c.start(&robot, &cfgs[0]).unwrap();
    let sweep = c.sweep(&robot, &cfg, Input::Alpha(1), &values, start).unwrap();
    assert!(!sweep.snaps.is_empty(), "the paper's robot snaps in a full turn");
    // The first row past each fold.
    let snaps: Vec<usize> = sweep.snaps.iter().map(|s| values.iter().position(|&v| v > s.at).unwrap()).collect();
    assert_eq!(restarts, snaps, "batch restarts vs sweep snaps");
    for (row, step) in rows.iter().zip(&sweep.steps) {
        let d = (row.solution.tip.position - step.equilibrium.shape.tip_position()).norm();
        assert!(d < 1e-9, "tip differs from the continuation's by {d} m at α = {}", step.value);
    }
}

/// Tip-only rows and rows with the shape: same tips, same branch decisions; rows in parallel
/// chunks equal rows on one thread.
#[test]
fn tip_only_equals_with_shape_and_parallel_equals_serial() {
    let (robot, cfg) = paper(10.0);
    let cfgs: Vec<Configuration> = (0..120).map(|k| Input::Alpha(1).apply(&cfg, 4.0 * PI * k as f64 / 120.0)).collect();
    let tip = BatchSolver { chunk: 16, ..Default::default() };
    let shape = BatchSolver { output: Output::Shape, ..tip };
    let (a, b) = (tip.solve_parallel(&robot, &cfgs).unwrap(), shape.solve(&robot, &cfgs).unwrap());
    assert_eq!(tip.solve(&robot, &cfgs).unwrap(), a);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.continuity, y.continuity);
        assert!((x.solution.tip.position - y.solution.tip.position).norm() < 1e-13);
        assert!(x.equilibrium.is_none());
        let e = y.equilibrium.as_ref().expect("rows with the shape carry the equilibrium");
        assert_eq!((e.shape.tip_position() - y.solution.tip.position).norm(), 0.0);
    }
}

/// An invalid configuration names its row.
#[test]
fn invalid_row_is_named() {
    let (robot, cfg) = paper(10.0);
    let mut bad = cfg.clone();
    bad.beta[0] = 0.01;
    let err = BatchSolver::default().solve(&robot, &[cfg, bad]).unwrap_err().to_string();
    assert!(err.starts_with("configuration 1:"), "{err}");
}

/// A loaded list (three tubes along a random walk moving every α and β, under a tip force):
/// every row converged and stable, each chunk starts its own branch and the other rows continue
/// it, every row equals a direct loaded solve from its own unloaded start (1e-10 m, so the
/// continuation stayed on that branch), and the parallel rows equal the serial ones bit for bit.
#[test]
fn loaded_lists_follow_the_branch_and_parallel_equals_serial() {
    use cannula_core::batch::LoadedListSolver;
    use cannula_core::catalogue::random_walk;
    use cannula_core::models::loaded::{LoadedSolver, LoadedStart, LoadedSweeper, Loads};
    use cannula_core::Problem;
    let (robot, cfgs) = random_walk(3, 24, 5);
    let loads = Loads::tip_force(3, nalgebra::Vector3::new(0.05, -0.03, 0.0));
    let list = LoadedListSolver { chunk: 10, ..LoadedListSolver::new(LoadedSweeper::default()) };
    let rows = list.solve(&robot, &cfgs, &loads).unwrap();
    assert_eq!(rows.len(), 24);
    assert_eq!(rows, list.solve_parallel(&robot, &cfgs, &loads).unwrap());
    let started = rows.iter().filter(|r| r.1 == Continuity::Started).count();
    assert_eq!(started, 3, "one start per chunk of 10");
    assert_eq!(rows.iter().filter(|r| r.1 == Continuity::Continued).count(), 24 - started);
    let solver = LoadedSolver::default();
    for ((e, _), cfg) in rows.iter().zip(&cfgs) {
        assert!(e.equilibrium.convergence.converged && e.equilibrium.stability.stable);
        let prob = Problem::new(&robot, cfg).unwrap();
        let free = solver.shooting.solve_from(&prob, &e.equilibrium.tip_angles);
        let none = Loads::none(3);
        let direct = solver.solve_ramped(&prob, &loads, (&none, &LoadedStart::from_equilibrium(&free))).unwrap();
        let d = (direct.equilibrium.shape.tip_position() - e.equilibrium.shape.tip_position()).norm();
        assert!(d < 1e-10, "row differs from a direct solve by {d:e} m");
    }
}
