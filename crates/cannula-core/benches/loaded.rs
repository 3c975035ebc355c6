//! Loaded-model benchmarks: `cargo bench -p cannula-core --bench loaded`. A warm-started solve
//! (Newton on the tip frame and tip angles, then the equilibrium pass with shape, stability,
//! tip Jacobian and compliance) under a tip force and the tubes' weight, at the step that puts the
//! tip within 1e-9 m of a 20 µm-step reference; 2 to 4 tubes; RK4 (`warm_solve_1e-9m`) and RK6
//! (`warm_solve_1e-9m_rk6`) side by side.

use cannula_core::catalogue::n_tubes;
use cannula_core::models::bending_torsion::{Integrator, ShootingSolver};
use cannula_core::models::loaded::{LoadedSolver, LoadedStart, Loads, NITINOL_DENSITY, STANDARD_GRAVITY};
use cannula_core::Problem;
use cannula_core::{Configuration, Robot};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::Vector3;
use std::hint::black_box;

fn solver(integrator: Integrator, h: f64) -> LoadedSolver {
    LoadedSolver::of(ShootingSolver { max_step: h, integrator, ..Default::default() })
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
fn start(robot: &Robot, cfg: &Configuration, loads: &Loads, (rk, h): (Integrator, f64)) -> LoadedStart {
    let prob = Problem::new(robot, cfg).unwrap();
    let unloaded = solver(rk, h).shooting.solve_from(&prob, &cfg.alpha);
    let none = Loads::none(robot.len());
    let e = solver(rk, h).solve_ramped(&prob, loads, (&none, &LoadedStart::from_equilibrium(&unloaded))).unwrap();
    assert!(e.equilibrium.convergence.converged);
    e.start
}

/// The coarsest step of `rk` whose loaded tip is within `tol` of a 20 µm-step RK6 reference.
fn step_for_accuracy(robot: &Robot, cfg: &Configuration, loads: &Loads, rk: Integrator, tol: f64) -> f64 {
    let prob = Problem::new(robot, cfg).unwrap();
    let x = start(robot, cfg, loads, (Integrator::Rk6, 2e-5));
    let want = solver(Integrator::Rk6, 2e-5).solve(&prob, loads, &x).unwrap().equilibrium.shape.tip_position();
    let mut h = 1e-2;
    loop {
        let e = solver(rk, h).solve(&prob, loads, &x).unwrap();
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
        let prob = Problem::new(&robot, &cfg).unwrap();
        // Warm start: the solution 1° away on the innermost tube's rotation.
        let mut prev = cfg.clone();
        prev.alpha[n - 1] -= 1f64.to_radians();
        for (rk, id) in [(Integrator::Rk4, "warm_solve_1e-9m"), (Integrator::Rk6, "warm_solve_1e-9m_rk6")] {
            let h = step_for_accuracy(&robot, &cfg, &l, rk, 1e-9);
            eprintln!("loaded n={n}: {rk:?} step {:.3} mm reaches 1e-9 m", h * 1e3);
            let from = start(&robot, &prev, &l, (rk, h));
            g.bench_with_input(BenchmarkId::new(id, n), &n, |b, _| {
                b.iter(|| {
                    let e = solver(rk, h).solve(&prob, &l, &from).unwrap();
                    assert!(e.equilibrium.convergence.converged);
                    black_box(e)
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_loaded);
criterion_main!(benches);
