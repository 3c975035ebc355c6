//! Loaded-model benchmarks: `cargo bench -p cannula-core --bench loaded`. A warm-started solve
//! (Newton on the tip frame and tip angles, then the equilibrium pass with shape, stability,
//! tip Jacobian and compliance) under a tip force and the tubes' weight, at the RK4 step that
//! puts the tip within 1e-9 m of a 20 µm-step reference; 2 to 4 tubes.

use cannula_core::catalogue::n_tubes;
use cannula_core::models::bending_torsion::ShootingSolver;
use cannula_core::models::loaded::{LoadedSolver, LoadedStart, Loads, NITINOL_DENSITY, STANDARD_GRAVITY};
use cannula_core::Problem;
use cannula_core::{Configuration, Robot};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::Vector3;
use std::hint::black_box;

fn solver(h: f64) -> LoadedSolver {
    LoadedSolver { shooting: ShootingSolver { max_step: h, ..Default::default() } }
}

fn loads(robot: &Robot) -> Loads {
    let g = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
    Loads {
        tip_force: Vector3::new(0.1, -0.05, 0.0),
        tip_moment: Vector3::zeros(),
        distributed: Loads::weights(robot, &vec![NITINOL_DENSITY; robot.len()], g),
    }
}

/// A converged loaded equilibrium's start at `cfg` (unloaded solve, then continued in the load).
fn start(robot: &Robot, cfg: &Configuration, loads: &Loads, h: f64) -> LoadedStart {
    let prob = Problem::new(robot, cfg).unwrap();
    let unloaded = ShootingSolver { max_step: h, ..Default::default() }.solve_from(&prob, &cfg.alpha);
    let none = Loads::none(robot.len());
    let e = solver(h).solve_ramped(&prob, loads, (&none, &LoadedStart::from_equilibrium(&unloaded))).unwrap();
    assert!(e.equilibrium.convergence.converged);
    e.start
}

/// The coarsest step whose loaded tip is within `tol` of a 20 µm-step reference.
fn step_for_accuracy(robot: &Robot, cfg: &Configuration, loads: &Loads, tol: f64) -> f64 {
    let prob = Problem::new(robot, cfg).unwrap();
    let x = start(robot, cfg, loads, 2e-5);
    let want = solver(2e-5).solve(&prob, loads, &x).unwrap().equilibrium.shape.tip_position();
    let mut h = 1e-2;
    loop {
        let e = solver(h).solve(&prob, loads, &x).unwrap();
        if (e.equilibrium.shape.tip_position() - want).norm() < tol || h < 3e-5 {
            return h;
        }
        h /= 1.25;
    }
}

fn bench_loaded(c: &mut Criterion) {
    let mut g = c.benchmark_group("loaded_n_tube");
    for n in [2usize, 3, 4] {
        let (robot, cfg) = n_tubes(n);
        let l = loads(&robot);
        let h = step_for_accuracy(&robot, &cfg, &l, 1e-9);
        eprintln!("loaded n={n}: RK4 step {:.3} mm reaches 1e-9 m", h * 1e3);
        let prob = Problem::new(&robot, &cfg).unwrap();
        // Warm start: the solution 1° away on the innermost tube's rotation.
        let mut prev = cfg.clone();
        prev.alpha[n - 1] -= 1f64.to_radians();
        let from = start(&robot, &prev, &l, h);
        g.bench_with_input(BenchmarkId::new("warm_solve_1e-9m", n), &n, |b, _| {
            b.iter(|| {
                let e = solver(h).solve(&prob, &l, &from).unwrap();
                assert!(e.equilibrium.convergence.converged);
                black_box(e)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_loaded);
criterion_main!(benches);
