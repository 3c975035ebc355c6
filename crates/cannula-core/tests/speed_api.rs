//! The fast paths of the shooting solver against slower, independent ones: ∂α/∂β against
//! finite differences of the integration, the β predictor against finite differences of whole
//! solves, the tip pass against the shape pass, and the step chosen for a tip accuracy against
//! a converged reference.

#![allow(clippy::needless_range_loop)]

use cannula_core::catalogue::{cross_check, n_tubes, paper, random_walk, three_tube};
use cannula_core::models::bending_torsion::{Integrator, Pass, ShootingSolver};
use cannula_core::Problem;
use cannula_core::{Configuration, Robot};
use nalgebra::DMatrix;

fn fine() -> ShootingSolver {
    ShootingSolver { max_step: 5e-4, ..Default::default() }
}

/// α(ψ_tip, β) at fixed tip angles.
fn alpha_at(robot: &Robot, cfg: &Configuration, tips: &[f64]) -> Vec<f64> {
    fine().shoot(&Problem::new(robot, cfg).unwrap(), tips, Pass::Newton).alpha().to_vec()
}

/// ∂α/∂β from the tip pass against forward differences of α at fixed tip angles (the analytic
/// derivative is the distal one where two boundaries coincide or a curve starts on the plate;
/// all three robots have such boundaries, `n_tubes(2)` only on the plate).
#[test]
fn beta_jacobian_matches_finite_differences() {
    // n_tubes' actuators all sit at −100 mm: spread them so each can move forwards.
    let spread = |(robot, mut cfg): (Robot, Configuration)| {
        cfg.beta.iter_mut().enumerate().for_each(|(i, b)| *b -= 5e-3 * i as f64);
        (robot, cfg)
    };
    for (robot, cfg) in [three_tube(), spread(n_tubes(3)), spread(n_tubes(2)), paper(20.0)] {
        let prob = Problem::new(&robot, &cfg).unwrap();
        let sol = fine().solve_tip_linearised(&prob, &cfg.alpha);
        assert!(sol.convergence.converged);
        let n = robot.len();
        let analytic = DMatrix::from_row_slice(n, n, &sol.dalpha_dbeta);
        let h = 1e-7;
        let a0 = alpha_at(&robot, &cfg, &sol.tip_angles);
        for j in 0..n {
            let mut up = cfg.clone();
            up.beta[j] += h;
            let a_up = alpha_at(&robot, &up, &sol.tip_angles);
            for i in 0..n {
                let fd = (a_up[i] - a0[i]) / h;
                let scale = analytic.column(j).amax().max(1.0);
                assert!(
                    (fd - analytic[(i, j)]).abs() < 1e-5 * scale,
                    "∂α_{i}/∂β_{j}: {} vs finite difference {fd} ({} tubes)",
                    analytic[(i, j)],
                    n
                );
            }
        }
    }
}

/// The predictor's β column: δψ_tip = −(∂α/∂ψ_tip)⁻¹ ∂α/∂β δβ against whole solves at β + δ.
#[test]
fn beta_predictor_matches_whole_solves() {
    let (robot, cfg) = three_tube();
    let at = |c: &Configuration, guess: &[f64]| {
        let s = fine().solve_tip_linearised(&Problem::new(&robot, c).unwrap(), guess);
        assert!(s.convergence.converged && s.stability.stable);
        s
    };
    let base = at(&cfg, &cfg.alpha);
    let h = 1e-7;
    for j in 0..3 {
        let mut up = cfg.clone();
        up.beta[j] += h;
        let su = at(&up, &base.tip_angles);
        let predicted = base.predict(&cfg, &up);
        for i in 0..3 {
            let fd = (su.tip_angles[i] - base.tip_angles[i]) / h;
            let pred = (predicted[i] - base.tip_angles[i]) / h;
            assert!((fd - pred).abs() < 1e-4 * fd.abs().max(1.0), "∂ψ_tip,{i}/∂β_{j}: predicted {pred}, solves {fd}");
        }
    }
    // Along the walk the β-aware prediction lands much closer than the α-only one.
    let (robot, walk) = random_walk(3, 20, 3);
    let mut prev = fine().solve_tip_linearised(&Problem::new(&robot, &walk[0]).unwrap(), &walk[0].alpha);
    let (mut with_beta, mut alpha_only) = (0.0f64, 0.0f64);
    for w in walk.windows(2) {
        let next = fine().solve_tip_linearised(&Problem::new(&robot, &w[1]).unwrap(), &prev.predict(&w[0], &w[1]));
        let full = prev.predict(&w[0], &w[1]);
        let mut no_beta = w[1].clone();
        no_beta.beta = w[0].beta.clone();
        let partial = prev.predict(&w[0], &no_beta);
        let d = |g: &[f64]| g.iter().zip(&next.tip_angles).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        with_beta = with_beta.max(d(&full));
        alpha_only = alpha_only.max(d(&partial));
        prev = next;
    }
    assert!(with_beta < 0.2 * alpha_only, "prediction error with β {with_beta}, α only {alpha_only}");
}

/// The tip pass gives the shape pass's tip, energy and stability (the tip solve's stability
/// one Newton step before the root: within that step's effect).
#[test]
fn tip_pass_equals_shape_pass() {
    for (robot, cfg) in [cross_check(), three_tube(), n_tubes(4)] {
        let prob = Problem::new(&robot, &cfg).unwrap();
        let s = ShootingSolver::default();
        let full = s.solve_from(&prob, &cfg.alpha);
        let tip = s.solve_tip_linearised(&prob, &cfg.alpha);
        assert!((full.shape.tip_position() - tip.tip.position).amax() < 1e-14);
        assert!((full.shape.tip_frame() - tip.tip.frame).amax() < 1e-13);
        assert!((full.energy - tip.energy).abs() < 1e-15 * full.energy.abs().max(1.0));
        assert_eq!(full.tip_angles, tip.tip_angles);
        assert_eq!(full.stability.stable, tip.stability.stable);
        let near = |a: f64, b: f64| (a - b).abs() <= 10.0 * tip.linearised_offset + 1e-13;
        assert!(near(full.stability.measure, tip.stability.measure), "{:?} vs {:?}", full.stability, tip.stability);
        assert!(near(full.stability.min_measure, tip.stability.min_measure));
    }
}

/// Along a walk, a tip solve takes its Jacobians and stability one Newton step before the root
/// (`linearised_offset`, at most `LINEARISED_OFFSET`) and its tip at the root: the tip is the
/// one a full pass at the root gives, the Jacobians and measures differ from the root's by the
/// step's first-order effect, and the stability flag is the root's.
#[test]
fn lagged_linearisation_is_one_newton_step_from_the_root() {
    let (robot, walk) = random_walk(3, 40, 5);
    let s = ShootingSolver { max_step: 12.5e-3, ..ShootingSolver::default() };
    let mut prev = s.solve_tip_linearised(&Problem::new(&robot, &walk[0]).unwrap(), &walk[0].alpha);
    let mut lagged = 0;
    for w in walk.windows(2) {
        let prob = Problem::new(&robot, &w[1]).unwrap();
        let sol = s.solve_tip_linearised(&prob, &prev.predict(&w[0], &w[1]));
        assert!(sol.convergence.converged && sol.convergence.residual < s.tolerance);
        let offset = sol.linearised_offset;
        assert!(offset <= cannula_core::tolerance::LINEARISED_OFFSET);
        lagged += usize::from(offset > 0.0);
        // The whole pass at the root itself.
        let root = s.solve_from(&prob, &sol.tip_angles);
        assert_eq!(root.convergence.iterations, 0);
        assert!((root.shape.tip_position() - sol.tip.position).amax() < 1e-15);
        assert!((root.energy - sol.energy).abs() < 1e-14 * root.energy.abs());
        assert_eq!(root.stability.stable, sol.stability.stable);
        let bound = 10.0 * offset + 1e-13;
        assert!((root.stability.measure - sol.stability.measure).abs() <= bound);
        assert!((root.stability.min_measure - sol.stability.min_measure).abs() <= bound);
        for (a, b) in root.dalpha_dtip.iter().zip(&sol.dalpha_dtip) {
            assert!((a - b).abs() <= bound, "∂α/∂ψ_tip {a} at the root, {b} a step before ({offset:.1e} rad)");
        }
        for (a, b) in root.dalpha_dbeta.iter().zip(&sol.dalpha_dbeta) {
            assert!((a - b).abs() <= bound * a.abs().max(1.0), "∂α/∂β {a} at the root, {b} a step before");
        }
        prev = sol;
    }
    // Most rows took the lagged path (the rest converged on a pass with the linearisation).
    assert!(lagged > 30, "{lagged} of 39 rows lagged");
}

/// The step chosen for a tip accuracy reaches it against a converged reference (RK6 at 50 µm),
/// for the three integrators, on robots of two to four tubes, and not by being needlessly fine
/// (the next coarser rung of the ladder would not do by more than the safety factor).
#[test]
fn step_for_accuracy_reaches_the_target() {
    for (robot, cfg) in [cross_check(), three_tube(), n_tubes(3), n_tubes(4)] {
        let prob = Problem::new(&robot, &cfg).unwrap();
        let reference = ShootingSolver { max_step: 5e-5, ..Default::default() }.solve_tip_linearised(&prob, &cfg.alpha);
        for integrator in [Integrator::Rk6, Integrator::Rk4, Integrator::Rk8] {
            for accuracy in [1e-6, 1e-9, 2e-11] {
                let choice = ShootingSolver { integrator, ..Default::default() }.for_accuracy(&prob, accuracy);
                assert!(choice.reached, "{integrator:?} {accuracy:e} m not reached");
                let sol = choice.solver.solve_tip_linearised(&prob, &reference.tip_angles);
                let err = (sol.tip.position - reference.tip.position).norm();
                assert!(
                    err <= accuracy,
                    "{integrator:?}: asked {accuracy:e} m, step {:.3} mm gives {err:.2e} m",
                    choice.solver.max_step * 1e3
                );
            }
        }
    }
}

/// The integrator chosen with the step for a list (`BatchSolver::for_accuracy`): on a walk of
/// three tubes every row (probed or not) lies within the accuracy of a converged reference (RK6
/// at 20 µm), and the choice follows the work per pass — RK4 at 1e-6 m, RK6 at 1e-9 m, RK8 at
/// 1e-12 m — with no work above 1/0.9 of any other integrator's that reaches the accuracy (each
/// chosen on its own, without the floor RK4's ladder gets inside the choice).
#[test]
fn list_accuracy_chooses_the_integrator_with_less_work() {
    use cannula_core::batch::BatchSolver;
    let (robot, walk) = random_walk(3, 120, 7);
    let tips = |b: &BatchSolver| -> Vec<nalgebra::Vector3<f64>> {
        b.solve(&robot, &walk).unwrap().iter().map(|r| r.solution.tip.position).collect()
    };
    let reference =
        tips(&BatchSolver { solver: ShootingSolver { max_step: 2e-5, ..Default::default() }, ..Default::default() });
    let work =
        |s: &ShootingSolver| -> usize { walk.iter().map(|c| s.pass_work(&Problem::new(&robot, c).unwrap())).sum() };
    let all = [Integrator::Rk4, Integrator::Rk6, Integrator::Rk8];
    for (accuracy, expected) in [(1e-6, Integrator::Rk4), (1e-9, Integrator::Rk6), (1e-12, Integrator::Rk8)] {
        let batch = BatchSolver::for_accuracy(&robot, &walk, accuracy).unwrap();
        let chosen = batch.solver;
        assert_eq!(chosen.integrator, expected, "{accuracy:e} m");
        for other in all.into_iter().filter(|&i| i != expected) {
            let alt = ShootingSolver { integrator: other, ..Default::default() }
                .for_accuracy_on(&robot, &walk, accuracy)
                .unwrap();
            let (w, w_alt) = (work(&chosen) as f64, work(&alt.solver) as f64);
            assert!(!alt.reached || 0.9 * w <= w_alt, "{accuracy:e} m: {expected:?} {w} vs {other:?} {w_alt}");
        }
        let err = tips(&batch).iter().zip(&reference).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
        assert!(err <= accuracy, "{accuracy:e} m: {chosen:?} gives {err:.2e} m over the walk");
    }
}
