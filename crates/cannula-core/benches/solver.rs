//! Solver benchmarks: `cargo bench -p cannula-core --bench solver` (builds without Rerun);
//! medians go to BENCHMARKS.md. Robots come from the catalogue.

use cannula_core::catalogue::{cross_check as two_tube, n_tubes};
use cannula_core::models::bending_torsion::{predict_from, ClosedForm, Pass, SearchRange, ShootingSolver};
use cannula_core::sweep::Input;
use cannula_core::Problem;
use cannula_core::{Configuration, Robot};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rayon::prelude::*;
use std::hint::black_box;

/// The coarsest RK4 step whose tip is within `tol` of a 20 µm-step reference.
pub fn step_for_accuracy(robot: &Robot, cfg: &Configuration, tol: f64) -> f64 {
    let prob = Problem::new(robot, cfg).unwrap();
    let reference = ShootingSolver { max_step: 2e-5, ..Default::default() };
    let x = reference.solve_from(&prob, &cfg.alpha);
    let want = x.shape.tip_position();
    let mut h = 1e-2;
    loop {
        let s = ShootingSolver { max_step: h, ..Default::default() };
        let e = s.solve_from(&prob, &x.tip_angles);
        if (e.shape.tip_position() - want).norm() < tol || h < 3e-5 {
            return h;
        }
        h /= 1.25;
    }
}

/// The coarsest link step (0.1 m / 1.25^k) at which every equilibrium's tip of the closed form
/// is within `tol` of the same at a 50 µm step (printed with the error reached).
fn closed_form_step(robot: &Robot, cfg: &Configuration, tol: f64) -> f64 {
    let cf = ClosedForm::new(robot, cfg).unwrap();
    let want = cf.tips(5e-5);
    let error = |h: f64| {
        let got = cf.tips(h);
        assert_eq!(got.len(), want.len(), "the equilibria at a {h} m step");
        got.iter().zip(&want).map(|(a, b)| (a.tip.position - b.tip.position).norm()).fold(0.0, f64::max)
    };
    let mut h = 0.1;
    while error(h) > tol {
        h /= 1.25;
    }
    eprintln!(
        "two_tube: closed-form link step for {tol:e} m ({} equilibria): {:.2} mm, {} steps, tip error {:.2e} m",
        want.len(),
        h * 1e3,
        (cf.link_length / h).ceil(),
        error(h)
    );
    h
}

fn bench_two_tube(c: &mut Criterion) {
    let (robot, cfg) = two_tube();
    let mut g = c.benchmark_group("two_tube");
    g.bench_function("closed_form_all_equilibria_shape_1mm", |b| {
        b.iter(|| black_box(ClosedForm::new(&robot, &cfg).unwrap().equilibria(1e-3)))
    });
    // The tip-only closed form at the coarsest link step within 1e-9 m of a 50 µm reference.
    let hc = closed_form_step(&robot, &cfg, 1e-9);
    g.bench_function("closed_form_tips_1e-9m", |b| {
        b.iter(|| black_box(ClosedForm::new(&robot, &cfg).unwrap().tips(hc)))
    });
    let (bi, bcfg) = cannula_core::catalogue::paper(10.0);
    let bcfg = Configuration { alpha: vec![0.0, std::f64::consts::PI], ..bcfg };
    let hb = closed_form_step(&bi, &bcfg, 1e-9);
    g.bench_function("closed_form_tips_bistable_1e-9m", |b| {
        b.iter(|| black_box(ClosedForm::new(&bi, &bcfg).unwrap().tips(hb)))
    });
    let h = step_for_accuracy(&robot, &cfg, 1e-9);
    eprintln!("two_tube: RK4 step for 1e-9 m tip accuracy: {:.3} mm", h * 1e3);
    let solver = ShootingSolver { max_step: h, ..Default::default() };
    let prob = Problem::new(&robot, &cfg).unwrap();
    g.bench_function("numeric_all_equilibria_1e-9m", |b| {
        b.iter(|| black_box(solver.equilibria(&prob, &SearchRange::default())))
    });
    g.bench_function("numeric_single_solve_1e-9m", |b| b.iter(|| black_box(solver.solve_from(&prob, &cfg.alpha))));
    g.finish();
}

fn bench_n_tube(c: &mut Criterion) {
    let mut g = c.benchmark_group("n_tube");
    for n in [2usize, 3, 4] {
        let (robot, cfg) = n_tubes(n);
        let h = step_for_accuracy(&robot, &cfg, 1e-9);
        let prob = Problem::new(&robot, &cfg).unwrap();
        let solver = ShootingSolver { max_step: h, ..Default::default() };
        let len = cfg.layout(&robot).length();
        eprintln!(
            "n_tube n={n}: RK4 step {:.3} mm ({} steps over {:.1} mm) reaches 1e-9 m",
            h * 1e3,
            (len / h).ceil(),
            len * 1e3
        );
        let sol = solver.solve_from(&prob, &cfg.alpha);
        assert!(sol.convergence.converged);
        g.bench_with_input(BenchmarkId::new("cold_solve_1e-9m", n), &n, |b, _| {
            b.iter(|| black_box(solver.solve_from(&prob, &cfg.alpha)))
        });
        // Warm start: the previous sweep point 1° away.
        let mut prev = cfg.clone();
        prev.alpha[n - 1] -= 1f64.to_radians();
        let pprev = Problem::new(&robot, &prev).unwrap();
        let eprev = solver.solve_from(&pprev, &prev.alpha);
        g.bench_with_input(BenchmarkId::new("warm_solve_1e-9m", n), &n, |b, _| {
            b.iter(|| {
                let guess = predict_from(&eprev, &prev, &cfg);
                black_box(solver.solve_from(&prob, &guess))
            })
        });
        g.bench_with_input(BenchmarkId::new("one_integration_1e-9m", n), &n, |b, _| {
            b.iter(|| black_box(solver.shoot(&prob, &sol.tip_angles, Pass::Newton)))
        });
    }
    g.finish();
}

/// 10,000 configurations: rotate the inner tube through 10,000 values, each solve warm-started
/// from the previous equilibrium (shape, energy and stability included).
fn sweep_chunk(robot: &Robot, base: &Configuration, values: &[f64], solver: &ShootingSolver) -> f64 {
    let input = Input::Alpha(1);
    let mut cfg = input.apply(base, values[0]);
    let mut eq = solver.solve_from(&Problem::new(robot, &cfg).unwrap(), &cfg.alpha);
    let mut acc = 0.0;
    for &v in &values[1..] {
        let next = input.apply(base, v);
        let guess = predict_from(&eq, &cfg, &next);
        eq = solver.solve_from(&Problem::new(robot, &next).unwrap(), &guess);
        assert!(eq.convergence.converged);
        acc += eq.tip_angles[1];
        cfg = next;
    }
    acc
}

fn bench_sweep(c: &mut Criterion) {
    let (robot, cfg) = two_tube();
    let solver = ShootingSolver { max_step: 1e-3, ..Default::default() };
    let values: Vec<f64> = (0..10_000).map(|k| 1.5 * (k as f64 / 10_000.0)).collect();
    let mut g = c.benchmark_group("sweep_10k");
    g.sample_size(10);
    g.bench_function("single_thread", |b| b.iter(|| black_box(sweep_chunk(&robot, &cfg, &values, &solver))));
    let threads = rayon::current_num_threads();
    g.bench_function(format!("rayon_{threads}_threads"), |b| {
        b.iter(|| {
            let per = values.len().div_ceil(threads);
            let s: f64 = values.par_chunks(per).map(|ch| sweep_chunk(&robot, &cfg, ch, &solver)).sum();
            black_box(s)
        })
    });
    g.finish();
}

fn bench_resolution(c: &mut Criterion) {
    let (robot, cfg) = n_tubes(3);
    let prob = Problem::new(&robot, &cfg).unwrap();
    let mut g = c.benchmark_group("shape_resolution_3_tubes");
    for h_mm in [4.0, 2.0, 1.0, 0.5, 0.25] {
        let solver = ShootingSolver { max_step: h_mm * 1e-3, ..Default::default() };
        let x = solver.solve_from(&prob, &cfg.alpha).tip_angles;
        g.bench_with_input(BenchmarkId::new("integration_with_shape_step_mm", h_mm), &h_mm, |b, _| {
            b.iter(|| black_box(solver.shoot(&prob, &x, Pass::Shape)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_two_tube, bench_n_tube, bench_sweep, bench_resolution);
criterion_main!(benches);
