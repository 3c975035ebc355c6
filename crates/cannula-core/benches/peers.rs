//! cannula's half of the side-by-side benchmark with the peers' codes (issue 25, item 1):
//! `benches/peers/side-by-side.sh` runs it, then the peers' harnesses on the same robot and walk,
//! and joins the results (`side_by_side.py`). The robot is `catalogue::n_tubes(3)` (2.4/1.9/1.4 mm
//! OD, 50 mm curves of 8/11/14 /m, sharp ends as in the paper), the walk `catalogue::random_walk(3, rows, 7)` (every α by up to
//! ±3° and every β by up to ±1 mm per row), each solve warm-started from the row before; the
//! loaded walk adds a tip force of (0.1, −0.05, 0.02) N in the plate frame.
//!
//! `cargo bench -p cannula-core --bench peers -- --write DIR [--rows N] [--reps R]` writes
//! `DIR/robot.csv` (one row per tube, outer first: diameters, length and straight length [m] as
//! `make_annular_tube` takes them, precurvature [1/m],
//! E and G [Pa] as EI/I and GJ/J), `DIR/walk.csv` (α [rad], β [m], outer first), `DIR/force.csv`
//! (the tip force [N]), the converged reference tips (`DIR/reference.csv`: unloaded and loaded, RK6
//! at a 20 µm step) and then, per solver setting, the tips along the walk
//! (`DIR/cannula-<model>-<setting>.csv`) and one line per setting on stdout:
//! `cannula,<model>,<setting>,<step_mm>,<median µs per solve over R repetitions>` (setting: the
//! accuracy the step was chosen for, `-rk8` with the eighth-order integrator).

use cannula_core::batch::{BatchSolver, LoadedListSolver, Row};
use cannula_core::catalogue::random_walk;
use cannula_core::models::bending_torsion::{Integrator, ShootingSolver};
use cannula_core::models::loaded::{LoadedEquilibrium, LoadedSweeper, Loads, Sensitivities};
use cannula_core::{Configuration, Robot};
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

fn arg<T: std::str::FromStr>(name: &str, default: T) -> T {
    let args: Vec<String> = std::env::args().collect();
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn write(path: &Path, text: &str) {
    std::fs::write(path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

fn csv_tips(tips: &[Vector3<f64>]) -> String {
    tips.iter().fold("x_m,y_m,z_m\n".to_string(), |mut s, t| {
        let _ = writeln!(s, "{:.17e},{:.17e},{:.17e}", t.x, t.y, t.z);
        s
    })
}

/// The unloaded walk, each row warm-started from the one before (tip only, as lists run).
fn unloaded(robot: &Robot, walk: &[Configuration], solver: ShootingSolver) -> Vec<Vector3<f64>> {
    let batch = BatchSolver { solver, ..BatchSolver::default() };
    let mut rows: Vec<Row> = Vec::with_capacity(walk.len());
    for (k, cfg) in walk.iter().enumerate() {
        let prev = k.checked_sub(1).map(|j| (&walk[j], rows[j].solution.linearisation()));
        let row = batch.next(robot, prev, cfg).expect("a valid walk");
        assert!(row.solution.convergence.converged && row.solution.stability.stable, "row {k} lost");
        rows.push(row);
    }
    rows.iter().map(|r| r.solution.tip.position).collect()
}

/// The loaded walk, each row continued from the one before by its tip Jacobian.
fn loaded(robot: &Robot, walk: &[Configuration], loads: &Loads, solver: ShootingSolver) -> Vec<Vector3<f64>> {
    let mut sweeper = LoadedSweeper::default().with_solver(solver);
    sweeper.solver = sweeper.solver.returning(Sensitivities::Kinematic);
    let list = LoadedListSolver::new(sweeper);
    let mut rows: Vec<LoadedEquilibrium> = Vec::with_capacity(walk.len());
    for (k, cfg) in walk.iter().enumerate() {
        let prev = k.checked_sub(1).map(|j| (&walk[j], &rows[j]));
        let (e, _) = list.next(robot, prev, cfg, loads).expect("a valid walk");
        assert!(e.equilibrium.convergence.converged && e.equilibrium.stability.stable, "loaded row {k} lost");
        rows.push(e);
    }
    rows.iter().map(|e| e.equilibrium.shape.tip_position()).collect()
}

fn main() {
    let dir = std::path::PathBuf::from(arg("--write", String::new()));
    assert!(!dir.as_os_str().is_empty(), "usage: --write DIR [--rows N] [--reps R]");
    let (rows, reps) = (arg("--rows", 400usize), arg("--reps", 5usize));
    std::fs::create_dir_all(&dir).expect("the output folder");
    let (robot, walk) = random_walk(3, rows, 7);
    let force = Vector3::new(0.1, -0.05, 0.02);
    let loads = Loads { tip_force: force, ..Loads::none(3) };

    let mut text = String::from("od_m,id_m,length_m,transmission_m,precurvature_per_m,e_pa,g_pa\n");
    for t in robot.tubes() {
        let (od, id) = (t.outer_diameter, t.inner_diameter);
        let i = std::f64::consts::PI * (od.powi(4) - id.powi(4)) / 64.0;
        let (e, g) = (t.bending_stiffness / i, t.torsional_stiffness / (2.0 * i));
        let _ = writeln!(
            text,
            "{od:.17e},{id:.17e},{:.17e},{:.17e},{:.17e},{e:.17e},{g:.17e}",
            t.length(),
            t.straight_length,
            t.precurvature
        );
    }
    write(&dir.join("robot.csv"), &text);
    let mut text = String::from("alpha_rad...,beta_m...\n");
    for c in &walk {
        let v: Vec<String> = c.alpha.iter().chain(&c.beta).map(|v| format!("{v:.17e}")).collect();
        let _ = writeln!(text, "{}", v.join(","));
    }
    write(&dir.join("walk.csv"), &text);
    write(&dir.join("force.csv"), &format!("fx_n,fy_n,fz_n\n{:.17e},{:.17e},{:.17e}\n", force.x, force.y, force.z));

    let reference = ShootingSolver { max_step: 20e-6, integrator: Integrator::Rk6, ..ShootingSolver::default() };
    write(&dir.join("reference-unloaded.csv"), &csv_tips(&unloaded(&robot, &walk, reference)));
    write(&dir.join("reference-loaded.csv"), &csv_tips(&loaded(&robot, &walk, &loads, reference)));

    // The settings: the step chosen for an accuracy in metres as lists choose it (probes spread
    // over the whole walk), with RK6 (the default) and RK8 (labelled `-rk8`).
    let settings = [Integrator::Rk6, Integrator::Rk8]
        .into_iter()
        .flat_map(|rk| [1e-9, 1e-10, 1e-11, 1e-12, 2e-13].map(move |a| (rk, a)));
    for (integrator, accuracy) in settings {
        let base = ShootingSolver { integrator, ..ShootingSolver::default() };
        let choice = base.for_accuracy_on(&robot, &walk, accuracy).expect("a step");
        let solver = choice.solver;
        let label = format!("{accuracy:.0e}{}", if integrator == Integrator::Rk8 { "-rk8" } else { "" });
        for model in ["unloaded", "loaded"] {
            let run = || match model {
                "unloaded" => unloaded(&robot, &walk, solver),
                _ => loaded(&robot, &walk, &loads, solver),
            };
            let mut times = Vec::with_capacity(reps);
            let mut tips = Vec::new();
            for _ in 0..reps {
                let t = Instant::now();
                tips = std::hint::black_box(run());
                times.push(t.elapsed().as_secs_f64() / walk.len() as f64);
            }
            write(&dir.join(format!("cannula-{model}-{label}.csv")), &csv_tips(&tips));
            println!("cannula,{model},{label},{:.3},{:.3}", solver.max_step * 1e3, median(times) * 1e6);
        }
    }
}
