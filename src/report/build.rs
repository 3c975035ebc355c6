//! Building the report of a run: steps, equilibria, snaps, marker errors and registration.

use super::design::design_check;
use super::schema::*;
use crate::measurement::errors::{errors, summarize, Prediction, RowError};
use crate::measurement::fit::default_split;
use crate::measurement::markers::{Marker, RowSelection};
use crate::measurement::registration::{kabsch, Rigid};
use crate::measurement::stats::stats;
use crate::scene::{Run, Scene};
use crate::units::to_mm;
use cannula_core::Equilibrium;

fn eq_json(e: &Equilibrium) -> EquilibriumJson {
    let t = e.shape.tip_position();
    let z = e.shape.tip_frame().column(2).into_owned();
    EquilibriumJson {
        method: e.method,
        tip_m: [t.x, t.y, t.z],
        tip_tangent: [z.x, z.y, z.z],
        theta0_rad: e.theta0(),
        tip_angles_rad: e.tip_angles.clone(),
        energy_j: e.energy,
        stable: e.stability.stable,
        stability_measure: e.stability.measure,
        min_stability_measure: e.stability.min_measure,
        converged: e.convergence.converged,
        residual: e.convergence.residual,
        iterations: e.convergence.iterations,
    }
}

/// Builds the report of a scene's run: every step and equilibrium, snaps, branch changes, the
/// two-tube design check at the first configuration, and with markers the error statistics and a
/// registration fitted on the scene's `markers.registration_rows` (indices into the steps; the
/// other rows are its test rows; default: [`default_split`]).
pub fn report(scene: &Scene, run: &Run) -> Report {
    let registration_rows = scene.markers.as_ref().and_then(|m| m.registration_rows.as_ref());
    let mut steps = Vec::new();
    let nmodels = run.steps.first().map(|s| s.models.len()).unwrap_or(0);
    let mut errs: Vec<Vec<RowError>> = vec![Vec::new(); nmodels];
    let mut points: Vec<Vec<f64>> = vec![Vec::new(); nmodels];
    for st in &run.steps {
        let mut models = Vec::new();
        for (mi, sol) in st.models.iter().enumerate() {
            let e = sol.selected();
            let point_errors_mm: Vec<f64> = st
                .marker
                .iter()
                .flat_map(|m| m.points.iter().map(|p| to_mm((e.shape.position_at(p.s) - p.position).norm())))
                .collect();
            points[mi].extend(&point_errors_mm);
            let row = st.marker.as_ref().map(|m| Prediction::of(e).error(m, &Rigid::identity()));
            if let Some(r) = row {
                errs[mi].push(r);
            }
            let (tip_error_mm, tangent_error_deg) = (row.map(|r| r.tip_mm), row.and_then(|r| r.tangent_deg));
            models.push(ModelReport {
                model: sol.model,
                selected: sol.selected,
                failed_starts: sol.failed_starts,
                equilibria: sol.equilibria.iter().map(eq_json).collect(),
                tip_error_mm,
                tangent_error_deg,
                point_errors_mm,
                shape: None,
            });
        }
        steps.push(StepReport {
            index: st.index,
            input_value: st.input_value,
            alpha_rad: st.config.alpha.clone(),
            beta_m: st.config.beta.clone(),
            models,
            measured_tip_m: st.marker.as_ref().map(|m| [m.tip.x, m.tip.y, m.tip.z]),
            marker_row: st.marker.as_ref().map(|m| m.row),
        });
    }
    let marker_summary = if run.steps.iter().any(|s| s.marker.is_some()) {
        run.steps[0]
            .models
            .iter()
            .enumerate()
            .zip(&errs)
            .zip(&points)
            .map(|(((mi, sol), rows), pts)| {
                let s = summarize(rows);
                MarkerSummary {
                    point_error_mm: (!pts.is_empty()).then(|| stats(pts)),
                    model: sol.model,
                    rows: s.rows,
                    tip_error_mm: s.tip_mm,
                    tip_error_percent_length: s.tip_percent_length,
                    tangent_error_deg: s.tangent_deg,
                    registration: registration_summary(run, mi, registration_rows),
                }
            })
            .collect()
    } else {
        Vec::new()
    };
    Report {
        schema_version: SCHEMA_VERSION,
        scene: scene.name.clone(),
        timeline: run.timeline.clone(),
        input_unit: run.input_unit.clone(),
        steps,
        snaps: run
            .snaps
            .iter()
            .map(|r| (r.step, &r.snap))
            .map(|(step, s)| SnapJson {
                step,
                at: s.at,
                bracket: s.bracket,
                theta0_before_rad: s.before.theta0(),
                theta0_after_rad: s.after.theta0(),
                tip_angles_before_rad: s.before.tip_angles.clone(),
                tip_angles_after_rad: s.after.tip_angles.clone(),
                energy_released_j: s.energy_released,
            })
            .collect(),
        marker_summary,
        branch_changes: run.branch_changes.iter().map(|&(step, model)| BranchChange { step, model }).collect(),
        design: run.steps.first().and_then(|s| design_check(&scene.robot, &s.config)),
    }
}

fn registration_summary(run: &Run, mi: usize, rows: Option<&RowSelection>) -> Option<RegistrationSummary> {
    let pairs: Vec<(Prediction, &Marker)> = run
        .steps
        .iter()
        .filter_map(|st| {
            let e = st.models[mi].selected();
            st.marker.as_ref().map(|m| (Prediction::of(e), m))
        })
        .collect();
    if pairs.len() < 10 {
        return None;
    }
    let (train, test) = match rows {
        Some(sel) => (0..pairs.len()).partition(|&i| sel.contains(i)),
        None => default_split(pairs.len()),
    };
    if train.len() < 3 || test.is_empty() {
        return None;
    }
    let pick = |rows: &[usize]| -> (Vec<Prediction>, Vec<&Marker>) { rows.iter().map(|&r| (pairs[r].0, pairs[r].1)).unzip() };
    let (ptr, mtr) = pick(&train);
    let (pte, mte) = pick(&test);
    let reg = kabsch(&ptr.iter().map(|p| p.tip).collect::<Vec<_>>(), &mtr.iter().map(|m| m.tip).collect::<Vec<_>>());
    Some(RegistrationSummary {
        train_rows: train.len(),
        test_rows: test.len(),
        angle_deg: reg.angle_deg(),
        translation_mm: reg.translation.map(to_mm).into(),
        train_registered: errors(&ptr, &mtr, &reg),
        test_raw: errors(&pte, &mte, &Rigid::identity()),
        test_registered: errors(&pte, &mte, &reg),
    })
}


/// Adds the backbone of every selected equilibrium to a report.
pub fn attach_shapes(rep: &mut Report, run: &Run) {
    for (sr, st) in rep.steps.iter_mut().zip(&run.steps) {
        for (mr, sol) in sr.models.iter_mut().zip(&st.models) {
            let sh = &sol.selected().shape;
            mr.shape = Some(ShapeJson {
                s_m: sh.s.clone(),
                position_m: sh.position.iter().map(|p| [p.x, p.y, p.z]).collect(),
                phi_rad: sh.phi().into_iter().map(|p| p.is_finite().then_some(p)).collect(),
                psi_rad: sh.psi.clone(),
                dpsi_rad_per_m: sh.dpsi.clone(),
            });
        }
    }
}

