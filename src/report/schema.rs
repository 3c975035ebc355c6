//! The JSON schema of `cannula solve --format json` (documented in README.md): plain records,
//! SI units in the key names.

use crate::measurement::errors::ErrorStats;
use crate::measurement::stats::Stats;
use cannula_core::{Method, ModelKind};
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
    /// The scene file's keys and values as written (dotted paths, the file's units).
    pub scene_parameters: std::collections::BTreeMap<String, String>,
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
    /// Two-tube snap-free design test at the first configuration (see [`super::design::design_check`]).
    pub design: Option<DesignCheck>,
    /// What the tubes allow (tubes that are not planar arcs: no closed form, no design test).
    pub notes: Vec<String>,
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
    /// α \[rad\].
    pub alpha_rad: Vec<f64>,
    /// β \[m\].
    pub beta_m: Vec<f64>,
    /// Per model.
    pub models: Vec<ModelReport>,
    /// Measured tip \[m\] if markers are given.
    pub measured_tip_m: Option<[f64; 3]>,
    /// Source row of the marker.
    pub marker_row: Option<usize>,
    /// With `[loads]`: the loads and what the loaded bending-and-torsion equilibrium adds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loaded: Option<LoadedJson>,
}

/// The loaded bending-and-torsion equilibrium of one step (plate = world frame, SI units). The
/// pose rows of the Jacobians are tip x, y, z \[m\] and the small rotation of the distal tube's
/// material frame about x, y, z \[rad\].
#[derive(Debug, Serialize)]
pub struct LoadedJson {
    /// Force at the distal tip \[N\].
    pub tip_force_n: [f64; 3],
    /// Moment at the distal tip [N·m].
    pub tip_moment_nm: [f64; 3],
    /// Force per length carried by each tube (its weight) [N/m].
    pub distributed_n_per_m: Vec<[f64; 3]>,
    /// Force the plate exerts on the robot \[N\].
    pub base_force_n: [f64; 3],
    /// Moment the plate exerts on the robot about its origin [N·m].
    pub base_moment_nm: [f64; 3],
    /// Work of the tip force and the weights \[J\] (the tip moment has no potential).
    pub load_work_j: f64,
    /// Elastic energy − load work \[J\].
    pub potential_energy_j: f64,
    /// Tip of the unloaded equilibrium at the same inputs \[m\].
    pub unloaded_tip_m: Option<[f64; 3]>,
    /// ∂pose/∂α: 6 rows, one column per tube [m/rad, rad/rad].
    pub tip_jacobian_alpha: Vec<Vec<f64>>,
    /// ∂pose/∂β: 6 rows, one column per tube [m/m, rad/m].
    pub tip_jacobian_beta: Vec<Vec<f64>>,
    /// ∂pose/∂(F, M): 6 rows; columns F_x, F_y, F_z [per N], M_x, M_y, M_z [per N·m] (where
    /// the solve computed it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compliance: Option<Vec<Vec<f64>>>,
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
    /// |model tip − measured tip| \[mm\] of the selected equilibrium.
    pub tip_error_mm: Option<f64>,
    /// Angle between model and measured tip tangent \[deg\].
    pub tangent_error_deg: Option<f64>,
    /// |model − measured| at each measured backbone point \[mm\].
    pub point_errors_mm: Vec<f64>,
    /// Backbone of the selected equilibrium (only with `solve --shape`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<ShapeJson>,
}

/// Sampled backbone of one equilibrium (SI units).
#[derive(Debug, Serialize)]
pub struct ShapeJson {
    /// Arc length of each node \[m\].
    pub s_m: Vec<f64>,
    /// Backbone position \[m\].
    pub position_m: Vec<[f64; 3]>,
    /// Curvature direction φ(s) \[rad\] (null where the backbone is straight).
    pub phi_rad: Vec<Option<f64>>,
    /// ψ_i(s) per tube \[rad\].
    pub psi_rad: Vec<Vec<f64>>,
    /// ψ_i'(s) per tube [rad/m].
    pub dpsi_rad_per_m: Vec<Vec<f64>>,
}

/// One equilibrium.
#[derive(Debug, Serialize)]
pub struct EquilibriumJson {
    /// How it was computed.
    pub method: Method,
    /// Tip position \[m\].
    pub tip_m: [f64; 3],
    /// Tip tangent (unit).
    pub tip_tangent: [f64; 3],
    /// θ(0) = ψ_2(0) − ψ_1(0) at the plate for two tubes \[rad\].
    pub theta0_rad: Option<f64>,
    /// ψ_i at each tube tip \[rad\].
    pub tip_angles_rad: Vec<f64>,
    /// Stored energy \[J\].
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
    /// θ(0) before \[rad\] (two tubes).
    pub theta0_before_rad: Option<f64>,
    /// θ(0) after \[rad\] (two tubes).
    pub theta0_after_rad: Option<f64>,
    /// Tip angles before \[rad\].
    pub tip_angles_before_rad: Vec<f64>,
    /// Tip angles after \[rad\].
    pub tip_angles_after_rad: Vec<f64>,
    /// Energy released \[J\].
    pub energy_released_j: f64,
}

/// Tip-error statistics of one model.
#[derive(Debug, Serialize)]
pub struct MarkerSummary {
    /// Model.
    pub model: ModelKind,
    /// Rows compared.
    pub rows: usize,
    /// Tip position error \[mm\].
    pub tip_error_mm: Stats,
    /// Tip error in % of each row's robot length.
    pub tip_error_percent_length: Stats,
    /// Tip tangent error \[deg\] (rows with a tangent).
    pub tangent_error_deg: Option<Stats>,
    /// Tip roll error about the tangent \[deg\], the sensor's mounting roll removed (rows with a
    /// tangent and a roll axis).
    pub roll_error_deg: Option<Stats>,
    /// The mounting roll estimated on these rows (circular mean) \[deg\].
    pub roll_mount_deg: Option<f64>,
    /// Angle between the measured and the model's tip frame (mount removed) \[deg\].
    pub orientation_error_deg: Option<Stats>,
    /// Error at the measured backbone points \[mm\] (files with points).
    pub point_error_mm: Option<Stats>,
    /// Rigid registration fitted (Kabsch) on the chosen training rows (see [`super::build::report`]).
    pub registration: Option<RegistrationSummary>,
}

/// Errors before and after a rigid registration fitted on a training subset.
#[derive(Debug, Serialize)]
pub struct RegistrationSummary {
    /// Training rows (indices into the steps).
    pub train_rows: usize,
    /// Test rows (disjoint).
    pub test_rows: usize,
    /// Rotation angle \[deg\].
    pub angle_deg: f64,
    /// Translation \[mm\].
    pub translation_mm: [f64; 3],
    /// Training rows after registration.
    pub train_registered: ErrorStats,
    /// Test rows without registration.
    pub test_raw: ErrorStats,
    /// Test rows after the training registration.
    pub test_registered: ErrorStats,
}
