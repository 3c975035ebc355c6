//! Building the report of a run: steps, equilibria, snaps, marker errors and registration.

use super::design::design_check;
use super::schema::*;
use crate::measurement::errors::{summarize, Prediction, RowError};
use crate::measurement::markers::{Marker, RowSelection};
use crate::measurement::registration::Rigid;
use crate::measurement::rows::split;
use crate::measurement::stats::stats;
use crate::measurement::subsets::subset_errors;
use crate::scene::{Run, RunSummary, Scene, StepResult};
use crate::units::to_mm;
use cannula_core::{Equilibrium, Shape};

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

/// Builds a report step by step as a run streams ([`crate::scene::run_streaming`]): each step's
/// record is returned at once (to print or keep), and only what the summaries need (per-row
/// errors and tip predictions of the marker rows) is kept.
pub struct ReportBuilder<'a> {
    scene: &'a Scene,
    /// Per model: the marker rows' predictions and markers (for the registration), their
    /// errors, and the backbone-point errors.
    rows: Vec<Vec<(Prediction, Marker)>>,
    errs: Vec<Vec<RowError>>,
    points: Vec<Vec<f64>>,
    design: Option<DesignCheck>,
}

impl<'a> ReportBuilder<'a> {
    /// A builder for `scene`'s run.
    pub fn new(scene: &'a Scene) -> ReportBuilder<'a> {
        let n = scene.models.len();
        ReportBuilder {
            scene,
            rows: vec![Vec::new(); n],
            errs: vec![Vec::new(); n],
            points: vec![Vec::new(); n],
            design: None,
        }
    }

    /// The record of one step (with the selected backbones if `with_shape`).
    pub fn step(&mut self, st: &StepResult, with_shape: bool) -> StepReport {
        if st.index == 0 {
            self.design = design_check(&self.scene.robot, &st.config);
        }
        let mut models = Vec::new();
        for (mi, sol) in st.models.iter().enumerate() {
            let e = sol.selected();
            let point_errors_mm: Vec<f64> = st
                .marker
                .iter()
                .flat_map(|m| m.points.iter().map(|p| to_mm((e.shape.position_at(p.s) - p.position).norm())))
                .collect();
            self.points[mi].extend(&point_errors_mm);
            let row = st.marker.as_ref().map(|m| {
                let pred = Prediction::of(e);
                // The registration needs tips and tangents only: the measured points stay behind.
                let kept = Marker {
                    row: m.row,
                    time: m.time,
                    config: m.config.clone(),
                    tip: m.tip,
                    tangent: m.tangent,
                    roll_axis: m.roll_axis,
                    points: Vec::new(),
                };
                self.rows[mi].push((pred, kept));
                pred.error(m, &Rigid::identity())
            });
            if let Some(r) = row {
                self.errs[mi].push(r);
            }
            models.push(ModelReport {
                model: sol.model,
                selected: sol.selected,
                failed_starts: sol.failed_starts,
                equilibria: sol.equilibria.iter().map(eq_json).collect(),
                tip_error_mm: row.map(|r| r.tip_mm),
                tangent_error_deg: row.and_then(|r| r.tangent_deg),
                point_errors_mm,
                shape: with_shape.then(|| shape_json(&e.shape)),
            });
        }
        StepReport {
            index: st.index,
            input_value: st.input_value,
            alpha_rad: st.config.alpha.clone(),
            beta_m: st.config.beta.clone(),
            models,
            measured_tip_m: st.marker.as_ref().map(|m| [m.tip.x, m.tip.y, m.tip.z]),
            marker_row: st.marker.as_ref().map(|m| m.row),
            loaded: st.loaded.as_ref().map(loaded_json),
        }
    }

    /// The report without its steps (they were returned one by one): snaps, branch changes,
    /// the design check and the marker summaries.
    pub fn finish(self, summary: &RunSummary) -> Report {
        let markers = self.scene.markers.as_ref();
        let registration_rows = markers.and_then(|m| m.registration_rows.as_ref().or(m.train_rows.as_ref()));
        let test_rows = markers.and_then(|m| m.test_rows.as_ref());
        let marker_summary = if summary.plan.has_markers {
            self.scene
                .models
                .iter()
                .enumerate()
                .map(|(mi, &model)| {
                    let s = summarize(&self.errs[mi], None);
                    MarkerSummary {
                        point_error_mm: (!self.points[mi].is_empty()).then(|| stats(&self.points[mi])),
                        model,
                        rows: s.rows,
                        tip_error_mm: s.tip_mm,
                        tip_error_percent_length: s.tip_percent_length,
                        tangent_error_deg: s.tangent_deg,
                        roll_error_deg: s.roll_deg,
                        roll_mount_deg: s.roll_mount_deg,
                        orientation_error_deg: s.orientation_deg,
                        registration: registration_summary(&self.rows[mi], registration_rows, test_rows),
                    }
                })
                .collect()
        } else {
            Vec::new()
        };
        Report {
            schema_version: SCHEMA_VERSION,
            scene: self.scene.name.clone(),
            scene_parameters: self.scene.parameters.iter().cloned().collect(),
            timeline: summary.plan.timeline.clone(),
            input_unit: summary.plan.input_unit.map(|u| u.key().to_string()),
            steps: Vec::new(),
            snaps: summary
                .snaps
                .iter()
                .map(|r| SnapJson {
                    step: r.step,
                    at: r.snap.at,
                    bracket: r.snap.bracket,
                    theta0_before_rad: r.snap.before.theta0(),
                    theta0_after_rad: r.snap.after.theta0(),
                    tip_angles_before_rad: r.snap.before.tip_angles.clone(),
                    tip_angles_after_rad: r.snap.after.tip_angles.clone(),
                    energy_released_j: r.snap.energy_released,
                })
                .collect(),
            marker_summary,
            branch_changes: summary.branch_changes.iter().map(|&(step, model)| BranchChange { step, model }).collect(),
            design: self.design,
            notes: super::design::tube_notes(&self.scene.robot),
        }
    }
}

/// The whole report of a collected run (steps included, backbones if `with_shape`).
pub fn report(scene: &Scene, run: &Run, with_shape: bool) -> Report {
    let mut b = ReportBuilder::new(scene);
    let steps: Vec<StepReport> = run.steps.iter().map(|st| b.step(st, with_shape)).collect();
    let summary = run.summary();
    Report { steps, ..b.finish(&summary) }
}

/// The registration fitted on the chosen rows of one model's marker rows, and its test errors
/// ([`split`]: test rows as given, else the rows the registration rows leave; the data set's
/// split when neither is given). None below 10 rows, or when the split has no test row.
fn registration_summary(
    pairs: &[(Prediction, Marker)],
    rows: Option<&RowSelection>,
    test: Option<&RowSelection>,
) -> Option<RegistrationSummary> {
    if pairs.len() < 10 {
        return None;
    }
    let (train, test) = split(pairs.len(), rows, test).ok()?;
    if test.is_empty() {
        return None;
    }
    let pick =
        |rows: &[usize]| -> (Vec<Prediction>, Vec<&Marker>) { rows.iter().map(|&r| (pairs[r].0, &pairs[r].1)).unzip() };
    let ((ptr, mtr), (pte, mte)) = (pick(&train), pick(&test));
    let e = subset_errors((&ptr, &mtr), (&pte, &mte));
    Some(RegistrationSummary {
        train_rows: train.len(),
        test_rows: test.len(),
        angle_deg: e.registration_angle_deg,
        translation_mm: e.registration_translation_mm,
        test_raw: e.test_raw,
        test_registered: e.test_registered,
        train_registered: e.train_registered,
    })
}

/// The backbone of one equilibrium as JSON.
fn shape_json(sh: &Shape) -> ShapeJson {
    ShapeJson {
        s_m: sh.s.clone(),
        position_m: sh.position.iter().map(|p| [p.x, p.y, p.z]).collect(),
        phi_rad: sh.phi().into_iter().map(|p| p.is_finite().then_some(p)).collect(),
        psi_rad: sh.psi.clone(),
        dpsi_rad_per_m: sh.dpsi.clone(),
    }
}

/// The JSON record of a loaded step.
fn loaded_json(l: &crate::scene::loaded::LoadedStep) -> LoadedJson {
    let v = |x: &nalgebra::Vector3<f64>| [x.x, x.y, x.z];
    let rows = |m: &dyn Fn(usize, usize) -> f64, cols: usize| -> Vec<Vec<f64>> {
        (0..6).map(|r| (0..cols).map(|c| m(r, c)).collect()).collect()
    };
    let e = &l.equilibrium;
    let s = &e.sensitivity;
    LoadedJson {
        tip_force_n: v(&l.loads.tip_force),
        tip_moment_nm: v(&l.loads.tip_moment),
        distributed_n_per_m: l.loads.distributed.iter().map(v).collect(),
        base_force_n: v(&e.base_force),
        base_moment_nm: v(&e.base_moment),
        load_work_j: e.load_work(),
        potential_energy_j: e.potential_energy(),
        unloaded_tip_m: l.unloaded.as_ref().map(|u| v(&u.shape.tip_position())),
        tip_jacobian_alpha: rows(&|r, c| s.alpha[(r, c)], s.alpha.ncols()),
        tip_jacobian_beta: rows(&|r, c| s.beta[(r, c)], s.beta.ncols()),
        compliance: s.compliance.map(|c| rows(&|r, k| c[(r, k)], 6)),
    }
}
