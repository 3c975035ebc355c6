//! Accuracy and time side by side on the issue-12 workload: `cargo bench -p cannula-core --bench
//! accuracy`. Three tubes (`catalogue::n_tubes(3)`), 200 configurations along a seeded random walk
//! in which every α_i and β_i moves at every step, each solve warm-started from the previous
//! solution (predictor in α and β). Tip error against a converged reference (RK6, 50 µm steps,
//! Newton to 1e-12 rad); time = median over 15 repetitions of the walk of its mean µs per solve.
//! The C++ reference (Vanderbilt, RK8, one step per interval) measured 196 µs at 3.6e-11 m on
//! this machine (issue 12).

use cannula_core::catalogue::random_walk;
use cannula_core::models::bending_torsion::{Integrator, ShootingSolver};
use cannula_core::Problem;
use cannula_core::{Configuration, Robot};
use nalgebra::Vector3;
use std::hint::black_box;
use std::time::Instant;

const CPP_US: f64 = 196.0;
const REPEATS: usize = 15;

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    Tip,
    Shape,
    /// Tip only, the predictor blind to β (as before issue 12).
    TipAlphaPredictor,
}

/// One warm walk; returns the tips.
fn walk(solver: &ShootingSolver, robot: &Robot, cfgs: &[Configuration], mode: Mode) -> Vec<Vector3<f64>> {
    let mut out = Vec::with_capacity(cfgs.len());
    let first = solver.solve_tip_linearised(&Problem::new(robot, &cfgs[0]).unwrap(), &cfgs[0].alpha);
    let mut prev = first;
    out.push(prev.tip.position);
    for w in cfgs.windows(2) {
        let prob = Problem::new(robot, &w[1]).unwrap();
        let guess = if mode == Mode::TipAlphaPredictor {
            let mut no_beta = w[1].clone();
            no_beta.beta = w[0].beta.clone();
            prev.predict(&w[0], &no_beta)
        } else {
            prev.predict(&w[0], &w[1])
        };
        if mode == Mode::Shape {
            let e = solver.solve_from(&prob, &guess);
            assert!(e.convergence.converged);
            out.push(e.shape.tip_position());
            // Continue from the tip solution the shape solve also defines.
            prev = solver.solve_tip_linearised(&prob, &e.tip_angles);
        } else {
            prev = solver.solve_tip_linearised(&prob, &guess);
            assert!(prev.convergence.converged);
            out.push(prev.tip.position);
        }
    }
    out
}

/// Median over repetitions of the mean time per solve [µs].
fn time(solver: &ShootingSolver, robot: &Robot, cfgs: &[Configuration], mode: Mode) -> f64 {
    let mut per = Vec::with_capacity(REPEATS);
    for _ in 0..REPEATS {
        let t = Instant::now();
        black_box(timed_walk(solver, robot, cfgs, mode));
        per.push(t.elapsed().as_secs_f64() * 1e6 / cfgs.len() as f64);
    }
    per.sort_by(f64::total_cmp);
    per[REPEATS / 2]
}

/// The walk as a user times it: no extra tip solve after a shape solve.
fn timed_walk(solver: &ShootingSolver, robot: &Robot, cfgs: &[Configuration], mode: Mode) -> f64 {
    if mode != Mode::Shape {
        return walk(solver, robot, cfgs, mode).iter().map(|p| p.x).sum();
    }
    let mut prev = solver.solve_from(&Problem::new(robot, &cfgs[0]).unwrap(), &cfgs[0].alpha);
    let mut acc = 0.0;
    for w in cfgs.windows(2) {
        let guess = cannula_core::models::bending_torsion::predict_from(&prev, &w[0], &w[1]);
        prev = solver.solve_from(&Problem::new(robot, &w[1]).unwrap(), &guess);
        acc += prev.shape.tip_position().x;
    }
    acc
}

fn main() {
    for n in [3usize, 2, 4] {
        table(n);
    }
}

/// The table for `n` tubes (all rows for three tubes, the RK6 rows otherwise).
fn table(n: usize) {
    println!("\n{n} tubes");
    let (robot, cfgs) = random_walk(n, 200, 12);
    let reference_solver = ShootingSolver { max_step: 5e-5, ..Default::default() };
    let reference = walk(&reference_solver, &robot, &cfgs, Mode::Tip);
    let mut rows: Vec<(String, ShootingSolver, Mode)> = Vec::new();
    let rk4 = ShootingSolver { integrator: Integrator::Rk4, ..Default::default() };
    if n == 3 {
        rows.push((
            "RK4, 2.62 mm step (issue 12's row)".into(),
            ShootingSolver { max_step: 2.62e-3, ..rk4 },
            Mode::Shape,
        ));
        rows.push((
            "RK4, 1.07 mm step (issue 12's row)".into(),
            ShootingSolver { max_step: 1.07e-3, ..rk4 },
            Mode::Shape,
        ));
    }
    let integrators: &[Integrator] = if n == 3 { &[Integrator::Rk4, Integrator::Rk6] } else { &[Integrator::Rk6] };
    for accuracy in [1e-9, 2e-11] {
        for &integrator in integrators {
            let base = ShootingSolver { integrator, ..Default::default() };
            let choice = base.for_accuracy_on(&robot, &cfgs, accuracy).unwrap();
            assert!(choice.reached);
            let s = choice.solver;
            for mode in [Mode::Tip, Mode::Shape] {
                rows.push((format!("{integrator:?}, for_accuracy({accuracy:e} m)"), s, mode));
            }
            if integrator == Integrator::Rk6 && n == 3 {
                rows.push((format!("{integrator:?}, for_accuracy({accuracy:e} m)"), s, Mode::TipAlphaPredictor));
            }
        }
    }
    println!("| solver, setting | step [mm] | mode | tip error max / median [m] | warm µs/solve (median) | C++ 196 µs / this |");
    println!("|---|---|---|---|---|---|");
    for (name, s, mode) in rows {
        let tips = walk(&s, &robot, &cfgs, mode);
        let mut err: Vec<f64> = tips.iter().zip(&reference).map(|(a, b)| (a - b).norm()).collect();
        err.sort_by(f64::total_cmp);
        let us = time(&s, &robot, &cfgs, mode);
        let m = match mode {
            Mode::Tip => "tip only",
            Mode::Shape => "with shape",
            Mode::TipAlphaPredictor => "tip only, α-only predictor",
        };
        // The C++ figure is for three tubes only.
        let ratio = if n == 3 { format!("{:.1}×", CPP_US / us) } else { "–".into() };
        println!(
            "| {name} | {:.2} | {m} | {:.1e} / {:.1e} | {us:.1} | {ratio} |",
            s.max_step * 1e3,
            err[err.len() - 1],
            err[err.len() / 2],
        );
    }
}
