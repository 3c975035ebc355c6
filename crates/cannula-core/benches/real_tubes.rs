//! Tabulated precurvature against arcs at equal tip accuracy: `cargo bench -p cannula-core
//! --bench real_tubes`. The accuracy bench's workload (three tubes, 200 configurations along a
//! seeded random walk moving every α_i and β_i, each solve warm-started from the previous one
//! with the predictor in α and β), solved with the tubes as arcs, as the same arcs written as
//! cubic tables of 5 knots (the same mechanics, evaluated at every Runge–Kutta stage, 3 more
//! breakpoints per tube), and as `catalogue::real_tubes`-like varying tables. Each solver's step
//! is chosen by `for_accuracy_on` for a tip within 1e-9 m; time = median over 15 repetitions of
//! the walk's mean µs per solve; error against RK6 at 50 µm steps.

use cannula_core::catalogue::random_walk;
use cannula_core::models::bending_torsion::ShootingSolver;
use cannula_core::{Configuration, CurvatureTable, Curve, Interpolation, Problem, Robot, Tube};
use nalgebra::Vector3;
use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

const REPEATS: usize = 15;
const KNOTS: usize = 5;

/// One warm walk (tip only); returns the tips.
fn walk(solver: &ShootingSolver, robot: &Robot, cfgs: &[Configuration]) -> Vec<Vector3<f64>> {
    let mut prev = solver.solve_tip_linearised(&Problem::new(robot, &cfgs[0]).unwrap(), &cfgs[0].alpha);
    let mut out = vec![prev.tip.position];
    for w in cfgs.windows(2) {
        let prob = Problem::new(robot, &w[1]).unwrap();
        prev = solver.solve_tip_linearised(&prob, &prev.predict(&w[0], &w[1]));
        assert!(prev.convergence.converged);
        out.push(prev.tip.position);
    }
    out
}

/// `t` with its curve as a cubic table of `KNOTS` knots whose values `value(t, u)` gives from the
/// arc's u* and the arc length t from the curve's start.
fn tabled(t: &Tube, value: &dyn Fn(f64, Vector3<f64>) -> Vector3<f64>) -> Tube {
    let k = t.precurvature_vector();
    let arc = Vector3::new(k.x, k.y, 0.0);
    let s: Vec<f64> = (0..KNOTS).map(|j| t.curved_length * j as f64 / (KNOTS - 1) as f64).collect();
    let u = s.iter().map(|&s| value(s, arc)).collect();
    Tube { curve: Curve::Table(Arc::new(CurvatureTable::new(s, u, Interpolation::Cubic).unwrap())), ..t.clone() }
}

fn main() {
    let (arcs, cfgs) = random_walk(3, 200, 12);
    let same = Robot::new(arcs.tubes().iter().map(|t| tabled(t, &|_, u| u)).collect()).unwrap();
    // Curvature growing by half along the curve and turning out of plane, a falling u*_z.
    let varying = Robot::new(
        arcs.tubes()
            .iter()
            .map(|t| tabled(t, &|s, u| u * (1.0 + 8.0 * s) + Vector3::new(0.0, 20.0 * s, 2.0 - 20.0 * s)))
            .collect(),
    )
    .unwrap();
    println!("| robot | step [mm] | tip error max / median [m] | warm µs/solve (median) | vs arcs |");
    println!("|---|---|---|---|---|");
    let mut arcs_us = f64::NAN;
    for (name, robot) in
        [("arcs", &arcs), ("the same arcs as 5-knot cubic tables", &same), ("varying 5-knot cubic tables", &varying)]
    {
        let reference = walk(&ShootingSolver { max_step: 5e-5, ..Default::default() }, robot, &cfgs);
        let choice = ShootingSolver::default().for_accuracy_on(robot, &cfgs, 1e-9).unwrap();
        assert!(choice.reached);
        let s = choice.solver;
        let tips = walk(&s, robot, &cfgs);
        let mut err: Vec<f64> = tips.iter().zip(&reference).map(|(a, b)| (a - b).norm()).collect();
        err.sort_by(f64::total_cmp);
        let mut per: Vec<f64> = (0..REPEATS)
            .map(|_| {
                let t = Instant::now();
                black_box(walk(&s, robot, &cfgs));
                t.elapsed().as_secs_f64() * 1e6 / cfgs.len() as f64
            })
            .collect();
        per.sort_by(f64::total_cmp);
        let us = per[REPEATS / 2];
        if name == "arcs" {
            arcs_us = us;
        }
        println!(
            "| {name} | {:.2} | {:.1e} / {:.1e} | {us:.1} | {:.2}× |",
            s.max_step * 1e3,
            err[err.len() - 1],
            err[err.len() / 2],
            us / arcs_us
        );
    }
}
