//! The closed form's tip-only path against its shape path (the shape integrated on 50 µm steps
//! from the same roots) and against the shooting solver: tips, frames, energies, stability.

use cannula_core::catalogue::{cross_check, pair, paper};
use cannula_core::models::bending_torsion::{ClosedForm, SearchRange, ShootingSolver};
use cannula_core::Problem;
use cannula_core::{Configuration, Robot, Tube};
use std::f64::consts::PI;

fn cases() -> Vec<(&'static str, Robot, Configuration)> {
    let mut v = Vec::new();
    let (r, c) = cross_check();
    v.push(("cross-check", r.clone(), c.clone()));
    let (p, pc) = paper(10.0);
    for (k, a) in [0.0, 1.0, 2.0, PI, 4.0].iter().enumerate() {
        let name = ["paper Δα=0", "paper Δα=1", "paper Δα=2", "paper Δα=π", "paper Δα=4"][k];
        v.push((name, p.clone(), Configuration { alpha: vec![0.3, 0.3 + a], ..pc.clone() }));
    }
    let (q, qc) = pair(12.0, 0.08, 0.05);
    v.push(("pair, winding", q, Configuration { alpha: vec![0.0, 9.0], ..qc }));
    // Negative curvature and a precurvature direction, curves starting behind the plate.
    let t = r.tubes();
    let inner = Tube { precurvature: -t[1].precurvature, precurvature_angle: 0.4, ..t[1].clone() };
    let bent = Robot::new(vec![t[0].clone(), inner]).unwrap();
    v.push(("κ < 0, δ = 0.4", bent, Configuration { alpha: vec![0.5, 2.0], beta: vec![-0.03, -0.06] }));
    // No overlap of the curves: no link.
    let (n, nc) = paper(95.0);
    v.push(("no link", n, nc));
    v
}

#[test]
fn tips_match_the_shape_path_and_the_shooting_solver() {
    for (name, robot, cfg) in cases() {
        let cf = ClosedForm::new(&robot, &cfg).unwrap();
        let fast = cf.tips(2e-3);
        let slow = cf.equilibria(5e-5);
        assert_eq!(fast.len(), slow.len(), "{name}: number of equilibria");
        for f in &fast {
            // Paired by tip (symmetric equilibria have equal energies: their order is arbitrary).
            let dist = |e: &&cannula_core::Equilibrium| (f.tip.position - e.shape.tip_position()).norm();
            let s = slow.iter().min_by(|a, b| dist(a).total_cmp(&dist(b))).unwrap();
            let d = dist(&s);
            assert!(d < 1e-9, "{name}: tip differs by {d:e} m");
            assert!((f.tip.frame - s.shape.tip_frame()).amax() < 1e-8, "{name}: tip frame");
            assert!(
                (f.energy - s.energy).abs() < 1e-8 * s.energy.abs().max(1e-6),
                "{name}: energy {} vs {}",
                f.energy,
                s.energy
            );
            assert_eq!(f.stability.stable, s.stability.stable, "{name}: stability label");
            let top = (f.theta_l / (2.0 * PI)).round() * 2.0 * PI;
            if (f.theta_l - top).abs() < 1e-9 {
                // At rest at the top of the pendulum (θ̃ ≡ 0 mod 2π) the Jacobi field is
                // cosh ω(L − t) exactly; the shape path's finite difference of h is poor there
                // (m → 1).
                let w = (0.5 * cf.a).sqrt();
                let exact = (w * cf.link_length).cosh() + cf.l_eff * w * (w * cf.link_length).sinh();
                assert!(
                    (f.stability.measure - exact).abs() < 1e-9 * exact,
                    "{name}: {} vs {exact}",
                    f.stability.measure
                );
                continue;
            }
            assert!(
                (f.stability.measure - s.stability.measure).abs() < 1e-6 * s.stability.measure.abs().max(1.0),
                "{name}: dh/dθ_L {} vs {} at θ_L {}",
                f.stability.measure,
                s.stability.measure,
                f.theta_l
            );
            assert!(f.convergence.converged);
        }
        // The shooting solver's equilibria: same tips.
        let prob = Problem::new(&robot, &cfg).unwrap();
        let s = ShootingSolver { max_step: 5e-4, ..Default::default() };
        let (num, _) = s.equilibria(&prob, &SearchRange { per_turn: 24, ..Default::default() });
        assert_eq!(num.len(), fast.len(), "{name}: shooting finds {} equilibria", num.len());
        for f in &fast {
            let best =
                num.iter().map(|e| (e.shape.tip_position() - f.tip.position).norm()).fold(f64::INFINITY, f64::min);
            assert!(best < 1e-9, "{name}: nearest shooting tip {best:e} m away");
        }
    }
    // Both kinds of design are exercised: snap-free (one root by bracketing) and not (scan).
    let (p, _) = paper(10.0);
    let (r, c) = cross_check();
    assert!(ClosedForm::new(&r, &c).unwrap().is_snap_free());
    assert!(!ClosedForm::new(&p, &paper(10.0).1).unwrap().is_snap_free());
}

/// The closed form's scan window is bounded a priori: on the link |θ̃'| ≤ √(2A), so the input
/// h(θ_L) − θ_L stays within √(2A)(L + L_eff) of −δ for every tip value (checked on a dense grid
/// over two turns for snap-free, bistable and long designs); a robot whose bound exceeds
/// `MAX_TWIST_TURNS` is refused at once instead of scanned without bound.
#[test]
fn the_root_scan_window_is_bounded_and_absurd_twists_are_refused() {
    use cannula_core::models::bending_torsion::MAX_TWIST_TURNS;
    let designs = [pair(5.0, 0.05, 0.05), pair(20.0, 0.10, 0.10), pair(40.0, 0.20, 0.02), cross_check(), paper(10.0)];
    for (robot, cfg) in &designs {
        let c = ClosedForm::new(robot, cfg).unwrap();
        let bound = (2.0 * c.a).sqrt() * (c.link_length + c.l_eff.abs());
        let worst = (0..=4000)
            .map(|k| -2.0 * PI + 4.0 * PI * k as f64 / 4000.0)
            .map(|x| (c.input_for(x) - x + c.delta).abs())
            .fold(0.0, f64::max);
        assert!(worst <= bound * (1.0 + 1e-9) + 1e-12, "|h − θ_L + δ| reaches {worst} > bound {bound}");
        assert!(worst > 0.05 * bound, "the bound {bound} is far from what h reaches ({worst})");
    }
    // κ = 1e5 /m (a 10 µm radius): the bound is ≈ 10⁴ turns.
    let (robot, cfg) = pair(1e5, 0.10, 0.10);
    let err = ClosedForm::new(&robot, &cfg).unwrap_err().to_string();
    assert!(err.contains("turns") && err.contains(&format!("{MAX_TWIST_TURNS}")), "{err}");
}

/// θ̃(0), θ̃'(0) from one AGM sequence (the scan's evaluation) equal the Jacobi solution on
/// the link at t = 0 (K from the `ellip` crate, the functions from `jacobi`), over four turns of
/// θ_L on the paper's robot and a long link.
#[test]
fn the_scans_evaluation_equals_the_jacobi_solution_at_the_link_start() {
    for (robot, cfg) in [paper(10.0), pair(20.0, 0.15, 0.1)] {
        let cf = ClosedForm::new(&robot, &cfg).unwrap();
        for q in 0..=400 {
            let x = -4.0 * PI + 8.0 * PI * q as f64 / 400.0 + 1e-3;
            let (a, b) = (cf.theta_base(x), cf.theta_at(x, 0.0));
            assert!(
                (a.0 - b.0).abs() < 1e-11 && (a.1 - b.1).abs() < 1e-9 * b.1.abs().max(1.0),
                "θ_L {x}: {a:?} against {b:?}"
            );
        }
    }
}

/// At Δα = π the paper's robot has two stable mirror-image equilibria of equal energy: both
/// paths list the one with the smaller tip value θ_L first (not whichever rounding favours),
/// mirrored in x, and the shape path's order is the tip path's.
#[test]
fn mirror_image_equilibria_of_equal_energy_keep_the_smaller_tip_value_first() {
    let (robot, cfg) = paper(10.0);
    let cfg = Configuration { alpha: vec![0.0, PI], ..cfg };
    let cf = ClosedForm::new(&robot, &cfg).unwrap();
    let tips = cf.tips(1e-3);
    let eqs = cf.equilibria(1e-3);
    assert_eq!(tips.len(), 3);
    let (a, b) = (&tips[0], &tips[1]);
    assert!((a.energy - b.energy).abs() < 1e-12 * a.energy, "{} against {} J", a.energy, b.energy);
    assert!(a.theta_l < b.theta_l && a.stability.stable && b.stability.stable);
    assert!((a.tip.position.x + b.tip.position.x).abs() < 1e-12 && a.tip.position.x > 0.0);
    for (t, e) in tips.iter().zip(&eqs) {
        assert!((t.tip.position - e.shape.tip_position()).norm() < 1e-6, "orders differ");
    }
}
