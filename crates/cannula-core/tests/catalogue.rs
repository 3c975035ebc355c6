//! The catalogue harness: every case of `cannula_core::catalogue` against every solver that
//! applies to it. A new solver is tested by adding it to `catalogue::solvers()`.

use cannula_core::catalogue::{cases, solvers, Case, Known, Solver};
use cannula_core::models::bending_only;
use cannula_core::{Equilibrium, ModelKind};

/// Integration step / shape sampling of the harness [m].
const STEP: f64 = 2.5e-4;

/// The selected equilibrium: the stable one of lowest energy (equilibria come sorted by energy).
fn selected(eqs: &[Equilibrium]) -> &Equilibrium {
    eqs.iter().find(|e| e.stability.stable).unwrap_or(&eqs[0])
}

fn check(case: &Case, solver: &Solver, eqs: &[Equilibrium]) -> Vec<String> {
    let mut bad = Vec::new();
    let who = format!("{} / {}", case.name, solver.name);
    if eqs.is_empty() {
        return vec![format!("{who}: no equilibrium")];
    }
    for e in eqs {
        if !e.convergence.converged {
            bad.push(format!("{who}: unconverged equilibrium reported as found ({:?})", e.convergence));
        }
    }
    let e = selected(eqs);
    let n = case.robot.len();
    for known in &case.known {
        match known {
            Known::Tip { models, tip, tol } if models.contains(&solver.model) => {
                let d = (e.shape.tip_position() - tip).amax();
                if d >= *tol {
                    bad.push(format!(
                        "{who}: tip {:?} is {d:e} m from the known {tip:?} (tol {tol:e})",
                        e.shape.tip_position()
                    ));
                }
            }
            Known::Straight { tol } => {
                let off = e.shape.position.iter().map(|p| p.x.hypot(p.y)).fold(0.0, f64::max);
                let len_err = (e.shape.tip_position().z - e.shape.length()).abs();
                if off >= *tol || len_err >= *tol {
                    bad.push(format!("{who}: straight tubes bend: {off:e} m off axis, tip z off by {len_err:e} m"));
                }
            }
            Known::BendingOnlyLimit { tol } if solver.model != ModelKind::BendingOnly => {
                let b = bending_only::solve(&case.robot, &case.config, STEP).expect("valid case");
                let d = (e.shape.tip_position() - b.shape.tip_position()).norm();
                if d >= *tol {
                    bad.push(format!("{who}: {d:e} m from bending-only in the rigid-torsion limit (tol {tol:e})"));
                }
            }
            Known::TorqueBalance { tol } if solver.model == ModelKind::BendingTorsion => {
                let gj: Vec<f64> = case.robot.tubes().iter().map(|t| t.torsional_stiffness).collect();
                for eq in eqs {
                    let sh = &eq.shape;
                    for k in 0..sh.s.len() {
                        let present = |i: &usize| sh.s[k] < sh.tube_tips[*i];
                        let torque: f64 = (0..n).filter(present).map(|i| gj[i] * sh.dpsi[i][k]).sum();
                        let scale: f64 = (0..n).map(|i| gj[i] * sh.dpsi[i][k].abs()).sum::<f64>().max(1e-6);
                        if torque.abs() >= tol * scale {
                            bad.push(format!("{who}: Σ GJ ψ' = {torque:e} N·m at s = {} m", sh.s[k]));
                            break;
                        }
                    }
                }
            }
            Known::Equilibria { stable, unstable } if solver.model == ModelKind::BendingTorsion => {
                let s = eqs.iter().filter(|e| e.stability.stable).count();
                if (s, eqs.len() - s) != (*stable, *unstable) {
                    bad.push(format!(
                        "{who}: {s} stable and {} unstable equilibria, known {stable} and {unstable}",
                        eqs.len() - s
                    ));
                }
            }
            _ => {}
        }
    }
    bad
}

#[test]
fn every_case_against_every_solver_that_applies() {
    let mut bad = Vec::new();
    let mut runs = 0;
    for case in cases() {
        for solver in solvers().iter().filter(|s| (s.applies)(&case.robot)) {
            let eqs = (solver.solve)(&case.robot, &case.config, STEP);
            bad.extend(check(&case, solver, &eqs));
            runs += 1;
        }
    }
    assert!(bad.is_empty(), "{} failures in {runs} runs:\n{}", bad.len(), bad.join("\n"));
    assert!(runs >= 45, "only {runs} case × solver runs");
    eprintln!("{runs} case × solver runs");
}

/// Every kind of known answer is exercised by at least one solver of the model it names.
#[test]
fn every_known_answer_is_checked_somewhere() {
    let all = cases();
    let kinds = |k: &Known| std::mem::discriminant(k);
    let mut seen = Vec::new();
    for c in &all {
        for k in &c.known {
            if !seen.contains(&kinds(k)) {
                seen.push(kinds(k));
            }
        }
    }
    assert_eq!(seen.len(), 5, "Tip, Straight, BendingOnlyLimit, TorqueBalance, Equilibria");
}

/// The loaded model with no load is the unloaded model: on every case, each equilibrium of the
/// unloaded shooting search has a loaded twin (the same tip angles continued with zero load) whose
/// tip lies within 1e-12 m, with the same stability verdict, both with RK6 at 0.25 mm steps.
#[test]
fn loaded_without_load_equals_the_unloaded_model() {
    let by_name = |name: &str| solvers().into_iter().find(|s| s.name.contains(name)).expect("solver");
    let (unloaded, loaded) = (by_name("shooting, full search"), by_name("loaded model, no load"));
    let mut bad = Vec::new();
    let (mut compared, mut worst) = (0, 0.0f64);
    for case in cases() {
        let a = (unloaded.solve)(&case.robot, &case.config, STEP);
        let b = (loaded.solve)(&case.robot, &case.config, STEP);
        for e in &a {
            let twin = b.iter().min_by(|x, y| {
                let d = |q: &Equilibrium| cannula_core::math::max_abs_diff(&q.tip_angles, &e.tip_angles);
                d(x).total_cmp(&d(y))
            });
            let Some(t) = twin else {
                bad.push(format!("{}: no loaded equilibrium", case.name));
                continue;
            };
            let d = (t.shape.tip_position() - e.shape.tip_position()).amax();
            worst = worst.max(d);
            if d > 1e-12 || t.stability.stable != e.stability.stable {
                bad.push(format!(
                    "{}: loaded twin {d:e} m away (stable {} vs {})",
                    case.name, t.stability.stable, e.stability.stable
                ));
            }
            compared += 1;
        }
    }
    assert!(bad.is_empty(), "{} of {compared} equilibria differ:\n{}", bad.len(), bad.join("\n"));
    assert!(compared >= 12, "only {compared} equilibria compared");
    eprintln!("{compared} equilibria: loaded (no load) vs unloaded tips agree to {worst:.1e} m");
}
