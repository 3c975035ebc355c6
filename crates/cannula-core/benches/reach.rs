//! Inverse kinematics (`cannula_core::reach`): `cargo bench -p cannula-core --bench reach`.
//! The catalogue three-tube robot with ±10 mm strokes; 20 targets made by the forward model
//! from random stable configurations. Prints the median time of a cold target (starts and
//! refinement) and of one warm Levenberg–Marquardt iteration's solve (the loaded pass with its
//! tip Jacobian from the previous state's prediction: what a resolved-rate step costs), at the
//! step chosen for 1e-10 m on the tip (`-- --accuracy-m X`: for X m; `-- --default-step`: the
//! default 0.25 mm). The integrator is RK4, RK6 or RK8, whichever has less work per pass at its
//! step, as `cannula reach` chooses (`-- --rk4`, `-- --rk6`, `-- --rk8`: that one).

use cannula_core::catalogue::three_tube;
use cannula_core::models::bending_torsion::{rigid_guess, Integrator, ShootingSolver};
use cannula_core::models::loaded::{LoadedSolver, LoadedStart, Loads};
use cannula_core::reach::{Limits, Reach, Target};
use cannula_core::{Configuration, Problem};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let (robot, base) = three_tube();
    let lim =
        Limits { beta: base.beta.iter().map(|b| (b - 0.01, (b + 0.01).min(0.0))).collect(), ..Limits::of(&robot) };
    let none = Loads::none(3);
    // The step chosen for a tip accuracy of 1e-10 m (as batches do), else the default 0.25 mm.
    let fine = std::env::args().any(|a| a == "--default-step");
    let args: Vec<String> = std::env::args().collect();
    let accuracy: f64 = args
        .iter()
        .position(|a| a == "--accuracy-m")
        .and_then(|i| args.get(i + 1))
        .map_or(1e-10, |v| v.parse().expect("--accuracy-m X"));
    // As `cannula reach`: RK4, RK6 or RK8, whichever reaches the accuracy with less work per pass.
    let forced = [("--rk4", Integrator::Rk4), ("--rk6", Integrator::Rk6), ("--rk8", Integrator::Rk8)]
        .into_iter()
        .find(|(f, _)| args.iter().any(|a| a == f));
    let probe = std::slice::from_ref(&base);
    let choice = match forced {
        Some((_, integrator)) => {
            ShootingSolver { integrator, ..ShootingSolver::default() }.for_accuracy_on(&robot, probe, accuracy)
        }
        None => ShootingSolver::default().for_accuracy_any_on(&robot, probe, accuracy),
    }
    .unwrap();
    let reach = if fine { Reach::default() } else { Reach::default().with_solver(choice.solver) };
    let shooting = reach.solver.shooting;
    println!("step {:.3} mm, {:?} (chosen for {accuracy:.0e} m)", shooting.max_step * 1e3, shooting.integrator);
    let mut k = 0u64;
    let mut u = || {
        k += 1;
        cannula_core::math::random::unit(21, k)
    };
    let (mut cold, mut warm, mut solves, mut worst) = (Vec::new(), Vec::new(), Vec::new(), 0.0f64);
    // The warm step's tip against RK8 at 1/8 of the chosen step: the accuracy reached.
    let fine = LoadedSolver {
        shooting: ShootingSolver {
            integrator: Integrator::Rk8,
            max_step: reach.solver.shooting.max_step / 8.0,
            ..reach.solver.shooting
        },
        ..reach.solver
    };
    let mut worst_tip = 0.0f64;
    while cold.len() < 20 {
        let alpha: Vec<f64> = (0..3).map(|_| std::f64::consts::TAU * (u() - 0.5)).collect();
        let mut beta: Vec<f64> = (0..3).map(|i| lim.beta[i].0 + (lim.beta[i].1 - lim.beta[i].0) * u()).collect();
        if !lim.project(&robot, &mut beta) {
            continue;
        }
        let cfg = Configuration { alpha, beta };
        let prob = Problem::new(&robot, &cfg).unwrap();
        let tip = ShootingSolver::default().solve_tip(&prob, &rigid_guess(&robot, &cfg));
        if !(tip.convergence.converged && tip.stability.stable && tip.stability.min_measure > 0.2) {
            continue;
        }
        let t = Instant::now();
        let r = reach.solve(&robot, &lim, &none, &Target::at(tip.tip.position)).unwrap();
        cold.push(t.elapsed().as_secs_f64());
        solves.push(r.solves as f64);
        worst = worst.max(r.error);
        // A warm step: 0.1 mrad and 1 µm away, from the answer's prediction.
        let mut next = r.configuration.clone();
        next.alpha[2] += 1e-4;
        next.beta[2] += 1e-6;
        let e = &r.equilibrium;
        let guess = e.sensitivity.predict(&e.start, (&r.configuration, &none), (&next, &none));
        let prob = Problem::new(&robot, &next).unwrap();
        let solver = reach.solver;
        let reps = 50;
        let t = Instant::now();
        for _ in 0..reps {
            let s: &LoadedStart = &guess;
            std::hint::black_box(solver.solve(&prob, &none, s).unwrap());
        }
        warm.push(t.elapsed().as_secs_f64() / reps as f64);
        let tip = |s: &LoadedSolver| s.solve(&prob, &none, &guess).unwrap().equilibrium.shape.tip_position();
        worst_tip = worst_tip.max((tip(&solver) - tip(&fine)).norm());
    }
    println!("threads={}", rayon::current_num_threads());
    println!(
        "cold target: median {:.2} ms (20 targets, median {} solves), worst error {worst:.1e} m",
        median(cold) * 1e3,
        median(solves)
    );
    println!(
        "warm step (loaded solve with tip Jacobian): median {:.1} µs, worst tip error {worst_tip:.1e} m (against RK8 at 1/8 of the step)",
        median(warm) * 1e6
    );
}
