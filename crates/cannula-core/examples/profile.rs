//! Profiling driver (valgrind --tool=callgrind): a closed-form two-tube solve with shape and a
//! warm-started three-tube solve, repeated. `cargo run -p cannula-core --release --example profile [closed]`.
use cannula_core::catalogue::{cross_check, n_tubes};
use cannula_core::models::bending_torsion::{ClosedForm, Problem, ShootingSolver};

fn main() {
    let which = std::env::args().nth(1).unwrap_or_default();
    if which == "closed" {
        let (robot, cfg) = cross_check();
        for _ in 0..20 {
            std::hint::black_box(ClosedForm::new(&robot, &cfg).expect("two tubes").equilibria(1e-3));
        }
    } else {
        let (robot, cfg) = n_tubes(3);
        let solver = ShootingSolver { max_step: 2.6e-3, ..Default::default() };
        let prob = Problem::new(&robot, &cfg).expect("a valid catalogue case");
        let x = solver.solve_from(&prob, &cfg.alpha).tip_angles;
        for _ in 0..200 {
            std::hint::black_box(solver.solve_from(&prob, &x));
        }
    }
}
