//! Profiling driver (valgrind --tool=callgrind): a closed-form two-tube solve with shape and a
//! warm-started three-tube solve, repeated.
use cannula::mechanics::torsion::{Problem, TorsionSolver};
use cannula::mechanics::two_tube::TwoTube;
use cannula::mechanics::{Configuration, Material, Robot, Tube};

fn main() {
    let m = Material { youngs_modulus: 60e9, poisson_ratio: 0.3, shear_modulus: None };
    let which = std::env::args().nth(1).unwrap_or_default();
    if which == "closed" {
        let outer = Tube::from_material("outer", 1.6e-3, 1.2e-3, 0.020, 0.125, 5.0, m);
        let inner = Tube::from_material("inner", 1.1e-3, 0.8e-3, 0.050, 0.150, 5.0, m);
        let robot = Robot::new(vec![outer, inner]).unwrap();
        let cfg = Configuration { alpha: vec![2.0, 0.0], beta: vec![-0.020, -0.050] };
        for _ in 0..20 {
            std::hint::black_box(TwoTube::new(&robot, &cfg).unwrap().equilibria(1e-3));
        }
    } else {
        let t: Vec<Tube> = (0..3)
            .map(|i| {
                let od = 2.4e-3 - 0.5e-3 * i as f64;
                Tube::from_material(format!("t{i}"), od, od - 0.3e-3, 0.10 + 0.03 * i as f64, 0.05, 8.0 + 3.0 * i as f64, m)
            })
            .collect();
        let robot = Robot::new(t).unwrap();
        let cfg = Configuration { alpha: vec![0.0, 0.9, 1.8], beta: vec![-0.1; 3] };
        let solver = TorsionSolver { max_step: 2.6e-3, ..Default::default() };
        let prob = Problem::new(&robot, &cfg).unwrap();
        let x = solver.solve_from(&prob, &cfg.alpha).tip_angles;
        for _ in 0..200 {
            std::hint::black_box(solver.solve_from(&prob, &x));
        }
    }
}
