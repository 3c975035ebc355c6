//! The loaded model against references independent of its code: the unloaded model (its own
//! limit), the large-deflection elastica of a straight cantilever (elliptic integrals), the
//! force and moment balance along the backbone, central finite differences of whole solves
//! (Jacobians, compliance), the linear response to small loads, and the total potential energy
//! evaluated from the shape alone (its first variation vanishes; its Hessian decides
//! stability).

use cannula_core::catalogue::{cross_check, nitinol, paper, real_tubes, three_tube};
use cannula_core::models::bending_torsion::{SearchRange, ShootingSolver, StepChoice};
use cannula_core::models::loaded::{
    LoadedEquilibrium, LoadedInput, LoadedSolver, LoadedStart, LoadedSweeper, Loads, Sensitivities,
};
use cannula_core::section::Section;
use cannula_core::sweep::{Continuation, Input};
use cannula_core::Problem;
use cannula_core::{Configuration, Geometry, Robot, Tube};
use nalgebra::{DMatrix, Matrix3, Rotation3, Vector2, Vector3};
use std::f64::consts::PI;

const STEP: f64 = 2.5e-4;

fn solver() -> LoadedSolver {
    LoadedSolver::of(ShootingSolver { max_step: STEP, ..Default::default() })
}

/// The stable unloaded equilibrium nearest the rigid guess, then continued in the load.
fn loaded(robot: &Robot, cfg: &Configuration, loads: &Loads) -> LoadedEquilibrium {
    let sweeper = LoadedSweeper { solver: solver(), ..Default::default() };
    let eq = sweeper.start(robot, cfg, loads).expect("a stable loaded equilibrium");
    assert!(eq.equilibrium.convergence.converged, "{:?}", eq.equilibrium.convergence);
    eq
}

#[test]
fn without_load_it_is_the_unloaded_model() {
    for (robot, cfg) in [cross_check(), three_tube()] {
        let prob = Problem::new(&robot, &cfg).unwrap();
        let shooting = ShootingSolver { max_step: STEP, ..Default::default() };
        let (eqs, _) = shooting.equilibria(&prob, &SearchRange::default());
        for e in &eqs {
            // From a deliberately wrong start: the tip frame turned by 0.2 rad, tip angles off.
            let start = LoadedStart::from_equilibrium(e).moved(&[0.1, -0.15, 0.05, 0.1, -0.1, 0.05][..3 + robot.len()]);
            let le = solver().solve(&prob, &Loads::none(robot.len()), &start).unwrap();
            let l = &le.equilibrium;
            assert!(l.convergence.converged, "{:?}", l.convergence);
            let d = (l.shape.tip_position() - e.shape.tip_position()).norm();
            assert!(d < 1e-9, "tip differs by {d} m");
            let worst = l.shape.position.iter().zip(&e.shape.position).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
            assert!(worst < 1e-9, "shape differs by {worst} m");
            assert!((l.energy - e.energy).abs() < 1e-12 + 1e-9 * e.energy);
            assert_eq!(l.stability.stable, e.stability.stable, "stability label");
            assert!(le.base_force.norm() < 1e-15 && le.base_moment.norm() < 1e-12);
        }
    }
}

#[test]
fn unstable_equilibria_keep_their_label_without_load() {
    let (robot, cfg) = paper(10.0);
    let c = Configuration { alpha: vec![0.0, PI], ..cfg };
    let sweeper = LoadedSweeper { solver: solver(), ..Default::default() };
    let eqs = sweeper.equilibria(&robot, &c, &Loads::none(2), None).unwrap();
    let stable = eqs.iter().filter(|e| e.equilibrium.stability.stable).count();
    assert!(stable >= 2 && eqs.len() > stable, "{} equilibria, {stable} stable", eqs.len());
}

/// Tip (lateral, axial) of a straight cantilever of length L, stiffness EI under a dead tip
/// force P perpendicular to its axis: with m = k², sin φ₁ = 1/(√2 k),
/// L √(P/EI) = K(m) − F(φ₁|m), lateral = √(EI/P) (K − F(φ₁) − 2 (E(m) − E(φ₁|m))),
/// axial = √(2 EI/P) √(2k² − 1).
fn elastica(ei: f64, l: f64, p: f64) -> (f64, f64) {
    let lhs = l * (p / ei).sqrt();
    let f = |k: f64| {
        let m = k * k;
        let phi1 = (1.0 / (2f64.sqrt() * k)).asin();
        ellip::ellipk(m).unwrap() - ellip::ellipf(phi1, m).unwrap()
    };
    let (mut lo, mut hi) = (1.0 / 2f64.sqrt() + 1e-15, 1.0 - 1e-15);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < lhs {
            lo = mid
        } else {
            hi = mid
        }
    }
    let k = 0.5 * (lo + hi);
    let m = k * k;
    let phi1 = (1.0 / (2f64.sqrt() * k)).asin();
    let kf = ellip::ellipk(m).unwrap() - ellip::ellipf(phi1, m).unwrap();
    let ke = ellip::ellipe(m).unwrap() - ellip::ellipeinc(phi1, m).unwrap();
    ((ei / p).sqrt() * (kf - 2.0 * ke), (2.0 * ei / p).sqrt() * (2.0 * m - 1.0).sqrt())
}

#[test]
fn straight_cantilever_under_a_tip_force_is_the_elastica() {
    let tube = Tube::new(
        "rod",
        Geometry {
            outer_diameter: 1.0e-3,
            inner_diameter: 0.6e-3,
            straight_length: 0.2,
            curved_length: 0.0,
            precurvature: 0.0,
        },
        nitinol(50.0, 0.3),
    );
    let (ei, l) = (tube.bending_stiffness, 0.2);
    let robot = Robot::new(vec![tube]).unwrap();
    let cfg = Configuration { alpha: vec![0.3], beta: vec![0.0] };
    for load in [0.2, 2.0, 8.0] {
        let p = load * ei / (l * l);
        let (lateral, axial) = elastica(ei, l, p);
        // Small-load check of the reference itself: P L³ / 3EI.
        if load < 0.5 {
            assert!((lateral / (p * l.powi(3) / (3.0 * ei)) - 1.0).abs() < 0.1 * load);
        }
        let eq = loaded(&robot, &cfg, &Loads::tip_force(1, Vector3::new(p, 0.0, 0.0)));
        let tip = eq.equilibrium.shape.tip_position();
        let err = (tip - Vector3::new(lateral, 0.0, axial)).norm();
        assert!(err < 1e-9, "PL²/EI = {load}: tip {tip:?} vs elastica ({lateral}, 0, {axial}), error {err} m");
        assert!(eq.equilibrium.stability.stable);
    }
}

/// Loads of every kind on the three-tube robot: a tip force, a tip moment and weights.
fn mixed_loads(robot: &Robot, scale: f64) -> Loads {
    let weights = Loads::weights(robot, &vec![6450.0; robot.len()], Vector3::new(0.0, -9.81 * 50.0, 0.0));
    Loads {
        tip_force: Vector3::new(0.05, -0.08, 0.02) * scale,
        tip_moment: Vector3::new(0.002, 0.001, -0.003) * scale,
        distributed: weights.iter().map(|w| w * scale).collect(),
    }
}

#[test]
fn force_and_moment_balance_along_the_backbone() {
    let (robot, cfg) = three_tube();
    let loads = mixed_loads(&robot, 1.0);
    let eq = loaded(&robot, &cfg, &loads);
    let sh = &eq.equilibrium.shape;
    // Resultant of the loads and their moment about the plate, from the shape alone.
    let mut f = loads.tip_force;
    let mut m = loads.tip_moment + sh.tip_position().cross(&loads.tip_force);
    for k in 1..sh.s.len() {
        let (h, mid) = (sh.s[k] - sh.s[k - 1], 0.5 * (sh.s[k] + sh.s[k - 1]));
        let w: Vector3<f64> =
            sh.tube_tips.iter().zip(&loads.distributed).filter(|(t, _)| mid < **t).map(|(_, w)| *w).sum();
        f += w * h;
        m += 0.5 * (sh.position[k] + sh.position[k - 1]).cross(&w) * h;
    }
    assert!((eq.base_force + f).norm() < 1e-12 * f.norm().max(1.0), "{:?} vs {:?}", eq.base_force, -f);
    // The trapezoid is second order in the node spacing (≤ 0.25 mm).
    assert!((eq.base_moment + m).norm() < 1e-6 * m.norm(), "{:?} vs {:?}", eq.base_moment, -m);
    assert!(eq.load_work().abs() > 0.0 && eq.equilibrium.tip_angles.len() == 3);
}

/// Tip pose of a full solve, warm-started from `from`: position [m] and the distal tube's
/// material frame (the Bishop tip frame turned by the distal tube's tip angle).
fn pose(robot: &Robot, cfg: &Configuration, loads: &Loads, from: &LoadedEquilibrium) -> (Vector3<f64>, Matrix3<f64>) {
    let prob = Problem::new(robot, cfg).unwrap();
    let e = solver().solve(&prob, loads, &from.start).unwrap();
    assert!(e.equilibrium.convergence.converged);
    let sh = &e.equilibrium.shape;
    let distal = (0..robot.len()).max_by(|&a, &b| sh.tube_tips[a].total_cmp(&sh.tube_tips[b])).unwrap();
    let roll = Rotation3::from_axis_angle(&Vector3::z_axis(), e.equilibrium.tip_angles[distal]).into_inner();
    (sh.tip_position(), sh.tip_frame() * roll)
}

/// Central difference of the pose (position, world small rotation) for a change `apply(h)`.
fn central(robot: &Robot, eq: &LoadedEquilibrium, h: f64, apply: &dyn Fn(f64) -> (Configuration, Loads)) -> [f64; 6] {
    let (c1, l1) = apply(h);
    let (c0, l0) = apply(-h);
    let (p1, r1) = pose(robot, &c1, &l1, eq);
    let (p0, r0) = pose(robot, &c0, &l0, eq);
    let dp = (p1 - p0) / (2.0 * h);
    let w = Rotation3::from_matrix(&(r1 * r0.transpose())).scaled_axis() / (2.0 * h);
    [dp.x, dp.y, dp.z, w.x, w.y, w.z]
}

fn assert_column(what: &str, analytic: &[f64], fd: &[f64], tol: f64) {
    let scale = fd.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1e-12);
    for (a, b) in analytic.iter().zip(fd) {
        assert!((a - b).abs() < tol * scale, "{what}: variational {analytic:?} vs central differences {fd:?}");
    }
}

#[test]
fn tip_jacobian_and_compliance_match_central_differences() {
    // Section ends all distinct and in front of the plate (where two coincide, or a curve
    // starts exactly at the plate, the β derivative is one-sided).
    let (robot, cfg) = three_tube();
    let cfg = Configuration { beta: vec![-0.095, -0.128, -0.153], ..cfg };
    sensitivities_match_central_differences(&robot, &cfg);
}

#[test]
fn beta_sensitivities_at_coinciding_section_ends_are_the_forward_differences() {
    // The catalogue's three tubes: the outer curve starts exactly at the plate and the outer
    // tip coincides with the inner curve's start (s = 50 mm). Moving tube j alone distally is
    // what the β columns describe there (the jump of the section above with tube j as below),
    // so they match forward, not central, differences; in both passes alike.
    let (robot, cfg) = three_tube();
    let loads = mixed_loads(&robot, 1.0);
    let eq = loaded(&robot, &cfg, &loads);
    // 1e-6 m, as the central differences of β: the tip angles converge to ~1e-11 rad, which
    // 1e-7 amplified to ~1e-3 in the rotation rows (the roll), the truncation error stays ~1e-6.
    let h = 1e-6;
    let (p0, r0) = pose(&robot, &cfg, &loads, &eq);
    for j in 0..3 {
        let mut c = cfg.clone();
        c.beta[j] += h;
        let (p1, r1) = pose(&robot, &c, &loads, &eq);
        let dp = (p1 - p0) / h;
        let w = Rotation3::from_matrix(&(r1 * r0.transpose())).scaled_axis() / h;
        let fd = [dp.x, dp.y, dp.z, w.x, w.y, w.z];
        assert_column(&format!("∂pose/∂β_{j} (forward)"), eq.sensitivity.beta.column(j).as_slice(), &fd, 1e-4);
    }
}

#[test]
fn tip_jacobian_and_compliance_match_central_differences_for_real_tubes() {
    // A helical outer tube, a middle tube with smoothed ends, an inner tube whose curvature
    // follows a cubic table: the β columns carry the precurvature sliding inside sections.
    let (robot, cfg) = real_tubes();
    sensitivities_match_central_differences(&robot, &cfg);
}

/// ∂pose/∂α, ∂pose/∂β and the compliance of a loaded solve against central differences of
/// whole solves.
fn sensitivities_match_central_differences(robot: &Robot, cfg: &Configuration) {
    let (robot, cfg) = (robot.clone(), cfg.clone());
    let loads = mixed_loads(&robot, 1.0);
    let eq = loaded(&robot, &cfg, &loads);
    let s = &eq.sensitivity;
    for i in 0..3 {
        // 1e-4 rad: the tip angles converge to ~1e-11 rad, which smaller steps would amplify.
        let fd = central(&robot, &eq, 1e-4, &|h| {
            let mut c = cfg.clone();
            c.alpha[i] += h;
            (c, loads.clone())
        });
        assert_column(&format!("∂pose/∂α_{i}"), s.alpha.column(i).as_slice(), &fd, 1e-5);
        let fd = central(&robot, &eq, 1e-6, &|h| {
            let mut c = cfg.clone();
            c.beta[i] += h;
            (c, loads.clone())
        });
        assert_column(&format!("∂pose/∂β_{i}"), s.beta.column(i).as_slice(), &fd, 1e-4);
    }
    for j in 0..6 {
        let fd = central(&robot, &eq, if j < 3 { 1e-4 } else { 1e-5 }, &|h| {
            let mut l = loads.clone();
            if j < 3 {
                l.tip_force[j] += h
            } else {
                l.tip_moment[j - 3] += h
            }
            (cfg.clone(), l)
        });
        let c = s.compliance.expect("the default solver computes the compliance");
        assert_column(&format!("compliance column {j}"), c.column(j).as_slice(), &fd, 1e-5);
    }
    // The Jacobian alone (6 fewer tangent columns): the same equilibrium and the same Jacobian,
    // no compliance, and a predictor that still moves the unknowns along α and β.
    let prob = Problem::new(&robot, &cfg).unwrap();
    let kinematic = solver().returning(Sensitivities::Kinematic).solve(&prob, &loads, &eq.start).unwrap();
    let full = solver().solve(&prob, &loads, &eq.start).unwrap();
    let (k, f) = (&kinematic.sensitivity, &full.sensitivity);
    assert!(k.compliance.is_none() && k.unknowns.ncols() == 6 && f.unknowns.ncols() == 12);
    assert_eq!((&k.alpha, &k.beta), (&f.alpha, &f.beta), "the Jacobian without the compliance columns");
    assert_eq!(k.unknowns, f.unknowns.columns(0, 6), "the predictor along α and β");
    assert_eq!(kinematic.equilibrium, full.equilibrium, "the equilibrium (shape, stability, convergence)");
}

#[test]
fn compliance_is_symmetric_without_load_and_predicts_small_loads() {
    let (robot, cfg) = three_tube();
    let eq = loaded(&robot, &cfg, &Loads::none(3));
    let c = eq.sensitivity.compliance.expect("the default solver computes the compliance");
    let asym = (c - c.transpose()).abs().max();
    assert!(asym < 1e-8 * c.abs().max(), "reciprocity: |C − Cᵀ| = {asym}, |C| = {}", c.abs().max());
    let cp = eq.sensitivity.position_compliance().unwrap();
    assert!(cp.symmetric_eigenvalues().min() > 0.0, "position compliance must be positive definite");
    // Linear response: the tip moves by C δF, with an error quadratic in δF.
    let dir = Vector3::new(0.3, -0.5, 0.2);
    let err = |scale: f64| {
        let f = dir * scale;
        let (p, _) = pose(&robot, &cfg, &Loads::tip_force(3, f), &eq);
        (p - eq.equilibrium.shape.tip_position() - cp * f).norm() / (cp * f).norm()
    };
    let (e1, e2) = (err(1e-3), err(2e-3));
    assert!(e1 < 1e-3, "relative error of the linear response {e1}");
    assert!((e2 / e1 - 2.0).abs() < 0.2, "relative error must grow linearly with the load: {e1}, {e2}");
}

/// Total potential energy from the shape alone, for perturbations of the backbone curvature
/// δu(s) and of the tube angles δψ_i(s) (zero at each actuator): the elastic energy of the
/// perturbed fields minus the work of the tip force and the distributed forces. Curvatures
/// come from the relative rotation of neighbouring frames, positions from the midpoint rule.
fn potential(
    robot: &Robot,
    cfg: &Configuration,
    eq: &LoadedEquilibrium,
    du: &dyn Fn(f64) -> Vector2<f64>,
    dpsi: &dyn Fn(usize, f64) -> (f64, f64),
) -> f64 {
    let layout = cfg.layout(robot);
    let sections: Vec<Section> = layout.segments.iter().map(|g| Section::new(robot, &cfg.beta, g)).collect();
    let sh = &eq.equilibrium.shape;
    let n = robot.len();
    let mut total = 0.0;
    for i in 0..n {
        let gj = robot.tubes()[i].torsional_stiffness;
        let m = 400;
        let h = -cfg.beta[i] / m as f64;
        for q in 0..m {
            let d = sh.dpsi[i][0] + dpsi(i, cfg.beta[i] + (q as f64 + 0.5) * h).1;
            total += 0.5 * gj * d * d * h;
        }
    }
    let (mut r, mut p): (Matrix3<f64>, Vector3<f64>) = (Matrix3::identity(), Vector3::zeros());
    for k in 1..sh.s.len() {
        let (h, mid) = (sh.s[k] - sh.s[k - 1], 0.5 * (sh.s[k] + sh.s[k - 1]));
        let seg = layout.segments.iter().position(|g| mid < g.s1).unwrap_or(layout.segments.len() - 1);
        let w = Rotation3::from_matrix(&(sh.frame[k - 1].transpose() * sh.frame[k])).scaled_axis() / h;
        let u = Vector2::new(w.x, w.y) + du(mid);
        let psi: Vec<f64> = (0..n).map(|i| 0.5 * (sh.psi[i][k] + sh.psi[i][k - 1]) + dpsi(i, mid).0).collect();
        let rate: Vec<f64> = (0..n).map(|i| (sh.psi[i][k] - sh.psi[i][k - 1]) / h + dpsi(i, mid).1).collect();
        let sec = &sections[seg];
        for i in 0..n {
            if sec.present[i] {
                let z = cannula_core::math::rotation::rot2(psi[i], sec.precurvature[i]);
                total += h * (0.5 * sec.ei[i] * (u - z).norm_squared() + 0.5 * sec.gj[i] * rate[i] * rate[i]);
            }
        }
        let step = Rotation3::new(Vector3::new(u.x, u.y, w.z) * h).into_inner();
        let half = Rotation3::new(Vector3::new(u.x, u.y, w.z) * (0.5 * h)).into_inner();
        let pm = p + 0.5 * h * (r * half).column(2);
        let f: Vector3<f64> = (0..n).filter(|&i| sec.present[i]).map(|i| eq.loads.distributed[i]).sum();
        total -= h * f.dot(&pm);
        p += h * (r * half).column(2);
        r *= step;
    }
    total - eq.loads.tip_force.dot(&p)
}

/// Gradient and Hessian of [`potential`] by central differences in a basis: cos(kπs/ℓ) for
/// each curvature component, sin((k + ½)π(s − β_i)/(tip_i − β_i)) for each tube angle.
fn energy_derivatives(robot: &Robot, cfg: &Configuration, eq: &LoadedEquilibrium, nb: usize) -> (f64, f64) {
    let n = robot.len();
    let layout = cfg.layout(robot);
    let ell = layout.length();
    let dim = (2 + n) * nb;
    let en = |v: &[f64]| {
        let du = |s: f64| {
            let mut d = Vector2::zeros();
            for k in 0..nb {
                let c = (k as f64 * PI * s / ell).cos();
                d += Vector2::new(v[k], v[nb + k]) * c;
            }
            d
        };
        let dpsi = |i: usize, s: f64| {
            let l = layout.tips[i] - cfg.beta[i];
            let mut d = (0.0, 0.0);
            if s < layout.tips[i] {
                for k in 0..nb {
                    let w = (k as f64 + 0.5) * PI / l;
                    let c = v[(2 + i) * nb + k];
                    d.0 += c * (w * (s - cfg.beta[i])).sin();
                    d.1 += c * w * (w * (s - cfg.beta[i])).cos();
                }
            }
            d
        };
        potential(robot, cfg, eq, &du, &dpsi)
    };
    let (eps_u, eps_psi) = (0.05, 1e-3);
    let eps: Vec<f64> = (0..dim).map(|a| if a < 2 * nb { eps_u } else { eps_psi }).collect();
    let at = |pairs: &[(usize, f64)]| {
        let mut v = vec![0.0; dim];
        for &(a, s) in pairs {
            v[a] += s * eps[a];
        }
        en(&v)
    };
    let e0 = at(&[]);
    let mut grad = 0.0f64;
    let mut hess = DMatrix::zeros(dim, dim);
    for a in 0..dim {
        grad = grad.max(((at(&[(a, 1.0)]) - at(&[(a, -1.0)])) / (2.0 * eps[a])).abs() * eps[a]);
        for b in a..dim {
            let val = if a == b {
                (at(&[(a, 1.0)]) - 2.0 * e0 + at(&[(a, -1.0)])) / (eps[a] * eps[a])
            } else {
                (at(&[(a, 1.0), (b, 1.0)]) - at(&[(a, 1.0), (b, -1.0)]) - at(&[(a, -1.0), (b, 1.0)])
                    + at(&[(a, -1.0), (b, -1.0)]))
                    / (4.0 * eps[a] * eps[b])
            };
            hess[(a, b)] = val * eps[a] * eps[b];
            hess[(b, a)] = val * eps[a] * eps[b];
        }
    }
    (grad, hess.symmetric_eigenvalues().min())
}

#[test]
fn loaded_equilibria_are_stationary_and_stability_matches_the_energy_hessian() {
    let (robot, cfg) = paper(10.0);
    let c = Configuration { alpha: vec![0.0, PI], ..cfg };
    let loads = Loads::tip_force(2, Vector3::new(0.15, 0.1, -0.05));
    let sweeper = LoadedSweeper { solver: solver(), ..Default::default() };
    let eqs = sweeper.equilibria(&robot, &c, &loads, None).unwrap();
    let mut seen = (false, false);
    for e in &eqs {
        let (grad, min_eig) = energy_derivatives(&robot, &c, e, 3);
        // The unloaded shape under the same load is not an equilibrium: its first variation is
        // the yardstick of "vanishes".
        let prob = Problem::new(&robot, &c).unwrap();
        let unloaded = solver().solve(&prob, &Loads::none(2), &e.start).unwrap();
        let off = LoadedEquilibrium { loads: loads.clone(), ..unloaded };
        let (grad_off, _) = energy_derivatives(&robot, &c, &off, 3);
        assert!(grad < 1e-3 * grad_off, "first variation {grad} J vs {grad_off} J off equilibrium");
        assert_eq!(
            e.equilibrium.stability.stable,
            min_eig > 0.0,
            "conjugate-point test (det {}) vs Hessian λ_min {min_eig}",
            e.equilibrium.stability.measure
        );
        if e.equilibrium.stability.stable {
            seen.0 = true
        } else {
            seen.1 = true
        }
    }
    assert!(seen.0 && seen.1, "need stable and unstable loaded equilibria, got {}", eqs.len());
}

#[test]
fn an_unloaded_sweep_through_the_loaded_model_finds_the_same_fold() {
    let (robot, cfg) = paper(10.0);
    let values = cannula_core::sweep::ramp(0.0, 2.0 * PI, 5f64.to_radians(), false);
    let reference = {
        let c = Continuation { solver: ShootingSolver { max_step: STEP, ..Default::default() }, ..Default::default() };
        let start = c.start(&robot, &Input::Alpha(1).apply(&cfg, values[0])).unwrap();
        c.sweep(&robot, &cfg, Input::Alpha(1), &values, start).unwrap()
    };
    let sweeper = LoadedSweeper { solver: solver(), ..Default::default() };
    let none = Loads::none(2);
    let (c0, _) = LoadedInput::Alpha(1).apply(&cfg, &none, values[0]);
    let start = sweeper.start(&robot, &c0, &none).unwrap();
    let sweep = sweeper.sweep(&robot, (&cfg, &none), LoadedInput::Alpha(1), &values, start, &|_| {}).unwrap();
    assert!(!reference.snaps.is_empty(), "the paper's robot snaps on this sweep");
    assert_eq!(sweep.snaps.len(), reference.snaps.len());
    let (a, b) = (sweep.snaps[0].at, reference.snaps[0].at);
    assert!((a - b).abs() < 1e-6, "fold at {a} (loaded model) vs {b} (unloaded)");
    // Under a load the fold moves.
    let f = Loads::tip_force(2, Vector3::new(0.0, 0.3, 0.0));
    let start = sweeper.start(&robot, &c0, &f).unwrap();
    let pushed = sweeper.sweep(&robot, (&cfg, &f), LoadedInput::Alpha(1), &values, start, &|_| {}).unwrap();
    assert!(pushed.snaps.iter().all(|s| (s.at - b).abs() > 1e-4), "a 0.3 N load moves the fold");
}

/// A twisting moment at the tip of the paper's bistable robot, ramped up and back: the robot
/// snaps when its branch ends (the fold bisected in the load scale) and stays on the other
/// branch when the moment is removed.
#[test]
fn a_load_sweep_snaps_at_a_fold_and_keeps_the_other_branch() {
    let (robot, cfg) = paper(10.0);
    let values = cannula_core::sweep::ramp(0.0, 2.0 * PI, 5f64.to_radians(), false);
    let c = Continuation { solver: ShootingSolver { max_step: STEP, ..Default::default() }, ..Default::default() };
    let start = c.start(&robot, &Input::Alpha(1).apply(&cfg, values[0])).unwrap();
    let fold = c.sweep(&robot, &cfg, Input::Alpha(1), &values, start).unwrap().snaps[0].at;
    let sweeper = LoadedSweeper { solver: solver(), ..Default::default() };
    let at = Input::Alpha(1).apply(&cfg, fold - 0.1);
    let none = Loads::none(2);
    let s0 = sweeper.start(&robot, &at, &none).unwrap();
    let tangent = s0.equilibrium.shape.tip_frame().column(2).into_owned();
    let loads = Loads { tip_moment: -0.2 * tangent, ..none };
    let scale = cannula_core::sweep::ramp(0.0, 1.0, 0.05, true);
    let first = s0.equilibrium.shape.tip_position();
    let sw = sweeper.sweep(&robot, (&at, &loads), LoadedInput::LoadScale, &scale, s0, &|_| {}).unwrap();
    assert_eq!(sw.snaps.len(), 1, "one snap on the way up, none back");
    let snap = &sw.snaps[0];
    assert!(snap.bracket <= sweeper.fold_tolerance && snap.at > 0.0 && snap.at < 1.0, "fold at t = {}", snap.at);
    assert!(snap.after.equilibrium.stability.stable && snap.before.equilibrium.stability.stable);
    assert!(snap.energy_released.is_nan(), "a dead moment has no potential: the energy change is undefined");
    let last = sw.steps.last().unwrap();
    assert_eq!(last.value, 0.0);
    let moved = (last.equilibrium.equilibrium.shape.tip_position() - first).norm();
    assert!(moved > 1e-3, "unloaded again, the robot stays on the other branch ({moved} m from the start)");
}

/// The `tip-load` scene's loads on the catalogue three-tube robot: 0.3 N along +x at the tip and
/// the tubes' weight (nitinol, gravity along −z), at α = `alpha_deg`, β of the scene.
fn tip_load(alpha_deg: [f64; 3]) -> (Robot, Configuration, Loads) {
    let (robot, mut cfg) = three_tube();
    cfg.alpha = alpha_deg.iter().map(|a| a.to_radians()).collect();
    let weight = Loads::weights(&robot, &[cannula_core::models::loaded::NITINOL_DENSITY; 3], -9.81 * Vector3::z());
    let loads = Loads { distributed: weight, ..Loads::tip_force(3, Vector3::new(0.3, 0.0, 0.0)) };
    (robot, cfg, loads)
}

/// The load scale swept from `from` (stable, at the scale `values[0]`) through `values`.
fn load_sweep(
    sweeper: &LoadedSweeper,
    (robot, cfg, loads): (&Robot, &Configuration, &Loads),
    values: &[f64],
    from: LoadedEquilibrium,
) -> cannula_core::sweep::Sweep<LoadedEquilibrium, LoadedInput> {
    sweeper.sweep(robot, (cfg, loads), LoadedInput::LoadScale, values, from, &|_| {}).unwrap()
}

/// Ramped from no load, the robot's unloaded branch ends at a fold before the full load; the
/// stable state it snaps to is then followed to the full load. The search of equilibria under
/// the full load lists that state, and a start finds it (before, both found nothing: the ramp
/// from each unloaded equilibrium stopped at the fold).
#[test]
fn a_state_past_a_fold_of_the_load_ramp_is_found() {
    let (robot, cfg, loads) = tip_load([120.0, -120.0, 0.0]);
    let sweeper = LoadedSweeper::default();
    let none = Loads::none(3);
    let free = sweeper.start(&robot, &cfg, &none).unwrap();
    let up: Vec<f64> = (0..=100).map(|k| f64::from(k) / 100.0).collect();
    let sweep = load_sweep(&sweeper, (&robot, &cfg, &loads), &up, free);
    assert_eq!(sweep.snaps.len(), 1, "the unloaded branch folds once on the way to the full load");
    let at = sweep.snaps[0].at;
    assert!(at > 0.0 && at < 1.0 && sweep.snaps[0].energy_released > 0.0, "fold at t = {at}");
    let end = &sweep.steps.last().unwrap().equilibrium;
    assert!(end.equilibrium.stability.stable);
    let listed = sweeper.equilibria(&robot, &cfg, &loads, None).unwrap();
    let tip = end.equilibrium.shape.tip_position();
    let miss = |e: &LoadedEquilibrium| (e.equilibrium.shape.tip_position() - tip).norm();
    let found = listed.iter().map(miss).fold(f64::INFINITY, f64::min);
    assert!(found < 1e-9, "the state past the fold is {found:e} m from every listed equilibrium");
    let start = sweeper.start(&robot, &cfg, &loads).unwrap();
    assert!(start.equilibrium.stability.stable && miss(&start) < 1e-9, "the start is that state");
}

/// A stable state whose branch, unloaded step by step, ends at a fold before zero load: no
/// unloaded equilibrium continues into it, and the search lists it beside the ramped one
/// (before, it listed the ramped one alone; a study's continuation in α landed on the other).
#[test]
fn a_branch_born_under_load_is_listed() {
    let (robot, cfg, loads) = tip_load([-120.0, 120.0, 0.0]);
    let sweeper = LoadedSweeper::default();
    let listed = sweeper.equilibria(&robot, &cfg, &loads, None).unwrap();
    let down: Vec<f64> = (0..=100).rev().map(|k| f64::from(k) / 100.0).collect();
    let born: Vec<&LoadedEquilibrium> = listed
        .iter()
        .filter(|e| e.equilibrium.stability.stable)
        .filter(|e| !load_sweep(&sweeper, (&robot, &cfg, &loads), &down, (*e).clone()).snaps.is_empty())
        .collect();
    assert_eq!(born.len(), 1, "one stable state whose branch folds on the way to zero load");
    let ramped = sweeper.start(&robot, &cfg, &loads).unwrap();
    let apart = (born[0].equilibrium.shape.tip_position() - ramped.equilibrium.shape.tip_position()).norm();
    assert!(apart > 1e-3, "it is another state than the ramped one ({apart} m)");
    let stable = listed.iter().filter(|e| e.equilibrium.stability.stable).count();
    assert!(stable >= 2, "{stable} stable states listed");
}

/// The loaded model integrates with the solver's integrator: under mixed loads (tip force, tip
/// moment, weights), RK6 at a 2 mm step lands within 1e-10 m of a 0.125 mm RK4 reference, more
/// than ten times closer than RK4 at the same step (sixth against fourth order), and RK8 at a
/// 6 mm step within 1e-11 m of RK6 at 0.25 mm, ten times closer than RK6 at 6 mm.
#[test]
fn loaded_model_uses_the_solvers_integrator() {
    use cannula_core::models::bending_torsion::Integrator;
    let (robot, cfg) = three_tube();
    let loads = mixed_loads(&robot, 1.0);
    let tip = |integrator: Integrator, max_step: f64| {
        let s = LoadedSolver::of(ShootingSolver { max_step, integrator, ..ShootingSolver::default() });
        let prob = Problem::new(&robot, &cfg).unwrap();
        let free = s.shooting.solve_from(&prob, &cfg.alpha);
        let e = s.solve_ramped(&prob, &loads, (&Loads::none(3), &LoadedStart::from_equilibrium(&free))).unwrap();
        assert!(e.equilibrium.convergence.converged && e.equilibrium.stability.stable);
        e.equilibrium.shape.tip_position()
    };
    let reference = tip(Integrator::Rk4, 1.25e-4);
    let (e6, e4) = ((tip(Integrator::Rk6, 2e-3) - reference).norm(), (tip(Integrator::Rk4, 2e-3) - reference).norm());
    eprintln!("2 mm steps under load: RK6 {e6:.1e} m, RK4 {e4:.1e} m from the reference");
    assert!(e6 < 1e-10 && e6 < e4 / 10.0, "RK6 {e6:e} m, RK4 {e4:e} m");
    // Eighth against sixth order at a 6 mm step, against RK6 at 0.25 mm.
    let fine = tip(Integrator::Rk6, 2.5e-4);
    let (e8, e6) = ((tip(Integrator::Rk8, 6e-3) - fine).norm(), (tip(Integrator::Rk6, 6e-3) - fine).norm());
    eprintln!("6 mm steps under load: RK8 {e8:.1e} m, RK6 {e6:.1e} m from RK6 at 0.25 mm");
    assert!(e8 < 1e-11 && e8 < e6 / 10.0, "RK8 {e8:e} m, RK6 {e6:e} m");
}

/// A warm start predicted from a neighbouring equilibrium carries that equilibrium's Newton
/// matrix, and the solve takes chord steps with it on passes without tangents: it lands on the
/// same equilibrium as Newton's steps from the same start (to the residual's tolerance), and a
/// start whose matrix is wrong still converges (the chord steps give way to Newton's).
#[test]
fn chord_steps_from_a_prediction_reach_the_newton_solution() {
    let (robot, cfg) = three_tube();
    let loads = mixed_loads(&robot, 1.0);
    let from = loaded(&robot, &cfg, &loads);
    let mut next = cfg.clone();
    next.alpha[2] += 0.02;
    next.beta[1] += 0.5e-3;
    let prob = Problem::new(&robot, &next).unwrap();
    let guess = from.sensitivity.predict(&from.start, (&cfg, &loads), (&next, &loads));
    let matrix = guess.chord.clone().expect("a prediction carries the Newton matrix");
    assert_eq!(matrix, from.sensitivity.newton);
    let newton = solver().solve(&prob, &loads, &LoadedStart { chord: None, ..guess.clone() }).unwrap();
    let bad = LoadedStart { chord: Some(&matrix * 50.0), ..guess.clone() };
    for (what, start) in [("chord", guess), ("a wrong matrix", bad)] {
        let e = solver().solve(&prob, &loads, &start).unwrap();
        let c = &e.equilibrium.convergence;
        assert!(c.converged && c.residual < 1e-12, "{what}: {c:?}");
        assert!(e.equilibrium.stability.stable, "{what}");
        let d = (e.equilibrium.shape.tip_position() - newton.equilibrium.shape.tip_position()).norm();
        assert!(d < 1e-11, "{what}: tip {d} m from Newton's");
        let dj = (&e.sensitivity.beta - &newton.sensitivity.beta).amax();
        assert!(dj < 1e-7 * newton.sensitivity.beta.amax(), "{what}: tip Jacobian differs by {dj}");
    }
}

/// The step chosen for a tip accuracy under the loads reaches it against a 20 µm reference at
/// every probe, with RK4 (to 1e-8 m), RK6 and RK8; the integrator chosen by the work per pass
/// reaches it too, with no work above 1/0.9 of any other's that reaches it.
#[test]
fn the_step_chosen_under_load_reaches_the_accuracy_under_load() {
    use cannula_core::models::bending_torsion::Integrator;
    let (robot, cfg) = three_tube();
    let loads = mixed_loads(&robot, 2.0);
    let cfgs: Vec<Configuration> = (0..3)
        .map(|k| Configuration { alpha: vec![0.0, 0.7 * k as f64, -0.4 * k as f64], beta: cfg.beta.clone() })
        .collect();
    let tip = |s: ShootingSolver, c: &Configuration| {
        let sw = LoadedSweeper::default().with_solver(s);
        sw.start(&robot, c, &loads).unwrap().equilibrium.shape.tip_position()
    };
    let error = |s: ShootingSolver| {
        let reference = ShootingSolver { max_step: 2e-5, integrator: Integrator::Rk6, ..s };
        cfgs.iter().map(|c| (tip(s, c) - tip(reference, c)).norm()).fold(0.0, f64::max)
    };
    let work = |s: &ShootingSolver| -> f64 {
        cfgs.iter().map(|c| s.pass_work(&Problem::new(&robot, c).unwrap())).sum::<usize>() as f64
    };
    for accuracy in [1e-6, 1e-8, 1e-10] {
        let any = LoadedSweeper::default().for_accuracy_any_on(&robot, &cfgs, &loads, accuracy).unwrap();
        let err = error(any.solver);
        eprintln!(
            "any, {accuracy:e} m: {:?} at {:.3} mm ({err:.1e} m)",
            any.solver.integrator,
            any.solver.max_step * 1e3
        );
        assert!(any.reached && err <= accuracy, "{accuracy:e} m: {:?} gives {err:.1e} m", any.solver);
        let integrators: &[Integrator] = if accuracy < 1e-8 {
            &[Integrator::Rk6, Integrator::Rk8]
        } else {
            &[Integrator::Rk4, Integrator::Rk6, Integrator::Rk8]
        };
        for &integrator in integrators {
            let base = ShootingSolver { integrator, ..ShootingSolver::default() };
            let sw = LoadedSweeper::default().with_solver(base);
            let choices =
                cfgs.iter().map(|c| sw.for_accuracy(&Problem::new(&robot, c).unwrap(), &loads, accuracy).unwrap());
            let choice = StepChoice::finest(choices).unwrap();
            assert!(choice.reached && choice.solver.integrator == integrator);
            let (w_any, w) = (work(&any.solver), work(&choice.solver));
            assert!(
                0.9 * w_any <= w,
                "{accuracy:e} m: chosen {:?} {w_any} vs {integrator:?} {w}",
                any.solver.integrator
            );
            let err = error(choice.solver);
            assert!(
                err <= accuracy,
                "{integrator:?} at {accuracy:e} m: step {} mm, error {err:e} m",
                choice.solver.max_step * 1e3
            );
            let unloaded = base.for_accuracy_on(&robot, &cfgs, accuracy).unwrap().solver;
            let err = error(unloaded);
            eprintln!(
                "{integrator:?}, {accuracy:e} m: {:.3} mm under load ({:.1e} m); {:.3} mm without it ({err:.1e} m under load)",
                choice.solver.max_step * 1e3,
                choice.estimated_error,
                unloaded.max_step * 1e3
            );
        }
    }
}
