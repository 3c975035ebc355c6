//! The scene file format (TOML) as written: units in the key names (`_mm`, `_deg`, `_gpa`,
//! `_per_mm`) or in a `unit` field; unknown keys are errors. See README.md for the reference.
//! Plain data: validation into a [`super::Scene`] is in [`mod@super::parse`].

use crate::measurement::markers::ColumnMap;
use cannula_core::ModelKind;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    pub(crate) name: String,
    #[serde(default)]
    pub(crate) description: String,
    /// Where s = 0 is and why (free text, shown in the recording).
    #[serde(default)]
    pub(crate) arc_length_origin: String,
    pub(crate) tubes: Vec<TubeFile>,
    #[serde(default)]
    pub(crate) models: ModelsFile,
    pub(crate) actuation: ActuationFile,
    pub(crate) markers: Option<MarkersFile>,
    pub(crate) loads: Option<LoadsFile>,
    pub(crate) targets: Option<TargetsFile>,
    #[serde(default)]
    pub(crate) recording: RecordingFile,
    #[serde(default)]
    pub(crate) limits: LimitsFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TubeFile {
    pub(crate) name: String,
    pub(crate) outer_diameter_mm: f64,
    pub(crate) inner_diameter_mm: f64,
    pub(crate) straight_length_mm: f64,
    pub(crate) curved_length_mm: f64,
    /// The arc's curvature; absent when `curvature_table` gives u* along the curve.
    pub(crate) curvature_per_mm: Option<f64>,
    #[serde(default)]
    pub(crate) precurvature_angle_deg: f64,
    /// u*_z of the arc (a helix).
    #[serde(default)]
    pub(crate) torsion_per_mm: f64,
    /// Width of the smoothed ends of the curve (0: off).
    #[serde(default)]
    pub(crate) onset_width_mm: f64,
    pub(crate) curvature_table: Option<CurvatureTableFile>,
    /// Where EI and GJ change along the tube (stepped or laser-cut tubes).
    #[serde(default)]
    pub(crate) stiffness_steps: Vec<StiffnessStepFile>,
    pub(crate) youngs_modulus_gpa: Option<f64>,
    pub(crate) poisson_ratio: Option<f64>,
    pub(crate) shear_modulus_gpa: Option<f64>,
    /// Direct stiffness overrides (e.g. when only relative stiffness is known).
    pub(crate) bending_stiffness_nm2: Option<f64>,
    pub(crate) torsional_stiffness_nm2: Option<f64>,
}

/// A change of a tube's stiffness from `from_mm` (arc length from its proximal end) on: EI and GJ
/// given directly, or a cross section (OD, ID) of the tube's material.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StiffnessStepFile {
    pub(crate) from_mm: f64,
    pub(crate) bending_stiffness_nm2: Option<f64>,
    pub(crate) torsional_stiffness_nm2: Option<f64>,
    pub(crate) outer_diameter_mm: Option<f64>,
    pub(crate) inner_diameter_mm: Option<f64>,
}

/// u* along a tube's curve, inline or from a CSV file (columns s_mm, x_per_mm and optionally
/// y_per_mm, z_per_mm), arc length from the start of the curve.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CurvatureTableFile {
    pub(crate) s_mm: Option<Vec<f64>>,
    pub(crate) x_per_mm: Option<Vec<f64>>,
    pub(crate) y_per_mm: Option<Vec<f64>>,
    pub(crate) z_per_mm: Option<Vec<f64>>,
    pub(crate) file: Option<String>,
    #[serde(default)]
    pub(crate) interpolation: InterpolationFile,
}

#[derive(Debug, Deserialize, Default, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub(crate) enum InterpolationFile {
    #[default]
    Linear,
    Cubic,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ModelsFile {
    #[serde(default = "all_models")]
    pub(crate) run: Vec<ModelKind>,
    #[serde(default = "default_step_mm")]
    pub(crate) max_step_mm: f64,
    #[serde(default = "yes")]
    pub(crate) closed_form: bool,
}

impl Default for ModelsFile {
    fn default() -> Self {
        ModelsFile { run: all_models(), max_step_mm: default_step_mm(), closed_form: true }
    }
}

fn all_models() -> Vec<ModelKind> {
    ModelKind::ALL.to_vec()
}
fn default_step_mm() -> f64 {
    0.25
}
fn yes() -> bool {
    true
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ActuationFile {
    pub(crate) alpha_deg: Vec<f64>,
    pub(crate) beta_mm: Vec<f64>,
    pub(crate) configurations: Option<Vec<ConfigFile>>,
    pub(crate) sweep: Option<SweepFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ConfigFile {
    pub(crate) alpha_deg: Option<Vec<f64>>,
    pub(crate) beta_mm: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SweepFile {
    pub(crate) input: String,
    #[serde(default)]
    pub(crate) tube: Option<String>,
    pub(crate) unit: String,
    pub(crate) from: f64,
    pub(crate) to: f64,
    pub(crate) step: f64,
    #[serde(default)]
    pub(crate) back: bool,
}

/// `[markers.registration]`: p_measured = R p_model + t, R from a rotation vector.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RegistrationFile {
    /// Axis × angle \[deg\].
    pub(crate) rotation_vector_deg: Vec<f64>,
    pub(crate) translation_mm: Vec<f64>,
}

/// `[loads]`: external loads in the plate frame (the recording's world frame; the robot leaves
/// the plate along +z), all optional. Dead loads on the bending-and-torsion model.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LoadsFile {
    #[serde(default)]
    pub(crate) tip_force_n: Option<Vec<f64>>,
    #[serde(default)]
    pub(crate) tip_moment_nm: Option<Vec<f64>>,
    /// Gravity: each tube carries its weight ρ A g per length.
    #[serde(default)]
    pub(crate) gravity_m_per_s2: Option<Vec<f64>>,
    /// Per tube; default nitinol (6450 kg/m³).
    #[serde(default)]
    pub(crate) density_kg_per_m3: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MarkersFile {
    pub(crate) file: String,
    #[serde(default)]
    pub(crate) columns: ColumnMap,
    #[serde(default)]
    pub(crate) rows: Option<String>,
    /// Rows (indices into the selected rows) on which the reported registration is fitted.
    #[serde(default)]
    pub(crate) registration_rows: Option<String>,
    /// Rows (indices into the selected rows) `fit` trains on, and tests on.
    #[serde(default)]
    pub(crate) train_rows: Option<String>,
    #[serde(default)]
    pub(crate) test_rows: Option<String>,
    /// A fixed registration (model frame → measurement frame), e.g. written by `fit`.
    #[serde(default)]
    pub(crate) registration: Option<RegistrationFile>,
    pub(crate) alpha_offset_deg: Option<Vec<f64>>,
    pub(crate) alpha_lag_deg: Option<Vec<f64>>,
    pub(crate) beta_lag_mm: Option<Vec<f64>>,
    pub(crate) alpha_play_deg: Option<Vec<f64>>,
    pub(crate) beta_play_mm: Option<Vec<f64>>,
    pub(crate) alpha_drag_deg: Option<Vec<f64>>,
    pub(crate) beta_drag_mm: Option<Vec<f64>>,
    pub(crate) latency_s: Option<f64>,
}

/// `[targets]`: tip targets for `cannula reach` (see [`super::targets`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TargetsFile {
    /// Tip positions [mm], `[[x, y, z], …]`.
    pub(crate) positions_mm: Option<Vec<Vec<f64>>>,
    /// A target CSV (relative to the scene), as `reach --targets`.
    pub(crate) file: Option<String>,
    /// Vertices of a polyline [mm] walked at `speed_mm_per_s`, sampled at `rate_hz`.
    pub(crate) polyline_mm: Option<Vec<Vec<f64>>>,
    pub(crate) speed_mm_per_s: Option<f64>,
    pub(crate) rate_hz: Option<f64>,
    /// Follow the targets as one path (default: true for a polyline).
    pub(crate) path: Option<bool>,
    /// Tip direction at every target (normalised).
    pub(crate) direction: Option<Vec<f64>>,
    /// A 1° direction error costs as much as this many mm.
    pub(crate) weight_mm_per_deg: Option<f64>,
    /// Smallest accepted stability margin, in [0, 1).
    pub(crate) margin: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RecordingFile {
    #[serde(default = "default_frame_spacing")]
    pub(crate) frame_spacing_mm: f64,
    #[serde(default)]
    pub(crate) recording_id: Option<String>,
}

impl Default for RecordingFile {
    fn default() -> Self {
        RecordingFile { frame_spacing_mm: default_frame_spacing(), recording_id: None }
    }
}

fn default_frame_spacing() -> f64 {
    10.0
}

/// `[limits]`: how much work a scene may ask for (see [`super::Limits`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct LimitsFile {
    pub(crate) max_configurations: u64,
    pub(crate) max_nodes_per_shape: u64,
    pub(crate) max_bending_turns: f64,
    pub(crate) max_load_number: f64,
    pub(crate) max_table_knots: u64,
}

impl Default for LimitsFile {
    fn default() -> Self {
        let d = super::Limits::default();
        LimitsFile {
            max_configurations: d.max_configurations as u64,
            max_nodes_per_shape: d.max_nodes_per_shape as u64,
            max_bending_turns: d.max_bending_turns,
            max_load_number: d.max_load_number,
            max_table_knots: d.max_table_knots as u64,
        }
    }
}
