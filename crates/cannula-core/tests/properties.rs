//! Property tests of the core on random robots: any input is a value or an error, never a panic
//! or unbounded work; valid robots give equilibria whose convergence and stability are reported;
//! physical invariants hold on every equilibrium found.
//! `PROPTEST_CASES=5000 cargo test -p cannula-core --release --test properties` for a long run.

use cannula_core::models::bending_torsion::{ClosedForm, ShootingSolver};
use cannula_core::models::{bending_only, transmission, TRANSMISSION_STARTS};
use cannula_core::Problem;
use cannula_core::{Configuration, Geometry, Material, Robot, Tube};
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
                        let mut t = Tube::new(
                            format!("t{i}"),
                            Geometry {
                                outer_diameter: od,
                                inner_diameter: od - 0.2e-3,
                                straight_length: straight,
                                curved_length: curved,
                                precurvature: kappa,
                            },
                            m,
                        );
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
        let mut t = Tube::new("t", Geometry { outer_diameter: 2e-3, inner_diameter: 1.6e-3, straight_length: v[0], curved_length: v[1], precurvature: v[2] }, m);
        t.precurvature_angle = v[3];
        let inner = Tube::new("w", Geometry { outer_diameter: 1.2e-3, inner_diameter: 0.0, straight_length: 0.1, curved_length: 0.05, precurvature: 10.0 }, m);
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

/// Random tip force, tip moment and weight on a robot, each of load number (F L²/EI, M L/EI,
/// w L³/EI on its softest tube) below `max`.
fn loads_on(robot: &Robot, (f, m, w): ([f64; 3], [f64; 3], f64), max: f64) -> cannula_core::models::loaded::Loads {
    use nalgebra::Vector3;
    let ei = robot.tubes().iter().map(|t| t.bending_stiffness).fold(f64::INFINITY, f64::min);
    let len = robot.tubes().iter().map(|t| t.length()).fold(0.0, f64::max);
    let unit = |v: [f64; 3]| Vector3::from(v) / Vector3::from(v).norm().max(1e-12) * Vector3::from(v).norm().min(1.0);
    let weights =
        cannula_core::models::loaded::Loads::weights(robot, &vec![6450.0; robot.len()], Vector3::new(0.0, 0.0, -1.0));
    let per_g: f64 = weights.iter().map(|q| q.norm()).sum();
    cannula_core::models::loaded::Loads {
        tip_force: unit(f) * max * ei / (len * len),
        tip_moment: unit(m) * max * ei / len,
        distributed: weights.iter().map(|q| q * (w * max * ei / (len.powi(3) * per_g.max(1e-300)))).collect(),
    }
}

proptest! {
    #![proptest_config(cases(16))]

    /// The loaded model on random robots under random loads (load numbers up to 2): a load ramp
    /// up and back never panics, reports convergence, and every snap it reports is a real one —
    /// the states before and after differ by more than the snap threshold and, without a tip
    /// moment, the potential energy drops.
    #[test]
    fn random_loads_ramp_without_false_snaps(
        (robot, cfg) in robot_and_config(),
        f in proptest::array::uniform3(-1.0f64..1.0),
        m in proptest::array::uniform3(-1.0f64..1.0),
        w in 0.0f64..1.0,
        moment in proptest::bool::ANY,
    ) {
        use cannula_core::models::loaded::{LoadedInput, LoadedSweeper};
        if cfg.validate(&robot).is_err() {
            return Ok(());
        }
        let mut loads = loads_on(&robot, (f, m, w), 2.0);
        if !moment {
            loads.tip_moment = nalgebra::Vector3::zeros();
        }
        let sw = LoadedSweeper::default().with_solver(ShootingSolver { max_step: 4e-3, ..ShootingSolver::default() });
        let none = cannula_core::models::loaded::Loads::none(robot.len());
        let Ok(start) = sw.start(&robot, &cfg, &none) else { return Ok(()) };
        let values = [0.0, 0.25, 0.5, 0.75, 1.0, 0.75, 0.5, 0.25, 0.0];
        let Ok(sweep) = sw.sweep(&robot, (&cfg, &loads), LoadedInput::LoadScale, &values, start, &|_| {}) else {
            return Ok(());
        };
        for snap in &sweep.snaps {
            let jump = cannula_core::math::max_abs_diff(&snap.before.equilibrium.tip_angles, &snap.after.equilibrium.tip_angles);
            prop_assert!(jump > cannula_core::tolerance::SNAP_JUMP, "a snap at scale {} whose states agree to {jump:e} rad", snap.at);
            if !moment {
                prop_assert!(snap.energy_released > -1e-12, "a snap that releases {:e} J", snap.energy_released);
            }
        }
        for st in &sweep.steps {
            let e = &st.equilibrium.equilibrium;
            prop_assert!(!e.convergence.converged || e.shape.tip_position().iter().all(|x| x.is_finite()));
        }
    }
}
