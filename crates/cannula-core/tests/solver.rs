//! Solver core against independent references beyond the catalogue (`tests/catalogue.rs`):
//! closed form against the shooting solver shape by shape, energy minimality against a
//! finite-difference Hessian of the energy functional, the transmission model against
//! `model.md`'s two-tube formula, the snap-free test against sweeps, and the paper's long
//! cannula.

use cannula_core::catalogue::{cross_check, pair, paper, three_tube};
use cannula_core::models::bending_torsion::{ClosedForm, SearchRange, ShootingSolver, ROOT_SAMPLES};
use cannula_core::models::{bending_only, transmission};
use cannula_core::section::Section;
use cannula_core::sweep::{ramp, rotation_check, Continuation, Input};
use cannula_core::Problem;
use cannula_core::{Configuration, Equilibrium, Robot, Tube};
use nalgebra::Vector3;
use std::f64::consts::PI;

const STEP: f64 = 2.5e-4;

fn solver() -> ShootingSolver {
    ShootingSolver { max_step: STEP, ..Default::default() }
}

fn numeric_all(robot: &Robot, cfg: &Configuration) -> Vec<Equilibrium> {
    let prob = Problem::new(robot, cfg).unwrap();
    let (eqs, _) = solver().equilibria(&prob, &SearchRange { per_turn: 24, ..Default::default() });
    let mut eqs = eqs;
    eqs.sort_by(|a, b| a.tip_angles[1].partial_cmp(&b.tip_angles[1]).unwrap());
    eqs
}

/// Closed form and numerical solver: same equilibria, θ(s) to 1e-9 rad, tips to 1e-9 m.
fn assert_closed_form_matches_numeric(robot: &Robot, cfg: &Configuration, expect_several: bool) {
    let cf = {
        let mut v = ClosedForm::new(robot, cfg).unwrap().equilibria(STEP);
        v.sort_by(|a, b| a.tip_angles[1].partial_cmp(&b.tip_angles[1]).unwrap());
        v
    };
    let num = numeric_all(robot, cfg);
    assert_eq!(cf.len(), num.len(), "number of equilibria: closed form {} vs numeric {}", cf.len(), num.len());
    if expect_several {
        assert!(cf.len() >= 2, "expected several equilibria, got {}", cf.len());
    }
    for (a, b) in cf.iter().zip(&num) {
        assert_eq!(a.shape.s.len(), b.shape.s.len());
        for k in 0..a.shape.s.len() {
            assert!((a.shape.s[k] - b.shape.s[k]).abs() < 1e-12);
            let ta = a.shape.psi[1][k] - a.shape.psi[0][k];
            let tb = b.shape.psi[1][k] - b.shape.psi[0][k];
            assert!((ta - tb).abs() < 1e-9, "θ at s = {}: {ta} vs {tb}", a.shape.s[k]);
        }
        let d = (a.shape.tip_position() - b.shape.tip_position()).amax();
        assert!(d < 1e-9, "tip differs by {d} m");
        assert_eq!(a.stability.stable, b.stability.stable, "stability label");
        assert!((a.energy - b.energy).abs() < 1e-9 * a.energy.abs().max(1e-6), "energy {} vs {}", a.energy, b.energy);
    }
}

#[test]
fn closed_form_equals_numeric_single_equilibrium_cases() {
    let (robot, cfg) = cross_check();
    for &da in &[0.0, 1.0, 2.5, PI, 4.0, -2.0] {
        let c = Configuration { alpha: vec![da, 0.0], ..cfg.clone() };
        assert_closed_form_matches_numeric(&robot, &c, false);
    }
}

#[test]
fn closed_form_equals_numeric_with_several_equilibria() {
    // The paper's full-overlap robot fails the snap-free test: three equilibria near Δα = π.
    let (robot, cfg) = paper(10.0);
    let c = Configuration { alpha: vec![0.0, PI], ..cfg.clone() };
    assert_closed_form_matches_numeric(&robot, &c, true);
    // A longer pair without transmission, λ ≈ 4: several branches.
    let (robot, cfg) = pair(14.0, 0.15, 0.0);
    let c = Configuration { alpha: vec![0.0, 3.0], ..cfg };
    assert_closed_form_matches_numeric(&robot, &c, true);
}

/// Energy functional of `model.md` evaluated independently of the solvers, for the twist of
/// `e` plus a perturbation δ_i(s) that vanishes at each actuator (admissible).
fn energy_with(robot: &Robot, cfg: &Configuration, e: &Equilibrium, delta: &dyn Fn(usize, f64) -> (f64, f64)) -> f64 {
    let layout = cfg.layout(robot);
    let n = robot.len();
    let mut total = 0.0;
    // Behind the plate: ψ_i linear from α_i; ½ GJ ∫ (ψ' + δ')² by the midpoint rule.
    for i in 0..n {
        let gj = robot.tubes()[i].torsional_stiffness;
        let m = 2000;
        let h = -cfg.beta[i] / m as f64;
        for q in 0..m {
            let s = cfg.beta[i] + (q as f64 + 0.5) * h;
            let d = e.shape.dpsi[i][0] + delta(i, s).1;
            total += 0.5 * gj * d * d * h;
        }
    }
    let sh = &e.shape;
    let mechs: Vec<Section> = layout.segments.iter().map(|g| Section::new(robot, &cfg.beta, g)).collect();
    let integrand = |k: usize, mech: &Section| -> f64 {
        let s = sh.s[k];
        let psi: Vec<f64> =
            (0..n).map(|i| sh.psi[i][k] + if s < layout.tips[i] { delta(i, s).0 } else { 0.0 }).collect();
        let dpsi: Vec<f64> =
            (0..n).map(|i| sh.dpsi[i][k] + if s < layout.tips[i] { delta(i, s).1 } else { 0.0 }).collect();
        mech.energy(s, &psi, &dpsi)
    };
    // Trapezoid on each step, with the constants of the segment that holds the step.
    for k in 1..sh.s.len() {
        let h = sh.s[k] - sh.s[k - 1];
        let mid = 0.5 * (sh.s[k] + sh.s[k - 1]);
        let seg = layout.segments.iter().position(|g| mid < g.s1).unwrap_or(layout.segments.len() - 1);
        total += 0.5 * h * (integrand(k - 1, &mechs[seg]) + integrand(k, &mechs[seg]));
    }
    total
}

/// δ_i(s) = Σ_k c_ik sin((k − ½)π (s − β_i)/(tip_i − β_i)): zero at the actuator, free at the tip.
fn basis(cfg: &Configuration, tips: &[f64], coef: &[Vec<f64>]) -> impl Fn(usize, f64) -> (f64, f64) {
    let beta = cfg.beta.clone();
    let tips = tips.to_vec();
    let coef = coef.to_vec();
    move |i, s| {
        let l = tips[i] - beta[i];
        let mut v = (0.0, 0.0);
        for (k, c) in coef[i].iter().enumerate() {
            let w = (k as f64 + 0.5) * PI / l;
            v.0 += c * (w * (s - beta[i])).sin();
            v.1 += c * w * (w * (s - beta[i])).cos();
        }
        v
    }
}

fn hessian_min_eig(robot: &Robot, cfg: &Configuration, e: &Equilibrium, nb: usize) -> f64 {
    let n = robot.len();
    let tips = cfg.layout(robot).tips;
    let dim = n * nb;
    let eps = 1e-3;
    let coef = |v: &[f64]| -> Vec<Vec<f64>> { (0..n).map(|i| v[i * nb..(i + 1) * nb].to_vec()).collect() };
    let en = |v: &[f64]| energy_with(robot, cfg, e, &basis(cfg, &tips, &coef(v)));
    let e0 = en(&vec![0.0; dim]);
    let mut h = nalgebra::DMatrix::zeros(dim, dim);
    for a in 0..dim {
        for b in a..dim {
            let mut v = vec![0.0; dim];
            let f = |sa: f64, sb: f64, v: &mut Vec<f64>| {
                v.iter_mut().for_each(|x| *x = 0.0);
                v[a] += sa * eps;
                v[b] += sb * eps;
                en(v)
            };
            let val = if a == b {
                (f(0.5, 0.5, &mut v) - 2.0 * e0 + f(-0.5, -0.5, &mut v)) / (eps * eps)
            } else {
                (f(1.0, 1.0, &mut v) - f(1.0, -1.0, &mut v) - f(-1.0, 1.0, &mut v) + f(-1.0, -1.0, &mut v))
                    / (4.0 * eps * eps)
            };
            h[(a, b)] = val;
            h[(b, a)] = val;
        }
    }
    h.symmetric_eigenvalues().min()
}

#[test]
fn stable_equilibria_are_energy_minima_and_unstable_ones_are_not() {
    let (robot, cfg) = paper(10.0);
    let c = Configuration { alpha: vec![0.0, PI], ..cfg };
    let eqs = ClosedForm::new(&robot, &c).unwrap().equilibria(STEP);
    assert!(eqs.len() >= 3, "{} equilibria", eqs.len());
    let mut seen = (false, false);
    for e in &eqs {
        let min_eig = hessian_min_eig(&robot, &c, e, 4);
        // The energy the solver reports matches the independent functional.
        let e_indep = energy_with(&robot, &c, e, &|_, _| (0.0, 0.0));
        assert!((e_indep - e.energy).abs() < 1e-6 * e.energy, "energy {} vs functional {e_indep}", e.energy);
        if e.stability.stable {
            seen.0 = true;
            assert!(min_eig > 0.0, "stable equilibrium has a descent direction (λ_min = {min_eig})");
            // And one-sided: random admissible perturbations raise the energy.
            let tips = c.layout(&robot).tips;
            for q in 0..6 {
                let coef: Vec<Vec<f64>> =
                    (0..2).map(|i| (0..3).map(|k| 1e-3 * ((q * 7 + i * 3 + k) as f64 * 1.7).sin()).collect()).collect();
                let ep = energy_with(&robot, &c, e, &basis(&c, &tips, &coef));
                assert!(ep > e_indep, "perturbation {q} lowered the energy");
            }
        } else {
            seen.1 = true;
            assert!(min_eig < 0.0, "unstable equilibrium has no descent direction (λ_min = {min_eig})");
        }
    }
    assert!(seen.0 && seen.1, "need both stable and unstable cases");
}

#[test]
fn three_tube_equilibria_converge_with_stability_and_hessian_agreeing() {
    let (robot, cfg) = three_tube();
    let prob = Problem::new(&robot, &cfg).unwrap();
    let (eqs, _) = solver().equilibria(&prob, &SearchRange::default());
    assert!(!eqs.is_empty());
    for e in &eqs {
        assert!(e.convergence.converged, "{:?}", e.convergence);
        let min_eig = hessian_min_eig(&robot, &cfg, e, 3);
        assert_eq!(e.stability.stable, min_eig > 0.0, "det test {} vs Hessian λ_min {min_eig}", e.stability.measure);
    }
}

#[test]
fn transmission_model_matches_model_md_two_tube_formula() {
    let (robot, cfg) = paper(10.0);
    let t = robot.tubes();
    let (ei1, ei2, gj1, gj2) =
        (t[0].bending_stiffness, t[1].bending_stiffness, t[0].torsional_stiffness, t[1].torsional_stiffness);
    for &da in &[0.5, 2.0, 3.5] {
        let c = Configuration { alpha: vec![0.0, da], ..cfg.clone() };
        let layout = c.layout(&robot);
        let d1 = layout.curve_starts[0].max(0.0) - c.beta[0];
        let d2 = layout.curve_starts[1].max(0.0) - c.beta[1];
        let k = d1 / gj1 + d2 / gj2;
        let lc = layout.tips[0].min(layout.tips[1]) - layout.curve_starts[0].max(layout.curve_starts[1]).max(0.0);
        let f = |th: f64| {
            (th - da).powi(2) / (2.0 * k)
                + 0.5 * lc * ei1 * ei2 / (ei1 + ei2) * (9.9f64.powi(2) + 13.8f64.powi(2) - 2.0 * 9.9 * 13.8 * th.cos())
        };
        // Brute-force global minimum on a fine grid.
        let best = (0..200_000)
            .map(|q| da - 2.0 * PI + 4.0 * PI * q as f64 / 200_000.0)
            .min_by(|a, b| f(*a).partial_cmp(&f(*b)).unwrap())
            .unwrap();
        let sol = transmission::solve(&robot, &c, STEP, 12).unwrap();
        let e = &sol[0];
        let theta = e.tip_angles[1] - e.tip_angles[0];
        assert!((theta - best).abs() < 1e-4, "θ = {theta}, brute force {best}");
        assert!(e.stability.stable && e.convergence.converged);
    }
}

#[test]
fn snap_free_test_agrees_with_sweeps_and_folds_match_closed_form() {
    let cont = Continuation { solver: ShootingSolver { max_step: 5e-4, ..Default::default() }, ..Default::default() };
    // Safe: short overlap (λ small).
    let (safe, cfg_safe) = pair(8.0, 0.05, 0.03);
    let tt = ClosedForm::new(&safe, &cfg_safe).unwrap();
    assert!(tt.is_snap_free(), "λ = {}, b = {}", tt.lambda(), tt.b());
    // Unsafe: the paper's full-overlap robot.
    let (unsafe_, cfg_unsafe) = paper(10.0);
    let tu = ClosedForm::new(&unsafe_, &cfg_unsafe).unwrap();
    assert!(!tu.is_snap_free(), "λ = {}, b = {}", tu.lambda(), tu.b());
    let values = ramp(0.0, 2.0 * PI, 2.0 * PI / 180.0, true);
    let sw = cont.sweep(&safe, &cfg_safe, Input::Alpha(1), &values, cont.start(&safe, &cfg_safe).unwrap()).unwrap();
    assert!(sw.snaps.is_empty(), "snap-free design snapped {} times", sw.snaps.len());
    let sw = cont
        .sweep(&unsafe_, &cfg_unsafe, Input::Alpha(1), &values, cont.start(&unsafe_, &cfg_unsafe).unwrap())
        .unwrap();
    assert!(sw.snaps.len() >= 2, "unsafe design: {} snaps", sw.snaps.len());
    // Folds of the closed form's branch diagram (input values where dΔα/dθ_L = 0).
    let folds: Vec<f64> = tu.folds(-PI, 2000).iter().map(|f| f.1).collect();
    assert!(!folds.is_empty());
    for s in &sw.snaps {
        let nearest = folds
            .iter()
            .flat_map(|f| (-2..=2).map(move |j| f + 2.0 * PI * j as f64))
            .map(|f| (f - s.at).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-6, "snap at {} is {nearest} rad from a closed-form fold", s.at);
        assert!(s.energy_released > 0.0, "a snap releases energy");
        assert!(s.after.stability.stable);
    }
    // Hysteresis: going up and coming down snap at different inputs.
    let up: Vec<f64> =
        sw.snaps.iter().filter(|s| s.before.tip_angles[1] < s.after.tip_angles[1] + 10.0).map(|s| s.at).collect();
    assert!(up.len() >= 2);
    let (a, b) = (sw.snaps[0].at, sw.snaps[sw.snaps.len() - 1].at);
    assert!((a - b).abs() > 0.1, "up-sweep snap at {a}, down-sweep snap at {b}: no hysteresis loop");
    // The same input on the way up and down gives different shapes inside the loop (a, b).
    let inside = 0.5 * (a + b);
    let mid = sw.steps.iter().position(|s| (s.value - inside).abs() < 0.02).unwrap();
    let back = sw.steps.iter().rposition(|s| (s.value - sw.steps[mid].value).abs() < 1e-12).unwrap();
    assert!(back != mid);
    let d = (sw.steps[mid].equilibrium.shape.tip_position() - sw.steps[back].equilibrium.shape.tip_position()).norm();
    assert!(d > 1e-3, "tips inside the hysteresis loop differ by only {d} m");
}

#[test]
fn rotation_design_check_agrees_with_the_closed_form_test() {
    let cont = Continuation { solver: ShootingSolver { max_step: 5e-4, ..Default::default() }, ..Default::default() };
    let (safe, cfg_safe) = pair(8.0, 0.05, 0.03);
    let (min_det, snaps) = rotation_check(&cont, &safe, &cfg_safe, 1, 90).unwrap();
    assert_eq!(snaps, 0);
    assert!(min_det > 0.1, "snap-free design: min det {min_det}");
    let (unsafe_, cfg_unsafe) = paper(10.0);
    let (min_det, snaps) = rotation_check(&cont, &unsafe_, &cfg_unsafe, 1, 90).unwrap();
    assert!(snaps > 0);
    assert!(min_det < 1e-2, "the determinant must approach 0 at the fold: {min_det}");
    // Three tubes: whatever the verdict, it must be consistent.
    let (robot, cfg) = three_tube();
    let (min_det, snaps) = rotation_check(&cont, &robot, &cfg, 2, 72).unwrap();
    assert!(if snaps == 0 { min_det > 1e-2 } else { min_det < 1e-2 }, "min det {min_det} with {snaps} snaps");
}

#[test]
fn long_cannula_leaves_its_plane() {
    // Fig. 5–6: Table I cross sections, 636 mm fully curved, no transmission, Δα = 350°.
    let table_i = paper(10.0).0;
    let fully_curved = |t: &Tube| Tube { straight_length: 0.0, curved_length: 0.636, ..t.clone() };
    let robot = Robot::new(table_i.tubes().iter().map(fully_curved).collect()).unwrap();
    // Rotate the wire from 0° to 350° following the branch (no transmission: θ(0) = Δα).
    let cfg0 = Configuration { alpha: vec![0.0, 0.0], beta: vec![0.0, 0.0] };
    let cont = Continuation { solver: ShootingSolver { max_step: 5e-4, ..Default::default() }, ..Default::default() };
    let values = ramp(0.0, 350f64.to_radians(), 5f64.to_radians(), false);
    let sw = cont.sweep(&robot, &cfg0, Input::Alpha(1), &values, cont.start(&robot, &cfg0).unwrap()).unwrap();
    assert!(sw.snaps.is_empty(), "the wound branch exists all the way to 350°");
    let e = &sw.steps.last().unwrap().equilibrium;
    assert!(e.stability.stable && e.convergence.converged);
    // It is one of the closed form's equilibria at 350° (not the lowest-energy, nearly planar one).
    let cfg = Configuration { alpha: vec![0.0, 350f64.to_radians()], beta: vec![0.0, 0.0] };
    let cf = ClosedForm::new(&robot, &cfg).unwrap().equilibria(5e-4);
    assert!(cf.len() >= 2);
    let d = cf.iter().map(|c| (c.shape.tip_position() - e.shape.tip_position()).norm()).fold(f64::INFINITY, f64::min);
    assert!(d < 1e-8, "continued branch is {d} m from every closed-form equilibrium");
    assert!(cf[0].energy < e.energy, "the wound state is not the global minimum");
    let phi = e.shape.phi();
    let (lo, hi) = phi
        .iter()
        .filter(|p| p.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &p| (a.min(p), b.max(p)));
    assert!(hi - lo > 1.5, "φ(s) range {} rad: should vary along s", hi - lo);
    // Distance from the best-fit plane through the backbone.
    let pts = &e.shape.position;
    let c = pts.iter().sum::<Vector3<f64>>() / pts.len() as f64;
    let mut cov = nalgebra::Matrix3::zeros();
    for p in pts {
        cov += (p - c) * (p - c).transpose();
    }
    let eig = cov.symmetric_eigen();
    let (imin, _) = eig.eigenvalues.iter().enumerate().min_by(|a, b| a.1.partial_cmp(b.1).unwrap()).unwrap();
    let normal = eig.eigenvectors.column(imin).into_owned();
    let off = pts.iter().map(|p| (p - c).dot(&normal).abs()).fold(0.0, f64::max);
    assert!(off > 0.01, "max distance from plane {off} m: the shape should be non-planar");
    // Bending-only keeps φ constant (each link planar with one curvature direction).
    let b = bending_only::solve(&robot, &cfg, 5e-4).unwrap();
    let pb = b.shape.phi();
    assert!(pb.iter().all(|p| (p - pb[0]).abs() < 1e-12));
}

#[test]
fn closed_form_finds_root_pairs_closer_than_its_sample_spacing() {
    // Just before a fold the two merging equilibria are ~1e-3 rad apart in θ_L, well inside one
    // sample interval (2π/ROOT_SAMPLES); just after it they are gone.
    let (robot, cfg) = paper(10.0);
    let tt = ClosedForm::new(&robot, &cfg).unwrap();
    let (theta_fold, da_fold) = tt.folds(-PI, 2000)[0];
    let roots = |da: f64| {
        let c = Configuration { alpha: vec![0.0, da], ..cfg.clone() };
        ClosedForm::new(&robot, &c).unwrap().tip_roots(ROOT_SAMPLES)
    };
    let eps = 1e-7;
    let (before, after) = (roots(da_fold - eps), roots(da_fold + eps));
    let near = |r: &[f64]| r.iter().filter(|x| (**x - theta_fold).abs() < 0.01).count();
    // The pair exists on one side of the fold only (which side depends on its orientation).
    let (nb, na) = (near(&before), near(&after));
    assert!((nb, na) == (2, 0) || (nb, na) == (0, 2), "roots near the fold: before {before:?}, after {after:?}");
    assert_eq!(before.len().abs_diff(after.len()), 2);
}

/// A plain scan for every root of h(x) = target: 16384 samples per turn, and geometric ones
/// (ratio 1.002, from 1e-15 to 0.05 rad) on both sides of each pendulum top x = 2πj, where
/// h's features shrink like e^(−ωL); bisection on each sign change.
fn dense_tip_roots(cf: &ClosedForm, target: f64) -> Vec<f64> {
    let g = |x: f64| cf.input_for(x) - target;
    // Every root lies within √(2A)(L + L_eff) + |δ| of the target (|θ̃'| ≤ √(2A)).
    let reach = (2.0 * cf.a).sqrt() * (cf.link_length + cf.l_eff.abs()) + cf.delta.abs() + 0.1;
    let (a, b) = (target - reach, target + reach);
    let samples = ((2.0 * reach / (2.0 * PI)) * 16384.0).ceil() as usize;
    let mut xs: Vec<f64> = (0..=samples).map(|k| a + 2.0 * reach * k as f64 / samples as f64).collect();
    for j in (a / (2.0 * PI)).floor() as i64..=(b / (2.0 * PI)).ceil() as i64 {
        let mut d = 1e-15;
        while d < 0.05 {
            xs.extend([2.0 * PI * j as f64 + d, 2.0 * PI * j as f64 - d]);
            d *= 1.002;
        }
    }
    xs.retain(|x| (a..=b).contains(x));
    xs.sort_by(f64::total_cmp);
    let gs: Vec<f64> = xs.iter().map(|&x| g(x)).collect();
    let mut dense: Vec<f64> = Vec::new();
    for k in 0..xs.len() - 1 {
        if gs[k] == 0.0 {
            dense.push(xs[k]);
        } else if gs[k] * gs[k + 1] < 0.0 {
            let (mut a, mut b, ga) = (xs[k], xs[k + 1], gs[k]);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if g(m) * ga > 0.0 {
                    a = m;
                } else {
                    b = m;
                }
            }
            dense.push(0.5 * (a + b));
        }
    }
    dense.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
    dense
}

/// The closed form's root scan (one half period evaluated and mirrored, `ROOT_SAMPLES` per turn
/// and geometric near the pendulum's top) finds every equilibrium a plain scan 1024 times denser
/// (and refined at the tops) finds, on 600 designs (two seeds) from snap-free to dozens of
/// equilibria and random input differences: the same number of roots, each within 1e-9 rad. The
/// designs reach ωL ≈ 13; a uniform scan of 256 per turn (the scan before) lost roots on some
/// designs past ωL ≈ 7.
#[test]
fn closed_form_root_scan_matches_a_dense_scan() {
    use cannula_core::math::random::unit;
    let (mut multistable, mut most, mut beyond_uniform, mut widest) = (0, 0, 0, 0.0f64);
    for (seed, case) in [11u64, 41].into_iter().flat_map(|seed| (0..300u64).map(move |case| (seed, case))) {
        let len = 0.04 + 0.26 * unit(seed, 3 * case);
        let transmission = 0.02 + 0.2 * unit(seed, 3 * case + 1);
        let (robot, cfg) = pair(8.0 + 32.0 * unit(seed + 1, case), len, transmission);
        let cfg = Configuration { alpha: vec![0.3, 0.3 + 4.0 * PI * (unit(seed, 3 * case + 2) - 0.5)], ..cfg };
        let cf = ClosedForm::new(&robot, &cfg).unwrap();
        let wl = (0.5 * cf.a).sqrt() * cf.link_length;
        let dense = dense_tip_roots(&cf, cfg.alpha[1] - cfg.alpha[0]);
        let scan = cf.tip_roots(ROOT_SAMPLES);
        assert_eq!(scan.len(), dense.len(), "seed {seed} case {case} (ωL {wl:.2}): scan {scan:?}, dense {dense:?}");
        for (a, b) in scan.iter().zip(&dense) {
            assert!((a - b).abs() < 1e-9, "seed {seed} case {case}: root {a} against {b}");
        }
        multistable += usize::from(scan.len() >= 5);
        most = most.max(scan.len());
        beyond_uniform += usize::from(wl > 7.0);
        widest = widest.max(wl);
    }
    eprintln!("{multistable} of 600 cases with ≥ 5 equilibria, at most {most}; {beyond_uniform} with ωL > 7, up to {widest:.2}");
    assert!(multistable > 10, "the designs must include multistable ones ({multistable} cases with ≥ 5 roots)");
    assert!(beyond_uniform > 40 && widest > 12.0, "the designs must reach far past ωL = 7 ({beyond_uniform} cases)");
}

/// Near the pendulum's top h can have a V-shaped extremum narrower than the scan's spacing there:
/// on this design (ωL = 8.06, 13 equilibria) a sample falls 4e-6 rad from one root of a pair
/// 3e-4 rad apart, 3e-3 rad from the top at 4π, where the parabola through the samples puts the
/// extremum above the target; the secant bound finds the pair (one of them stable), as the dense
/// scan does.
#[test]
fn closed_form_finds_a_root_pair_in_a_v_shaped_extremum() {
    use cannula_core::math::random::unit;
    let case = 276u64;
    let (len, transmission) = (0.04 + 0.26 * unit(31, 3 * case), 0.02 + 0.2 * unit(31, 3 * case + 1));
    let (robot, cfg) = pair(8.0 + 32.0 * unit(32, case), len, transmission);
    let cfg = Configuration { alpha: vec![0.3, 0.3 + 4.0 * PI * (unit(31, 3 * case + 2) - 0.5)], ..cfg };
    let cf = ClosedForm::new(&robot, &cfg).unwrap();
    let dense = dense_tip_roots(&cf, cfg.alpha[1] - cfg.alpha[0]);
    let pair_near_top: Vec<f64> = dense.iter().copied().filter(|x| (x - 4.0 * PI).abs() < 1e-2).collect();
    assert_eq!((dense.len(), pair_near_top.len()), (13, 2), "the design: {dense:?}");
    let scan = cf.tip_roots(ROOT_SAMPLES);
    assert_eq!(scan.len(), dense.len(), "scan {scan:?}, dense {dense:?}");
    for (a, b) in scan.iter().zip(&dense) {
        assert!((a - b).abs() < 1e-9, "root {a} against {b}");
    }
    let slopes: Vec<f64> = pair_near_top.iter().map(|&x| cf.slope(x)).collect();
    assert!(slopes[0] < 0.0 && slopes[1] > 0.0, "a fold pair: {slopes:?}");
}

/// A root that falls on a sample of the mirrored half period (the sample's value comes from the
/// mirror, Brent's from a direct evaluation) is found once, on every such sample of a turn.
#[test]
fn closed_form_roots_on_mirrored_samples_are_found_once() {
    let (robot, cfg) = paper(10.0);
    let cf = ClosedForm::new(&robot, &cfg).unwrap();
    let half = cf.scan_points(ROOT_SAMPLES);
    assert!(half.len() > 10);
    for q in (1..half.len() - 1).step_by(3) {
        let x = 2.0 * PI - half[q];
        let da = cf.input_for(x);
        let c = Configuration { alpha: vec![0.0, da], ..cfg.clone() };
        let roots = ClosedForm::new(&robot, &c).unwrap().tip_roots(ROOT_SAMPLES);
        let near = roots.iter().filter(|r| (**r - x).abs() < 1e-9).count();
        assert_eq!(near, 1, "sample {q}: roots {roots:?}");
    }
}
