//! Inverse kinematics (`cannula_core::reach`) checked against the forward model: targets made by
//! the forward model from random stable configurations are reached (the tip within 1e-9 m of the
//! target, forward-solved again from the answer by the unloaded shooting solver, a different code
//! path), the answer's margin is above the value asked for, unreachable targets are really
//! outside (a dense set of forward tips comes no closer than the reported closest tip), bad
//! input is refused with the field named.

use cannula_core::catalogue::three_tube;
use cannula_core::models::bending_torsion::ShootingSolver;
use cannula_core::prelude::*;
use cannula_core::reach::{Limits, Reach, Target, Unreached};
use cannula_core::{Geometry, Material, Tube};
use nalgebra::Vector3;

/// Uniform numbers in [0, 1) from the core's counter-based stream.
struct Stream(u64, u64);

impl Stream {
    fn new(seed: u64) -> Self {
        Stream(seed, 0)
    }
    fn next_f64(&mut self) -> f64 {
        self.1 += 1;
        cannula_core::math::random::unit(self.0, self.1)
    }
}

/// A random configuration within `limits` (α over a full turn, β over the stroke, projected).
fn random_cfg(robot: &Robot, limits: &Limits, rng: &mut Stream) -> Configuration {
    let n = robot.len();
    let alpha = (0..n).map(|_| std::f64::consts::TAU * (rng.next_f64() - 0.5)).collect();
    let mut beta: Vec<f64> =
        (0..n).map(|i| limits.beta[i].0 + (limits.beta[i].1 - limits.beta[i].0) * rng.next_f64()).collect();
    assert!(limits.project(robot, &mut beta));
    Configuration { alpha, beta }
}

/// The forward tip at `cfg` from the rigid guess, if stable with `margin`.
fn forward(robot: &Robot, cfg: &Configuration, margin: f64) -> Option<TipSolution> {
    let prob = Problem::new(robot, cfg).ok()?;
    let tip =
        ShootingSolver::default().solve_tip(&prob, &cannula_core::models::bending_torsion::rigid_guess(robot, cfg));
    (tip.convergence.converged && tip.stability.stable && tip.stability.min_measure >= margin).then_some(tip)
}

/// Limits around the catalogue robot's actuators: ±10 mm strokes.
fn limits(robot: &Robot, cfg: &Configuration) -> Limits {
    Limits { beta: cfg.beta.iter().map(|b| (b - 0.01, (b + 0.01).min(0.0))).collect(), ..Limits::of(robot) }
}

#[test]
fn forward_targets_are_reached_and_solve_forward_to_the_target() {
    let (robot, base) = three_tube();
    let lim = limits(&robot, &base);
    let reach = Reach::default();
    let none = Loads::none(3);
    let mut rng = Stream::new(11);
    let mut tried = 0;
    while tried < 8 {
        let cfg = random_cfg(&robot, &lim, &mut rng);
        let Some(tip) = forward(&robot, &cfg, 0.2) else { continue };
        tried += 1;
        let target = Target::at(tip.tip.position);
        let r = reach.solve(&robot, &lim, &none, &target).unwrap();
        assert_eq!(r.unreached, None, "target {tried} at {:?}: {r:?}", tip.tip.position);
        assert!(r.error <= 1e-10, "{}", r.error);
        assert!(r.margin >= reach.margin && r.equilibrium.equilibrium.stability.stable);
        assert!(lim.satisfied(&robot, &r.configuration.beta));
        // Forward again from the answer, by the unloaded solver.
        let prob = Problem::new(&robot, &r.configuration).unwrap();
        let again = ShootingSolver::default().solve_tip(&prob, &r.equilibrium.equilibrium.tip_angles);
        assert!(again.convergence.converged && again.stability.stable);
        let e = (again.tip.position - target.position).norm();
        assert!(e < 1e-9, "forward from the answer misses the target by {e:.2e} m");
    }
}

#[test]
fn a_direction_target_is_reached_with_its_direction() {
    let (robot, base) = three_tube();
    let lim = limits(&robot, &base);
    let mut rng = Stream::new(5);
    let (cfg, tip) = loop {
        let cfg = random_cfg(&robot, &lim, &mut rng);
        if let Some(t) = forward(&robot, &cfg, 0.2) {
            break (cfg, t);
        }
    };
    let _ = cfg;
    let target =
        Target { position: tip.tip.position, direction: Some(tip.tip.frame.column(2).into_owned()), weight: 0.01 };
    let r = Reach::default().solve(&robot, &lim, &Loads::none(3), &target).unwrap();
    assert_eq!(r.unreached, None, "{r:?}");
    assert!(r.error < 1e-9 && r.direction_error < 1e-8, "{} m, {} rad", r.error, r.direction_error);
}

#[test]
fn the_margin_asked_for_holds() {
    let (robot, base) = three_tube();
    let lim = limits(&robot, &base);
    let mut rng = Stream::new(3);
    for margin in [0.3, 0.6] {
        let tip = loop {
            if let Some(t) = forward(&robot, &random_cfg(&robot, &lim, &mut rng), margin + 0.05) {
                break t;
            }
        };
        let reach = Reach { margin, ..Reach::default() };
        let r = reach.solve(&robot, &lim, &Loads::none(3), &Target::at(tip.tip.position)).unwrap();
        assert!(r.margin >= margin, "margin {} < {margin}", r.margin);
        assert_eq!(r.unreached, None);
    }
}

#[test]
fn an_unreachable_target_gets_the_closest_stable_tip_and_is_really_outside() {
    let (robot, base) = three_tube();
    let lim = limits(&robot, &base);
    let reach = Reach::default();
    // 40 mm beyond the straight robot's tip along the axis: longer than any stroke allows.
    let far = Vector3::new(0.0, 0.0, 0.25);
    let r = reach.solve(&robot, &lim, &Loads::none(3), &Target::at(far)).unwrap();
    assert!(r.unreached.is_some(), "{r:?}");
    assert!(r.equilibrium.equilibrium.stability.stable && r.margin >= reach.margin);
    // A dense study of the same robot within the same limits comes no closer.
    let mut rng = Stream::new(99);
    let mut closest = f64::INFINITY;
    let mut count = 0;
    while count < 3000 {
        if let Some(t) = forward(&robot, &random_cfg(&robot, &lim, &mut rng), reach.margin) {
            closest = closest.min((t.tip.position - far).norm());
            count += 1;
        }
    }
    assert!(r.error <= closest + 1e-6, "reported closest {:.6} m, a sample reaches {:.6} m", r.error, closest);
    assert!(closest > 1e-3, "the target is reachable after all: {closest}");
    // Every tube pushed to the front of its stroke, and the limits are what stops it.
    assert_eq!(r.unreached, Some(Unreached::Limit), "{r:?}");
    for (b, (_, hi)) in r.configuration.beta.iter().zip(&lim.beta) {
        assert!((b - hi).abs() < 1e-9, "β {b} short of its stroke's end {hi}");
    }
}

#[test]
fn a_target_off_a_single_tubes_surface_is_outside_the_workspace() {
    // One tube: its tip lies on a cylinder of radius ρ = (1 − cos κl)/κ about the axis (α turns
    // it, β slides it along z). A target 5 mm outside it, at a height inside the stroke: the
    // closest tip is 5 mm away, at that height, turned toward it; no limit is touched.
    let (robot, _) = cannula_core::catalogue::single_tube(0.0);
    let lim = Limits { beta: vec![(-0.045, -0.005)], ..Limits::of(&robot) };
    let (k, l) = (8.0_f64, 0.10_f64);
    let rho = (1.0 - (k * l).cos()) / k;
    let height = 0.05 - 0.025 + (k * l).sin() / k;
    let reach = Reach::default();
    for (side, off) in [("outside", 5e-3), ("inside", -5e-3)] {
        let angle = 0.7_f64;
        let target = Vector3::new((rho + off) * angle.cos(), (rho + off) * angle.sin(), height);
        let r = reach.solve(&robot, &lim, &Loads::none(1), &Target::at(target)).unwrap();
        assert_eq!(r.unreached, Some(Unreached::Workspace), "{side}: {r:?}");
        assert!((r.error - off.abs()).abs() < 1e-9, "{side}: closest {:.12} m, exactly {} m", r.error, off.abs());
        assert!((r.configuration.beta[0] + 0.025).abs() < 1e-8, "{side}: β {}", r.configuration.beta[0]);
    }
}

#[test]
fn a_target_only_reached_below_the_margin_is_refused_for_the_margin() {
    // The seed paper's full-overlap robot with β held: turning the inner tube from 0° the margin
    // falls toward the snap at 279.55° (1 to 270°, 0.61 at 275°, 0.23 at 279°). The tip where it
    // first drops below 0.45, asked for with a margin of 0.7: the robot stops short, at the
    // margin, and says the margin stopped it.
    let (robot, base) = cannula_core::catalogue::paper(10.0);
    let values: Vec<f64> = (0..=279).map(|d| (d as f64).to_radians()).collect();
    let c = Continuation::default();
    let first = c.start(&robot, &base).unwrap();
    let sweep = c.sweep(&robot, &base, Input::Alpha(1), &values, first).unwrap();
    let low = sweep.steps.iter().find(|s| s.equilibrium.stability.min_measure < 0.45).expect("the margin falls");
    let lim = Limits { beta: base.beta.iter().map(|&b| (b, b)).collect(), ..Limits::of(&robot) };
    let reach = Reach { margin: 0.7, ..Reach::default() };
    let target = Target::at(low.equilibrium.shape.tip_position());
    let r = reach.solve(&robot, &lim, &Loads::none(2), &target).unwrap();
    assert_eq!(r.unreached, Some(Unreached::Margin), "{r:?}");
    assert!(r.margin >= 0.7 && r.margin < 0.75, "stops at margin {}", r.margin);
    assert!(r.error > 1e-4, "{}", r.error);
    // With the margin lifted to that of the target's own state the target is reached.
    let lifted = Reach { margin: 0.3, ..Reach::default() };
    assert_eq!(lifted.solve(&robot, &lim, &Loads::none(2), &target).unwrap().unreached, None);
}

#[test]
fn bad_input_is_refused_with_the_field() {
    let (robot, base) = three_tube();
    let lim = limits(&robot, &base);
    let none = Loads::none(3);
    let err = |reach: &Reach, lim: &Limits, t: &Target| reach.solve(&robot, lim, &none, t).unwrap_err().to_string();
    let t = Target::at(Vector3::new(0.0, 0.0, 0.1));
    let e = err(&Reach::default(), &lim, &Target::at(Vector3::new(0.0, f64::NAN, 0.1)));
    assert!(e.contains("target.y = NaN"), "{e}");
    let e = err(&Reach { margin: -0.1, ..Reach::default() }, &lim, &t);
    assert!(e.contains("margin = -0.1") && e.contains("[0, 1)"), "{e}");
    let bad = Limits { beta: vec![(-0.11, -0.09), (-0.05, -0.04), (-0.16, -0.14)], ..lim.clone() };
    let e = err(&Reach::default(), &bad, &t);
    assert!(e.contains("limits"), "{e}");
    let front = Limits { beta: vec![(-0.11, 0.01), lim.beta[1], lim.beta[2]], ..lim.clone() };
    let e = err(&Reach::default(), &front, &t);
    assert!(e.contains("β") || e.contains("beta") || e.contains("plate"), "{e}");
    let dir = Target { direction: Some(Vector3::zeros()), ..t };
    assert!(err(&Reach::default(), &lim, &dir).contains("target.direction"));
}

#[test]
fn a_line_between_two_reachable_tips_is_followed() {
    let (robot, base) = three_tube();
    let lim = limits(&robot, &base);
    let reach = Reach::default();
    let none = Loads::none(3);
    let mut rng = Stream::new(17);
    let (a, b) = loop {
        let cfg = random_cfg(&robot, &lim, &mut rng);
        let Some(t0) = forward(&robot, &cfg, 0.3) else { continue };
        let mut near = cfg.clone();
        near.alpha[2] += 0.3;
        near.beta[2] = (near.beta[2] + 0.003).min(lim.beta[2].1);
        if let Some(t1) = forward(&robot, &near, 0.3) {
            break (t0.tip.position, t1.tip.position);
        }
    };
    let start = reach.solve(&robot, &lim, &none, &Target::at(a)).unwrap();
    let line: Vec<Vector3<f64>> = (1..=20).map(|k| a + (b - a) * (k as f64 / 20.0)).collect();
    let path = reach.follow(&robot, &lim, &none, &start, &line).unwrap();
    assert!(
        path.failure.is_none(),
        "{:?}",
        path.failure.map(|f| (
            f.step,
            f.reason,
            f.closest.error,
            f.closest.iterations,
            f.closest.margin,
            f.closest.configuration
        ))
    );
    assert_eq!(path.steps.len(), 20);
    for s in &path.steps {
        assert!(s.error <= reach.path_tolerance && s.margin >= reach.margin, "{s:?}");
        assert!((s.tip - s.target).norm() <= reach.path_tolerance);
    }
    let reached = path.steps.iter().filter(|s| s.error <= reach.tolerance).count();
    assert_eq!(reached, 20, "only {reached} of 20 targets within {} m", reach.tolerance);
    // Resolved-rate control: one or two steps per target, every target followed on the branch
    // above the margin, the second step never worse. (This robot's β sit on kinks of the tip —
    // a curve starts on the plate — where the steps hold them: the error lags the line by about
    // two spacings; the second-order tracking of a smooth robot is checked on the command line.)
    let worst = |k: usize| {
        let p = Reach { path_steps: Some(k), ..reach.clone() }.follow(&robot, &lim, &none, &start, &line).unwrap();
        assert!(p.failure.is_none() && p.steps.len() == 20, "{k} steps per target: {:?}", p.failure.map(|f| f.step));
        assert!(p.steps.iter().all(|s| s.margin >= reach.margin));
        p.steps.iter().map(|s| s.error).fold(0.0, f64::max)
    };
    let (one, two) = (worst(1), worst(2));
    let spacing = (b - a).norm() / 20.0;
    assert!(
        one < 5.0 * spacing && two <= one && two > reach.tolerance,
        "spacing {spacing:.2e}: {one:.2e}, {two:.2e} m"
    );
    let bad = Reach { path_steps: Some(0), ..reach.clone() }.follow(&robot, &lim, &none, &start, &line);
    assert!(bad.unwrap_err().to_string().contains("path_steps"));
}

#[test]
fn a_path_through_a_fold_is_refused_before_the_fold() {
    // The seed paper's full-overlap robot: turning the inner tube from 0° it snaps at 279.55°.
    let m = Material { youngs_modulus: 58e9, poisson_ratio: 0.33, shear_modulus: None };
    let outer = Geometry {
        outer_diameter: 2.39e-3,
        inner_diameter: 2.01e-3,
        straight_length: 0.0935,
        curved_length: 0.0923,
        precurvature: 9.9,
    };
    let inner = Geometry {
        outer_diameter: 1.6e-3,
        inner_diameter: 0.0,
        straight_length: 0.2185,
        curved_length: 0.085,
        precurvature: 13.8,
    };
    let robot = Robot::new(vec![Tube::new("outer", outer, m), Tube::new("inner", inner, m)]).unwrap();
    let base = Configuration { alpha: vec![0.0, 0.0], beta: vec![-0.0935, -0.2085] };
    let values: Vec<f64> = (0..=300).map(|d| (d as f64).to_radians()).collect();
    let c = Continuation::default();
    let first = c.start(&robot, &base).unwrap();
    let sweep = c.sweep(&robot, &base, Input::Alpha(1), &values, first).unwrap();
    let fold = sweep.snaps[0].at;
    assert!((fold.to_degrees() - 279.55).abs() < 0.05, "{}", fold.to_degrees());
    let tips: Vec<Vector3<f64>> = sweep.steps.iter().map(|s| s.equilibrium.shape.tip_position()).collect();
    // β held where the sweep has it; α free: the tip path is followed on the branch to the fold.
    let lim = Limits { beta: base.beta.iter().map(|&b| (b, b)).collect(), ..Limits::of(&robot) };
    let reach = Reach::default();
    let none = Loads::none(2);
    let start = reach.solve(&robot, &lim, &none, &Target::at(tips[0])).unwrap();
    let path = reach.follow(&robot, &lim, &none, &start, &tips[1..]).unwrap();
    let failure = path.failure.as_ref().expect("the path through the fold is refused");
    // Targets 1..=279° (before the fold) are all followed; it stops at the first one after it.
    let before = values.iter().filter(|&&v| v < fold).count() - 1;
    assert_eq!(failure.step, before, "stopped at target {} ({:?})", failure.step, failure.reason);
    for s in &path.steps {
        assert!(s.error <= reach.path_tolerance && s.margin >= reach.margin, "{s:?}");
    }
    // The last state reached is near the fold: its margin is small.
    eprintln!("closest margin {}, error {}", failure.closest.margin, failure.closest.error);
    // The fold it meets, located with the margin lifted: where the sweep snaps (its fold found
    // by continuation, an independent method), stable with a margin near 0.
    let at = failure.fold.as_ref().expect("the fold is located");
    // (The robot turned as a whole is the same robot turned: the fold is in α₂ − α₁.)
    let alpha = at.configuration.alpha[1] - at.configuration.alpha[0];
    eprintln!("fold at {:.4}°, margin {:.2e}; the sweep's {:.4}°", alpha.to_degrees(), at.margin, fold.to_degrees());
    assert!(
        (alpha - fold).abs().to_degrees() < 0.005,
        "fold at {}° against {}°",
        alpha.to_degrees(),
        fold.to_degrees()
    );
    assert!(at.equilibrium.equilibrium.stability.stable && at.margin < 0.02 && at.margin >= 0.0, "{}", at.margin);
}
