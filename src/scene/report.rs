//! Machine-readable results of a run (the JSON of `cannula solve --format json`, documented in
//! README.md) and their table / CSV renderings.

use super::compare::{errors, kabsch, ErrorStats, Prediction, Rigid};
use super::fit::default_split;
use super::markers::{stats, Marker, RowSelection, Stats};
use super::run::Run;
use crate::mechanics::{Equilibrium, ModelKind};
use serde::Serialize;

/// Format version of the JSON; bumped on any incompatible change.
pub const SCHEMA_VERSION: u32 = 1;

/// Top-level report.
#[derive(Debug, Serialize)]
pub struct Report {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Scene name.
    pub scene: String,
    /// Step timeline name.
    pub timeline: String,
    /// Display unit of the swept input (sweeps only).
    pub input_unit: Option<String>,
    /// One entry per configuration.
    pub steps: Vec<StepReport>,
    /// Snaps of the bending-torsion model (sweeps only).
    pub snaps: Vec<SnapJson>,
    /// Tip-error statistics per model (scenes with markers only).
    pub marker_summary: Vec<MarkerSummary>,
    /// Lists: steps where a model's selected equilibrium is not the continuation of the
    /// previous step's (its branch ended in between).
    pub branch_changes: Vec<BranchChange>,
    /// Two-tube snap-free design test at the first configuration (see [`design_check`]).
    pub design: Option<DesignCheck>,
}

/// The two-tube snap-free test of `model.md` for one configuration's overlap.
#[derive(Debug, Serialize)]
pub struct DesignCheck {
    /// λ = (A/2) L² of the doubly curved link.
    pub lambda: f64,
    /// b = L_eff / L.
    pub b: f64,
    /// cos √λ − b √λ sin √λ (with √λ < π/2): > 0 means snap-free for every Δα.
    pub margin: f64,
    /// The verdict.
    pub snap_free: bool,
}

/// The snap-free test for a two-tube scene at `cfg` (None for other tube counts).
pub fn design_check(robot: &crate::mechanics::Robot, cfg: &crate::mechanics::Configuration) -> Option<DesignCheck> {
    let tt = crate::mechanics::two_tube::TwoTube::new(robot, cfg).ok()?;
    Some(DesignCheck { lambda: tt.lambda(), b: tt.b(), margin: tt.snap_free_margin(), snap_free: tt.is_snap_free() })
}

/// A list step whose selected equilibrium left the previous step's branch.
#[derive(Debug, Serialize)]
pub struct BranchChange {
    /// Step index.
    pub step: usize,
    /// Model.
    pub model: ModelKind,
}

/// One configuration.
#[derive(Debug, Serialize)]
pub struct StepReport {
    /// 0-based index.
    pub index: usize,
    /// Swept input value (SI) or null.
    pub input_value: Option<f64>,
    /// α [rad].
    pub alpha_rad: Vec<f64>,
    /// β [m].
    pub beta_m: Vec<f64>,
    /// Per model.
    pub models: Vec<ModelReport>,
    /// Measured tip [m] if markers are given.
    pub measured_tip_m: Option<[f64; 3]>,
    /// Source row of the marker.
    pub marker_row: Option<usize>,
}

/// One model at one configuration.
#[derive(Debug, Serialize)]
pub struct ModelReport {
    /// Model name.
    pub model: ModelKind,
    /// Index of the selected equilibrium in `equilibria`.
    pub selected: usize,
    /// Search starts that did not converge.
    pub failed_starts: usize,
    /// Every equilibrium found.
    pub equilibria: Vec<EquilibriumJson>,
    /// |model tip − measured tip| [mm] of the selected equilibrium.
    pub tip_error_mm: Option<f64>,
    /// Angle between model and measured tip tangent [deg].
    pub tangent_error_deg: Option<f64>,
    /// |model − measured| at each measured backbone point [mm].
    pub point_errors_mm: Vec<f64>,
    /// Backbone of the selected equilibrium (only with `solve --shape`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<ShapeJson>,
}

/// Sampled backbone of one equilibrium (SI units).
#[derive(Debug, Serialize)]
pub struct ShapeJson {
    /// Arc length of each node [m].
    pub s_m: Vec<f64>,
    /// Backbone position [m].
    pub position_m: Vec<[f64; 3]>,
    /// Curvature direction φ(s) [rad] (null where the backbone is straight).
    pub phi_rad: Vec<Option<f64>>,
    /// ψ_i(s) per tube [rad].
    pub psi_rad: Vec<Vec<f64>>,
    /// ψ_i'(s) per tube [rad/m].
    pub dpsi_rad_per_m: Vec<Vec<f64>>,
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

/// One equilibrium.
#[derive(Debug, Serialize)]
pub struct EquilibriumJson {
    /// How it was computed.
    pub method: crate::mechanics::Method,
    /// Tip position [m].
    pub tip_m: [f64; 3],
    /// Tip tangent (unit).
    pub tip_tangent: [f64; 3],
    /// θ(0) = ψ_2(0) − ψ_1(0) at the plate for two tubes [rad].
    pub theta0_rad: Option<f64>,
    /// ψ_i at each tube tip [rad].
    pub tip_angles_rad: Vec<f64>,
    /// Stored energy [J].
    pub energy_j: f64,
    /// Stable (local energy minimum).
    pub stable: bool,
    /// Stability measure (see `Stability`).
    pub stability_measure: f64,
    /// Smallest stability measure along the backbone.
    pub min_stability_measure: f64,
    /// Converged.
    pub converged: bool,
    /// Final residual.
    pub residual: f64,
    /// Iterations.
    pub iterations: usize,
}

/// A snap.
#[derive(Debug, Serialize)]
pub struct SnapJson {
    /// Step index where it happened.
    pub step: usize,
    /// Input value at the fold (SI).
    pub at: f64,
    /// Bracket of the fold (SI).
    pub bracket: f64,
    /// θ(0) before [rad] (two tubes).
    pub theta0_before_rad: Option<f64>,
    /// θ(0) after [rad] (two tubes).
    pub theta0_after_rad: Option<f64>,
    /// Tip angles before [rad].
    pub tip_angles_before_rad: Vec<f64>,
    /// Tip angles after [rad].
    pub tip_angles_after_rad: Vec<f64>,
    /// Energy released [J].
    pub energy_released_j: f64,
}

/// Tip-error statistics of one model.
#[derive(Debug, Serialize)]
pub struct MarkerSummary {
    /// Model.
    pub model: ModelKind,
    /// Rows compared.
    pub rows: usize,
    /// Tip position error [mm].
    pub tip_error_mm: Stats,
    /// Tip error in % of each row's robot length.
    pub tip_error_percent_length: Stats,
    /// Tip tangent error [deg] (rows with a tangent).
    pub tangent_error_deg: Option<Stats>,
    /// Error at the measured backbone points [mm] (files with points).
    pub point_error_mm: Option<Stats>,
    /// Rigid registration fitted (Kabsch) on the chosen training rows (see [`report`]).
    pub registration: Option<RegistrationSummary>,
}

/// Errors before and after a rigid registration fitted on a training subset.
#[derive(Debug, Serialize)]
pub struct RegistrationSummary {
    /// Training rows (indices into the steps).
    pub train_rows: usize,
    /// Test rows (disjoint).
    pub test_rows: usize,
    /// Rotation angle [deg].
    pub angle_deg: f64,
    /// Translation [mm].
    pub translation_mm: [f64; 3],
    /// Training rows after registration.
    pub train_registered: ErrorStats,
    /// Test rows without registration.
    pub test_raw: ErrorStats,
    /// Test rows after the training registration.
    pub test_registered: ErrorStats,
}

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

/// Builds the report of a run. `registration_rows` (indices into the steps, the scene's
/// `markers.registration_rows`) chooses the rows the reported registration is fitted on; the
/// other rows are its test rows. Without it, [`default_split`] is used.
pub fn report(scene_name: &str, run: &Run, registration_rows: Option<&RowSelection>) -> Report {
    let mut steps = Vec::new();
    let nmodels = run.steps.first().map(|s| s.models.len()).unwrap_or(0);
    let mut errs: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = vec![(vec![], vec![], vec![]); nmodels];
    let mut points: Vec<Vec<f64>> = vec![Vec::new(); nmodels];
    for st in &run.steps {
        let mut models = Vec::new();
        for (mi, sol) in st.models.iter().enumerate() {
            let e = sol.selected();
            let point_errors_mm: Vec<f64> = st
                .marker
                .iter()
                .flat_map(|m| m.points.iter().map(|p| (e.shape.position_at(p.s) - p.position).norm() * 1e3))
                .collect();
            points[mi].extend(&point_errors_mm);
            let (tip_error_mm, tangent_error_deg) = match &st.marker {
                Some(m) => {
                    let err = (e.shape.tip_position() - m.tip).norm() * 1e3;
                    let length = *e.shape.s.last().unwrap();
                    errs[mi].0.push(err);
                    errs[mi].1.push(err / (length * 1e3) * 100.0);
                    let ang = m.tangent.map(|t| {
                        let z = e.shape.tip_frame().column(2).into_owned();
                        z.dot(&t).clamp(-1.0, 1.0).acos().to_degrees()
                    });
                    if let Some(a) = ang {
                        errs[mi].2.push(a);
                    }
                    (Some(err), ang)
                }
                None => (None, None),
            };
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
            .map(|(((mi, sol), (e, p, a)), pts)| MarkerSummary {
                point_error_mm: (!pts.is_empty()).then(|| stats(pts)),
                model: sol.model,
                rows: e.len(),
                tip_error_mm: stats(e),
                tip_error_percent_length: stats(p),
                tangent_error_deg: (!a.is_empty()).then(|| stats(a)),
                registration: registration_summary(run, mi, registration_rows),
            })
            .collect()
    } else {
        Vec::new()
    };
    Report {
        schema_version: SCHEMA_VERSION,
        scene: scene_name.to_string(),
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
        design: None,
    }
}

fn registration_summary(run: &Run, mi: usize, rows: Option<&RowSelection>) -> Option<RegistrationSummary> {
    let pairs: Vec<(Prediction, &Marker)> = run
        .steps
        .iter()
        .filter_map(|st| {
            let e = st.models[mi].selected();
            st.marker.as_ref().map(|m| {
                (
                    Prediction { tip: e.shape.tip_position(), tangent: e.shape.tip_frame().column(2).into_owned(), length: *e.shape.s.last().unwrap() },
                    m,
                )
            })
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
        translation_mm: [reg.translation.x * 1e3, reg.translation.y * 1e3, reg.translation.z * 1e3],
        train_registered: errors(&ptr, &mtr, &reg),
        test_raw: errors(&pte, &mte, &Rigid::identity()),
        test_registered: errors(&pte, &mte, &reg),
    })
}

/// One CSV/table row per (step, model, equilibrium).
fn rows(r: &Report) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for st in &r.steps {
        for m in &st.models {
            for (k, e) in m.equilibria.iter().enumerate() {
                out.push(vec![
                    st.index.to_string(),
                    m.model.name().to_string(),
                    k.to_string(),
                    (k == m.selected).to_string(),
                    format!("{:.9}", e.tip_m[0]),
                    format!("{:.9}", e.tip_m[1]),
                    format!("{:.9}", e.tip_m[2]),
                    e.theta0_rad.map(|t| format!("{t:.9}")).unwrap_or_default(),
                    format!("{:.6e}", e.energy_j),
                    e.stable.to_string(),
                    e.converged.to_string(),
                    format!("{:.2e}", e.residual),
                    e.iterations.to_string(),
                    if k == m.selected { m.tip_error_mm.map(|x| format!("{x:.4}")).unwrap_or_default() } else { String::new() },
                ]);
            }
        }
    }
    out
}

const HEADER: [&str; 14] = [
    "step", "model", "eq", "selected", "tip_x_m", "tip_y_m", "tip_z_m", "theta0_rad", "energy_j", "stable", "converged", "residual",
    "iterations", "tip_error_mm",
];

/// CSV rendering (one row per equilibrium).
pub fn csv(r: &Report) -> String {
    let mut s = HEADER.join(",") + "\n";
    for row in rows(r) {
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// Human-readable table.
pub fn table(r: &Report) -> String {
    let all: Vec<Vec<String>> = std::iter::once(HEADER.iter().map(|s| s.to_string()).collect()).chain(rows(r)).collect();
    let widths: Vec<usize> = (0..HEADER.len()).map(|c| all.iter().map(|r| r[c].chars().count()).max().unwrap_or(0)).collect();
    let mut s = format!("scene {} ({} steps)\n", r.scene, r.steps.len());
    for row in &all {
        let line: Vec<String> = row.iter().zip(&widths).map(|(v, w)| format!("{v:>w$}")).collect();
        s.push_str(line.join("  ").trim_end());
        s.push('\n');
    }
    for sn in &r.snaps {
        s.push_str(&format!(
            "snap at step {}: fold at {:.9} (±{:.1e}), θ(0) {:?} → {:?}, energy released {:.4e} J\n",
            sn.step, sn.at, sn.bracket, sn.theta0_before_rad, sn.theta0_after_rad, sn.energy_released_j
        ));
    }
    if let Some(d) = &r.design {
        s.push_str(&format!(
            "design (first configuration): λ = {:.4}, b = {:.4}, margin {:.4} → {}\n",
            d.lambda,
            d.b,
            d.margin,
            if d.snap_free { "snap-free for every Δα" } else { "NOT snap-free: some Δα has several equilibria and snaps" }
        ));
    }
    for b in &r.branch_changes {
        s.push_str(&format!(
            "branch change at step {} ({}): the previous step's equilibrium no longer exists; run a sweep to locate the fold\n",
            b.step,
            b.model.name()
        ));
    }
    for m in &r.marker_summary {
        s.push_str(&format!(
            "{}: tip error mean/median/max {:.2}/{:.2}/{:.2} mm ({:.2}/{:.2}/{:.2} % of length) over {} rows{}\n",
            m.model.name(),
            m.tip_error_mm.mean,
            m.tip_error_mm.median,
            m.tip_error_mm.max,
            m.tip_error_percent_length.mean,
            m.tip_error_percent_length.median,
            m.tip_error_percent_length.max,
            m.rows,
            m.tangent_error_deg.map(|t| format!(", tangent {:.1}/{:.1}/{:.1}°", t.mean, t.median, t.max)).unwrap_or_default()
        ));
        if let Some(p) = &m.point_error_mm {
            s.push_str(&format!("  backbone points: mean/median/max {:.2}/{:.2}/{:.2} mm\n", p.mean, p.median, p.max));
        }
        if let Some(r) = &m.registration {
            s.push_str(&format!(
                "  registration fitted on {} training rows ({:.2}°, t = [{:.2}, {:.2}, {:.2}] mm): train {:.2} mm; test raw {:.2} mm → registered {:.2} mm mean ({} rows)\n",
                r.train_rows,
                r.angle_deg,
                r.translation_mm[0],
                r.translation_mm[1],
                r.translation_mm[2],
                r.train_registered.tip_mm.mean,
                r.test_raw.tip_mm.mean,
                r.test_registered.tip_mm.mean,
                r.test_rows
            ));
        }
    }
    s
}
