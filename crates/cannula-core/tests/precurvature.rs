//! Tubes that are not planar arcs of uniform stiffness, against references independent of the
//! code: the analytic helix (constant (u*_x, 0, u*_z)), the Euler spiral (curvature growing
//! linearly along s, Fresnel integrals by their power series), today's arcs written as tables and
//! steps to the same stiffness (every catalogue case, every model), central differences of ∂α/∂β
//! where the precurvature and the stiffness steps slide with β, the torque balance
//! Σ GJ_i q_i = 0 with torsional precurvature, and a stepped cantilever's compliance against
//! linear beam theory.

use cannula_core::catalogue::{cases, nitinol, real_tubes, three_tube};
use cannula_core::models::bending_torsion::{Pass, ShootingSolver};
use cannula_core::models::loaded::Loads;
use cannula_core::{
    solve, Configuration, CurvatureTable, Curve, Geometry, Interpolation, ModelKind, Problem, Robot, Shape,
    SolveOptions, StiffnessStep, Tube,
};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::f64::consts::PI;
use std::sync::Arc;

fn hat(w: Vector3<f64>) -> Matrix3<f64> {
    w.cross_matrix()
}

/// ∫₀^s exp(t Ω̂) e_z dt: the position along a curve of constant material curvature Ω from a
/// frame at the identity (Rodrigues' formula integrated) \[m\].
fn helix_position(omega: Vector3<f64>, s: f64) -> Vector3<f64> {
    let w = omega.norm();
    let h = hat(omega);
    let m =
        Matrix3::identity() * s + h * ((1.0 - (w * s).cos()) / (w * w)) + h * h * ((s - (w * s).sin() / w) / (w * w));
    m * Vector3::z()
}

/// Fresnel integrals C(x) = ∫₀^x cos(πt²/2) dt and S(x) = ∫₀^x sin(πt²/2) dt by their power
/// series (|x| ≲ 2: terms fall below 1e-17 well before 40).
fn fresnel(x: f64) -> (f64, f64) {
    let (mut c, mut s) = (0.0, 0.0);
    let a = PI / 2.0 * x * x;
    // term_k = (−1)^k a^(2k) / (2k)!  and a^(2k+1)/(2k+1)!
    let mut even = 1.0; // a^(2k)/(2k)!
    for k in 0..40 {
        let odd = even * a / (2 * k + 1) as f64;
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        c += sign * even * x / (4 * k + 1) as f64;
        s += sign * odd * x / (4 * k + 3) as f64;
        even = odd * a / (2 * k + 2) as f64;
    }
    (c, s)
}

fn tube(straight: f64, curved: f64, kappa: f64) -> Tube {
    Tube::new(
        "t",
        Geometry {
            outer_diameter: 1.0e-3,
            inner_diameter: 0.6e-3,
            straight_length: straight,
            curved_length: curved,
            precurvature: kappa,
        },
        nitinol(50.0, 0.3),
    )
}

/// The shapes of every model (and of the loaded model without load) for `robot` at `cfg`.
fn shapes(robot: &Robot, cfg: &Configuration) -> Vec<(String, Shape)> {
    let opts = SolveOptions { closed_form: false, ..SolveOptions::default() };
    let mut out = Vec::new();
    for model in ModelKind::ALL {
        let sol = solve(robot, cfg, model, None, &opts, None).unwrap();
        assert!(sol.selected().convergence.converged, "{model:?}");
        out.push((model.name().to_string(), sol.selected().shape.clone()));
    }
    let loaded = solve(robot, cfg, ModelKind::BendingTorsion, Some(&Loads::none(robot.len())), &opts, None).unwrap();
    assert!(loaded.selected().convergence.converged);
    out.push(("loaded, no load".into(), loaded.selected().shape.clone()));
    out
}

/// Largest distance between each node of `shape` and `exact(s)` \[m\].
fn worst(shape: &Shape, exact: &dyn Fn(f64) -> Vector3<f64>) -> f64 {
    shape.s.iter().zip(&shape.position).map(|(&s, p)| (p - exact(s)).norm()).fold(0.0, f64::max)
}

#[test]
fn a_helical_tube_is_the_analytic_helix_in_every_model() {
    // 20 mm straight, then 100 mm of u* = (8, 0, 12) /m, turned by α: with its curve starting
    // 10 mm in front of the plate, and 10 mm behind it (the transmission is straight, so the
    // tube twists from the plate on).
    let mut t = tube(0.02, 0.10, 8.0);
    t.precurvature_torsion = 12.0;
    let robot = Robot::new(vec![t]).unwrap();
    let alpha = 0.7;
    let omega = Vector3::new(8.0, 0.0, 12.0);
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), alpha).into_inner();
    for beta in [-0.01, -0.03] {
        let cfg = Configuration { alpha: vec![alpha], beta: vec![beta] };
        let start = (beta + 0.02f64).max(0.0);
        let exact = |s: f64| {
            if s <= start {
                Vector3::new(0.0, 0.0, s)
            } else {
                Vector3::new(0.0, 0.0, start) + turn * helix_position(omega, s - start)
            }
        };
        for (name, shape) in shapes(&robot, &cfg) {
            let err = worst(&shape, &exact);
            assert!(err < 1e-9, "β = {beta}: {name}: {err:e} m from the helix");
            // The tube turns by its built-in twist in front of the plate: ψ(tip) = α + τ ℓ.
            let (tip, ell) = (shape.tube_tip_angle(0), beta + 0.12 - start);
            assert!((tip - (alpha + 12.0 * ell)).abs() < 1e-9, "β = {beta}: {name}: tip angle {tip}");
        }
    }
}

#[test]
fn a_tube_whose_curvature_grows_linearly_is_the_euler_spiral() {
    // κ(t) = c t along a 100 mm curve (50 /m at its end), as a linear and as a cubic table.
    let (c, len, start) = (500.0, 0.10, 0.005);
    let alpha = -0.4;
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), alpha).into_inner();
    // u* = (κ, 0, 0) bends about the material x axis: the tangent is (0, −sin θ, cos θ),
    // θ = c t²/2, so y = −√(π/c) S(t √(c/π)), z = √(π/c) C(t √(c/π)).
    let exact = |s: f64| {
        if s <= start {
            return Vector3::new(0.0, 0.0, s);
        }
        let scale = (PI / c).sqrt();
        let (fc, fs) = fresnel((s - start) / scale);
        Vector3::new(0.0, 0.0, start) + turn * Vector3::new(0.0, -scale * fs, scale * fc)
    };
    for (interpolation, knots) in [(Interpolation::Linear, 2), (Interpolation::Cubic, 5)] {
        let t: Vec<f64> = (0..knots).map(|k| len * k as f64 / (knots - 1) as f64).collect();
        let u: Vec<Vector3<f64>> = t.iter().map(|&t| Vector3::new(c * t, 0.0, 0.0)).collect();
        let mut tb = tube(0.015, len, c * len);
        tb.curve = Curve::Table(Arc::new(CurvatureTable::new(t, u, interpolation).unwrap()));
        let robot = Robot::new(vec![tb]).unwrap();
        let cfg = Configuration { alpha: vec![alpha], beta: vec![-0.01] };
        for (name, shape) in shapes(&robot, &cfg) {
            let err = worst(&shape, &exact);
            assert!(err < 1e-9, "{interpolation:?} table, {name}: {err:e} m from the Euler spiral");
        }
    }
}

/// `t` with its arc written as a two-knot table of the same constant u*.
fn as_table(t: &Tube) -> Tube {
    let k = t.precurvature_vector();
    let u = Vector3::new(k.x, k.y, 0.0);
    let table = CurvatureTable::new(vec![0.0, t.curved_length], vec![u, u], Interpolation::Cubic).unwrap();
    Tube { curve: Curve::Table(Arc::new(table)), ..t.clone() }
}

#[test]
fn tables_of_todays_arcs_give_todays_equilibria_in_every_model() {
    let opts = SolveOptions { closed_form: false, ..SolveOptions::default() };
    let mut compared = 0;
    for case in cases() {
        let tabled = Robot::new(case.robot.tubes().iter().map(as_table).collect()).unwrap();
        for model in ModelKind::ALL {
            let a = solve(&case.robot, &case.config, model, None, &opts, None).unwrap();
            let b = solve(&tabled, &case.config, model, None, &opts, None).unwrap();
            assert_eq!(a.equilibria.len(), b.equilibria.len(), "{}: {model:?}", case.name);
            // Matched by tip (equal energies, as at Δα = π, may sort either way).
            for x in &a.equilibria {
                let near = |e: &&cannula_core::Equilibrium| (x.shape.tip_position() - e.shape.tip_position()).norm();
                let y = b.equilibria.iter().min_by(|p, q| near(p).total_cmp(&near(q))).unwrap();
                let d = near(&y);
                assert!(d < 1e-12, "{}: {model:?} tips {d:e} m apart", case.name);
                assert_eq!(x.stability.stable, y.stability.stable, "{}: {model:?}", case.name);
                compared += 1;
            }
        }
    }
    assert!(compared > 30, "{compared} equilibria compared");
    // Under a tip force too.
    let (robot, cfg) = three_tube();
    let tabled = Robot::new(robot.tubes().iter().map(as_table).collect()).unwrap();
    let push = Loads::tip_force(3, Vector3::new(0.1, -0.05, 0.02));
    let a = solve(&robot, &cfg, ModelKind::BendingTorsion, Some(&push), &opts, None).unwrap();
    let b = solve(&tabled, &cfg, ModelKind::BendingTorsion, Some(&push), &opts, None).unwrap();
    let d = (a.selected().shape.tip_position() - b.selected().shape.tip_position()).norm();
    assert!(d < 1e-12, "loaded tips {d:e} m apart");
}

#[test]
fn the_beta_jacobian_matches_central_differences_when_precurvature_slides() {
    let (robot, cfg) = real_tubes();
    let solver = ShootingSolver { max_step: 5e-4, ..ShootingSolver::default() };
    let prob = Problem::new(&robot, &cfg).unwrap();
    let eq = solver.solve_from(&prob, &cfg.alpha);
    assert!(eq.convergence.converged, "{:?}", eq.convergence);
    let n = robot.len();
    let h = 1e-6;
    for j in 0..n {
        let alpha_at = |d: f64| {
            let mut c = cfg.clone();
            c.beta[j] += d;
            let p = Problem::new(&robot, &c).unwrap();
            solver.shoot(&p, &eq.tip_angles, Pass::Newton).alpha().to_vec()
        };
        let (up, down) = (alpha_at(h), alpha_at(-h));
        let fd: Vec<f64> = (0..n).map(|i| (up[i] - down[i]) / (2.0 * h)).collect();
        let analytic: Vec<f64> = (0..n).map(|i| eq.dalpha_dbeta[i * n + j]).collect();
        let scale = fd.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(scale > 1.0, "β_{j} moves α: {fd:?}");
        for i in 0..n {
            assert!(
                (analytic[i] - fd[i]).abs() < 1e-7 * scale,
                "∂α/∂β_{j}: variational {analytic:?} vs central differences {fd:?}"
            );
        }
    }
}

#[test]
fn torques_balance_with_torsional_precurvature() {
    // Σ GJ_i q_i is conserved (Σ GJ_i q_i' = 0) and 0 at the free tips, so the transmissions'
    // torques cancel at the plate; the strains are not 0 (the tubes do twist each other).
    let (robot, cfg) = real_tubes();
    let opts = SolveOptions::default();
    let sol = solve(&robot, &cfg, ModelKind::BendingTorsion, None, &opts, None).unwrap();
    for e in &sol.equilibria {
        // GJ just in front of the plate (the outer tube's transmission is stepped).
        let gj: Vec<f64> = robot.tubes().iter().zip(&cfg.beta).map(|(t, b)| t.stiffness_at(-b).1).collect();
        let torque: f64 = gj.iter().zip(&e.base_twist_rate).map(|(g, q)| g * q).sum();
        let scale: f64 = gj.iter().zip(&e.base_twist_rate).map(|(g, q)| (g * q).abs()).sum();
        assert!(scale > 0.0 && torque.abs() < 1e-10 * scale, "Σ GJ q(0) = {torque:e} of {scale:e} N·m");
    }
}

#[test]
fn a_stepped_straight_tube_has_the_compliance_of_beam_theory() {
    // A straight tube, 20 mm of it behind the plate; EI and GJ step down at σ = 10 mm (behind the
    // plate), 70 mm and 120 mm (in front). Linear beam theory of the clamped cantilever of length
    // L = 130 mm: ∂δ_x/∂F_x = ∫₀^L (L − s)²/EI ds, ∂θ_x/∂M_x = ∫₀^L ds/EI; the roll per axial moment
    // includes the whole transmission to the actuator: ∫ dσ/GJ over the tube's 150 mm.
    let mut t = tube(0.15, 0.0, 0.0);
    let (ei, gj) = (t.bending_stiffness, t.torsional_stiffness);
    let steps = [(0.01, 0.8), (0.07, 0.5), (0.12, 0.3)];
    t.stiffness_steps =
        steps.iter().map(|&(from, f)| StiffnessStep { from, bending: f * ei, torsional: f * 0.9 * gj }).collect();
    let robot = Robot::new(vec![t.clone()]).unwrap();
    let cfg = Configuration { alpha: vec![0.3], beta: vec![-0.02] };
    let opts = SolveOptions::default();
    let sol = solve(&robot, &cfg, ModelKind::BendingTorsion, Some(&Loads::none(1)), &opts, None).unwrap();
    let c = sol.loaded[sol.selected].sensitivity.compliance.expect("the default solver computes the compliance");
    let l = 0.13;
    // Piecewise-constant integrals, exact.
    let pieces = |f: &dyn Fn(f64, f64) -> f64, from_s: f64| -> f64 {
        let mut cuts = vec![from_s];
        cuts.extend(steps.iter().map(|s| s.0 - 0.02).filter(|&s| s > from_s));
        cuts.push(l);
        cuts.windows(2).map(|w| f(w[0], w[1])).sum()
    };
    let ei_at = |s: f64| t.stiffness_at(s + 0.02).0;
    let bend = pieces(&|a, b| ((l - a).powi(3) - (l - b).powi(3)) / 3.0 / ei_at(0.5 * (a + b)), 0.0);
    let tilt = pieces(&|a, b| (b - a) / ei_at(0.5 * (a + b)), 0.0);
    let roll = t.torsional_compliance(0.0, 0.15);
    let by_hand = 0.01 / gj + 0.06 / (0.8 * 0.9 * gj) + 0.05 / (0.5 * 0.9 * gj) + 0.03 / (0.3 * 0.9 * gj);
    assert!((roll - by_hand).abs() < 1e-12 * roll, "∫ dσ/GJ {roll:e} vs {by_hand:e}");
    for (what, got, want) in [
        ("∂δx/∂Fx", c[(0, 0)], bend),
        ("∂δy/∂Fy", c[(1, 1)], bend),
        ("∂θx/∂Mx", c[(3, 3)], tilt),
        ("∂θz/∂Mz", c[(5, 5)], roll),
    ] {
        assert!((got - want).abs() < 1e-9 * want, "{what}: {got:e} vs beam theory {want:e}");
    }
}

#[test]
fn steps_of_equal_stiffness_change_nothing() {
    // Every catalogue robot with a stiffness "step" to its own EI, GJ in its middle: same
    // equilibria, in every model.
    let opts = SolveOptions { closed_form: false, ..SolveOptions::default() };
    for case in cases() {
        let stepped = Robot::new(
            case.robot
                .tubes()
                .iter()
                .map(|t| Tube {
                    stiffness_steps: vec![StiffnessStep {
                        from: 0.5 * t.length(),
                        bending: t.bending_stiffness,
                        torsional: t.torsional_stiffness,
                    }],
                    ..t.clone()
                })
                .collect(),
        )
        .unwrap();
        for model in ModelKind::ALL {
            let a = solve(&case.robot, &case.config, model, None, &opts, None).unwrap();
            let b = solve(&stepped, &case.config, model, None, &opts, None).unwrap();
            assert_eq!(a.equilibria.len(), b.equilibria.len(), "{}: {model:?}", case.name);
            let d = (a.selected().shape.tip_position() - b.selected().shape.tip_position()).norm();
            assert!(d < 1e-12, "{}: {model:?} tips {d:e} m apart", case.name);
            let de = (a.selected().energy - b.selected().energy).abs();
            assert!(
                de <= 1e-12 * a.selected().energy.abs().max(1e-9),
                "{}: {model:?} energies {de:e} J apart",
                case.name
            );
        }
    }
}
