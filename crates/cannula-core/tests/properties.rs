//! Property tests of the core on random robots: any input is a value or an error, never a panic
//! or unbounded work; valid robots give equilibria whose convergence and stability are reported;
//! physical invariants hold on every equilibrium found.
//! `PROPTEST_CASES=5000 cargo test -p cannula-core --release --test properties` for a long run.

use cannula_core::models::bending_torsion::{ClosedForm, Problem, ShootingSolver};
use cannula_core::models::{bending_only, transmission, TRANSMISSION_STARTS};
use cannula_core::{Configuration, Material, Robot, Tube};
use proptest::prelude::*;

fn cases(default: u32) -> ProptestConfig {
    let n = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default);
    ProptestConfig { cases: n, failure_persistence: None, ..ProptestConfig::default() }
}

/// Any f64, extremes and specials included.
fn any_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        Just(1e-300),
        Just(1e300),
        -10.0f64..10.0,
        any::<f64>(),
    ]
}

/// A robot of 1–4 nested tubes with plausible random geometry, and a configuration.
fn robot_and_config() -> impl Strategy<Value = (Robot, Configuration)> {
    (1usize..=4).prop_flat_map(|n| {
        (
            proptest::collection::vec((0.0f64..0.15, 0.01f64..0.15, 0.0f64..25.0, 0.0f64..1.0), n),
            proptest::collection::vec(-7.0f64..7.0, n),
            proptest::collection::vec(0.0f64..1.0, n),
        )
            .prop_map(move |(geo, alpha, shift)| {
                let m = Material { youngs_modulus: 60e9, poisson_ratio: 0.3, shear_modulus: None };
                let tubes: Vec<Tube> = geo
                    .iter()
                    .enumerate()
                    .map(|(i, &(straight, curved, kappa, delta))| {
                        let od = 3.0e-3 - 0.6e-3 * i as f64;
                        let mut t = Tube::from_material(format!("t{i}"), od, od - 0.2e-3, straight, curved, kappa, m);
                        t.precurvature_angle = delta;
                        t
                    })
                    .collect();
                // Actuators behind the plate, inner ones behind outer ones, tips in front.
                let mut beta = Vec::new();
                let mut prev = 0.0f64;
                for (i, t) in tubes.iter().enumerate() {
                    let b = (prev - shift[i] * 0.05).max(-t.length() * 0.9);
                    let b = b.min(prev);
                    beta.push(b);
                    prev = b;
                }
                (Robot::new(tubes).expect("nested by construction"), Configuration { alpha, beta })
            })
    })
}

proptest! {
    #![proptest_config(cases(48))]

    /// Every model on a random valid robot: no panic; every reported equilibrium says whether it
    /// converged; converged ones have finite tips, and the total torque of the shooting solver's
    /// equilibria vanishes (free tips).
    #[test]
    fn random_robots_solve_without_panic((robot, cfg) in robot_and_config()) {
        if cfg.validate(&robot).is_err() {
            return Ok(());
        }
        let step = 2e-3;
        let b = bending_only::solve(&robot, &cfg, step).expect("valid");
        prop_assert!(b.shape.tip_position().iter().all(|x| x.is_finite()));
        for e in transmission::solve(&robot, &cfg, step, TRANSMISSION_STARTS).expect("valid") {
            prop_assert!(!e.convergence.converged || e.shape.tip_position().iter().all(|x| x.is_finite()));
        }
        let prob = Problem::new(&robot, &cfg).expect("valid");
        let e = ShootingSolver { max_step: step, ..Default::default() }.solve_from(&prob, &cfg.alpha);
        if e.convergence.converged {
            let gj: Vec<f64> = robot.tubes().iter().map(|t| t.torsional_stiffness).collect();
            let sh = &e.shape;
            for k in 0..sh.s.len() {
                let torque: f64 = (0..robot.len()).filter(|&i| sh.s[k] < sh.tube_tips[i]).map(|i| gj[i] * sh.dpsi[i][k]).sum();
                let scale: f64 = (0..robot.len()).map(|i| gj[i] * sh.dpsi[i][k].abs()).sum::<f64>().max(1e-6);
                prop_assert!(torque.abs() < 1e-8 * scale, "Σ GJ ψ' = {torque} at s = {}", sh.s[k]);
            }
        }
        if robot.len() == 2 {
            if let Ok(cf) = ClosedForm::new(&robot, &cfg) {
                for e in cf.equilibria(step) {
                    prop_assert!(e.shape.tip_position().iter().all(|x| x.is_finite()));
                }
            }
        }
    }

    /// Arbitrary numbers in a tube or a configuration are refused by validation or solved; never
    /// a panic, never a non-finite result reported as converged.
    #[test]
    fn arbitrary_numbers_are_refused_or_solved(v in proptest::collection::vec(any_number(), 8)) {
        let m = Material { youngs_modulus: 60e9, poisson_ratio: 0.3, shear_modulus: None };
        let mut t = Tube::from_material("t", 2e-3, 1.6e-3, v[0], v[1], v[2], m);
        t.precurvature_angle = v[3];
        let inner = Tube::from_material("w", 1.2e-3, 0.0, 0.1, 0.05, 10.0, m);
        let Ok(robot) = Robot::new(vec![t, inner]) else { return Ok(()) };
        let cfg = Configuration { alpha: vec![v[4], v[5]], beta: vec![v[6].min(0.0), v[7].min(v[6].min(0.0))] };
        if cfg.validate(&robot).is_err() {
            return Ok(());
        }
        // Bounded inputs only beyond this point: the scene layer refuses absurd curvature × length.
        if (robot.tubes()[0].precurvature * robot.tubes()[0].curved_length).abs() > 100.0 || robot.tubes()[0].length() > 10.0 {
            return Ok(());
        }
        let prob = Problem::new(&robot, &cfg).expect("valid");
        let e = ShootingSolver { max_step: 2e-3, ..Default::default() }.solve_from(&prob, &cfg.alpha);
        prop_assert!(!e.convergence.converged || e.shape.tip_position().iter().all(|x| x.is_finite()));
        let _ = ClosedForm::new(&robot, &cfg).map(|c| c.equilibria(2e-3));
    }
}
