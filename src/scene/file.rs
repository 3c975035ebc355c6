//! The scene file format (TOML). Units are in the key names (`_mm`, `_deg`, `_gpa`, `_per_mm`)
//! or in a `unit` field; unknown keys are errors. See README.md for the full reference.

use crate::error::{Error, Result};
use crate::mechanics::model::SolveOptions;
use crate::mechanics::sweep::Input;
use crate::mechanics::{Configuration, Material, ModelKind, Robot, Tube};
use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    name: String,
    #[serde(default)]
    description: String,
    /// Where s = 0 is and why (free text, shown in the recording).
    #[serde(default)]
    arc_length_origin: String,
    tubes: Vec<TubeFile>,
    #[serde(default)]
    models: ModelsFile,
    actuation: ActuationFile,
    markers: Option<MarkersFile>,
    #[serde(default)]
    recording: RecordingFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TubeFile {
    name: String,
    outer_diameter_mm: f64,
    inner_diameter_mm: f64,
    straight_length_mm: f64,
    curved_length_mm: f64,
    curvature_per_mm: f64,
    #[serde(default)]
    precurvature_angle_deg: f64,
    youngs_modulus_gpa: Option<f64>,
    poisson_ratio: Option<f64>,
    shear_modulus_gpa: Option<f64>,
    /// Direct stiffness overrides (e.g. when only relative stiffness is known).
    bending_stiffness_nm2: Option<f64>,
    torsional_stiffness_nm2: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelsFile {
    #[serde(default = "all_models")]
    run: Vec<ModelKind>,
    #[serde(default = "default_step_mm")]
    max_step_mm: f64,
    #[serde(default = "yes")]
    closed_form: bool,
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
struct ActuationFile {
    alpha_deg: Vec<f64>,
    beta_mm: Vec<f64>,
    configurations: Option<Vec<ConfigFile>>,
    sweep: Option<SweepFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigFile {
    alpha_deg: Option<Vec<f64>>,
    beta_mm: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    input: String,
    tube: String,
    unit: String,
    from: f64,
    to: f64,
    step: f64,
    #[serde(default)]
    back: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MarkersFile {
    file: String,
    #[serde(default)]
    columns: super::markers::ColumnMap,
    #[serde(default)]
    rows: Option<String>,
    /// Rows (indices into the selected rows) on which the reported registration is fitted.
    #[serde(default)]
    registration_rows: Option<String>,
    alpha_offset_deg: Option<Vec<f64>>,
    alpha_lag_deg: Option<Vec<f64>>,
    beta_lag_mm: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RecordingFile {
    #[serde(default = "default_frame_spacing")]
    frame_spacing_mm: f64,
    #[serde(default)]
    recording_id: Option<String>,
}

impl Default for RecordingFile {
    fn default() -> Self {
        RecordingFile { frame_spacing_mm: default_frame_spacing(), recording_id: None }
    }
}

fn default_frame_spacing() -> f64 {
    10.0
}

/// What the scene actuates.
#[derive(Debug, Clone, PartialEq)]
pub enum Actuation {
    /// One configuration.
    Single(Configuration),
    /// A list of configurations (solved in order, following the branch).
    List(Vec<Configuration>),
    /// A sweep of one input.
    Sweep {
        /// Configuration holding every other input.
        base: Configuration,
        /// The swept input.
        input: Input,
        /// Input values in sweep order (SI: rad or m).
        values: Vec<f64>,
        /// Timeline-friendly name, e.g. `alpha_inner`.
        name: String,
        /// Display unit of the input (`deg`, `rad`, `mm`, `m`).
        unit: String,
    },
}

impl Actuation {
    /// Every configuration in order.
    pub fn configurations(&self) -> Vec<Configuration> {
        match self {
            Actuation::Single(c) => vec![c.clone()],
            Actuation::List(l) => l.clone(),
            Actuation::Sweep { base, input, values, .. } => values.iter().map(|&v| input.apply(base, v)).collect(),
        }
    }
}

/// Where the scene's measured markers come from.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSource {
    /// Path as written in the scene (relative to the scene file).
    pub file: String,
    /// Column mapping.
    pub columns: super::markers::ColumnMap,
    /// Optional row selection, e.g. `"0..870"` or `"0,5,10"`.
    pub rows: Option<String>,
    /// Rows (indices into the selected rows) to fit the reported registration on; default:
    /// every ~10th row, tested on the row 5 later.
    pub registration_rows: Option<super::markers::RowSelection>,
    /// Input model applied to the marker rows (offsets, direction-dependent lag).
    pub input: super::compare::InputModel,
}

/// A validated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// Where s = 0 is and why.
    pub arc_length_origin: String,
    /// The robot.
    pub robot: Robot,
    /// Models to run.
    pub models: Vec<ModelKind>,
    /// Solver options.
    pub options: SolveOptions,
    /// Actuation.
    pub actuation: Actuation,
    /// Measured markers, if any.
    pub markers: Option<MarkerSource>,
    /// Spacing of drawn material frames [m].
    pub frame_spacing: f64,
    /// Fixed recording id, if given.
    pub recording_id: Option<String>,
}

/// Maps a domain field name (`tubes[0] (outer).inner_diameter`) to the scene key that sets it.
fn scene_key(field: &str) -> String {
    const KEYS: [(&str, &str); 7] = [
        (".outer_diameter", ".outer_diameter_mm"),
        (".inner_diameter", ".inner_diameter_mm"),
        (".straight_length", ".straight_length_mm"),
        (".curved_length", ".curved_length_mm"),
        (".precurvature_angle", ".precurvature_angle_deg"),
        (".precurvature", ".curvature_per_mm"),
        (".length", ".straight_length_mm + curved_length_mm"),
    ];
    for (from, to) in KEYS {
        if let Some(stem) = field.strip_suffix(from) {
            return format!("{stem}{to}");
        }
    }
    field.to_string()
}

const MM: f64 = 1e-3;
const DEG: f64 = std::f64::consts::PI / 180.0;

fn positive(field: String, v: f64) -> Result<f64> {
    if !v.is_finite() || v <= 0.0 {
        return Err(Error::invalid(field, format!("must be a positive number, got {v}")));
    }
    Ok(v)
}

/// Parses and validates a scene from TOML text. Errors name the field and the reason.
pub fn parse(text: &str) -> Result<Scene> {
    let f: SceneFile = toml::from_str(text).map_err(|e| Error::Scene { reason: e.to_string().trim_end().to_string() })?;
    let mut tubes = Vec::new();
    for (i, t) in f.tubes.iter().enumerate() {
        let field = |k: &str| format!("tubes[{i}] ({}).{k}", t.name);
        let material = match (t.youngs_modulus_gpa, t.poisson_ratio) {
            (Some(e), Some(nu)) => Material {
                youngs_modulus: positive(field("youngs_modulus_gpa"), e)? * 1e9,
                poisson_ratio: nu,
                shear_modulus: t.shear_modulus_gpa.map(|g| g * 1e9),
            },
            (None, _) if t.bending_stiffness_nm2.is_some() => Material { youngs_modulus: 1.0, poisson_ratio: t.poisson_ratio.unwrap_or(0.3), shear_modulus: None },
            _ => return Err(Error::invalid(field("youngs_modulus_gpa"), "give youngs_modulus_gpa and poisson_ratio, or bending_stiffness_nm2")),
        };
        if !(material.poisson_ratio > -1.0 && material.poisson_ratio < 0.5) {
            return Err(Error::invalid(field("poisson_ratio"), format!("must lie in (−1, 0.5), got {}", material.poisson_ratio)));
        }
        let mut tube = Tube::from_material(
            t.name.clone(),
            t.outer_diameter_mm * MM,
            t.inner_diameter_mm * MM,
            t.straight_length_mm * MM,
            t.curved_length_mm * MM,
            t.curvature_per_mm / MM,
            material,
        );
        tube.precurvature_angle = t.precurvature_angle_deg * DEG;
        if let Some(ei) = t.bending_stiffness_nm2 {
            tube.bending_stiffness = positive(field("bending_stiffness_nm2"), ei)?;
            tube.torsional_stiffness = ei / (1.0 + material.poisson_ratio);
        }
        if let Some(gj) = t.torsional_stiffness_nm2 {
            tube.torsional_stiffness = positive(field("torsional_stiffness_nm2"), gj)?;
        }
        tubes.push(tube);
    }
    let robot = Robot::new(tubes).map_err(|e| match e {
        Error::Invalid { field, reason } => Error::invalid(scene_key(&field), format!("{reason} (values in SI units)")),
        other => other,
    })?;
    let n = robot.len();
    let names: Vec<&str> = robot.tubes().iter().map(|t| t.name.as_str()).collect();
    let to_cfg = |alpha: &[f64], beta: &[f64], field: &str| -> Result<Configuration> {
        let c = Configuration { alpha: alpha.iter().map(|a| a * DEG).collect(), beta: beta.iter().map(|b| b * MM).collect() };
        c.validate(&robot).map_err(|e| match e {
            Error::Invalid { field: f, reason } => Error::invalid(format!("{field}.{}", f.replace("alpha", "alpha_deg").replace("beta", "beta_mm")), reason),
            other => other,
        })?;
        Ok(c)
    };
    let a = &f.actuation;
    let base = to_cfg(&a.alpha_deg, &a.beta_mm, "actuation")?;
    let actuation = match (&a.configurations, &a.sweep) {
        (Some(_), Some(_)) => return Err(Error::invalid("actuation", "give either configurations or sweep, not both")),
        (Some(list), None) => {
            if list.is_empty() {
                return Err(Error::invalid("actuation.configurations", "is empty"));
            }
            let mut out = Vec::new();
            for (k, c) in list.iter().enumerate() {
                let alpha = c.alpha_deg.clone().unwrap_or_else(|| a.alpha_deg.clone());
                let beta = c.beta_mm.clone().unwrap_or_else(|| a.beta_mm.clone());
                out.push(to_cfg(&alpha, &beta, &format!("actuation.configurations[{k}]"))?);
            }
            Actuation::List(out)
        }
        (None, Some(s)) => {
            let tube = names.iter().position(|&x| x == s.tube).ok_or_else(|| {
                Error::invalid("actuation.sweep.tube", format!("no tube named {:?} (tubes: {})", s.tube, names.join(", ")))
            })?;
            let (input, scale) = match (s.input.as_str(), s.unit.as_str()) {
                ("alpha", "deg") => (Input::Alpha(tube), DEG),
                ("alpha", "rad") => (Input::Alpha(tube), 1.0),
                ("beta", "mm") => (Input::Beta(tube), MM),
                ("beta", "m") => (Input::Beta(tube), 1.0),
                ("alpha", u) | ("beta", u) => {
                    return Err(Error::invalid("actuation.sweep.unit", format!("{u:?} does not fit input {:?} (alpha: deg|rad, beta: mm|m)", s.input)))
                }
                (i, _) => return Err(Error::invalid("actuation.sweep.input", format!("{i:?} is not alpha or beta"))),
            };
            if !(s.step.is_finite() && s.step > 0.0) || !s.from.is_finite() || !s.to.is_finite() {
                return Err(Error::invalid("actuation.sweep.step", "from/to must be finite and step positive"));
            }
            let values: Vec<f64> = crate::mechanics::sweep::ramp(s.from * scale, s.to * scale, s.step * scale, s.back);
            for (k, &v) in values.iter().enumerate() {
                input.apply(&base, v).validate(&robot).map_err(|e| Error::invalid(format!("actuation.sweep (value {} {})", values[k] / scale, s.unit), e.to_string()))?;
            }
            Actuation::Sweep { base, input, values, name: format!("{}_{}", s.input, s.tube), unit: s.unit.clone() }
        }
        (None, None) => Actuation::Single(base),
    };
    if f.models.run.is_empty() {
        return Err(Error::invalid("models.run", "lists no model"));
    }
    let step = positive("models.max_step_mm".into(), f.models.max_step_mm)? * MM;
    let options = SolveOptions { max_step: step, closed_form: f.models.closed_form, ..SolveOptions::default() };
    Ok(Scene {
        name: f.name,
        description: f.description,
        arc_length_origin: f.arc_length_origin,
        robot,
        models: f.models.run,
        options,
        actuation,
        markers: match f.markers {
            None => None,
            Some(m) => {
                let per_tube = |v: &Option<Vec<f64>>, key: &str, scale: f64| -> Result<Vec<f64>> {
                    match v {
                        None => Ok(vec![0.0; n]),
                        Some(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v.iter().map(|x| x * scale).collect()),
                        Some(v) => Err(Error::invalid(format!("markers.{key}"), format!("needs {n} finite values, got {v:?}"))),
                    }
                };
                let input = super::compare::InputModel {
                    alpha_offset: per_tube(&m.alpha_offset_deg, "alpha_offset_deg", DEG)?,
                    alpha_lag: per_tube(&m.alpha_lag_deg, "alpha_lag_deg", DEG)?,
                    beta_lag: per_tube(&m.beta_lag_mm, "beta_lag_mm", MM)?,
                };
                let registration_rows = m
                    .registration_rows
                    .as_deref()
                    .map(super::markers::RowSelection::parse)
                    .transpose()
                    .map_err(|r| Error::invalid("markers.registration_rows", r))?;
                if let Some(r) = &m.rows {
                    super::markers::RowSelection::parse(r).map_err(|e| Error::invalid("markers.rows", e))?;
                }
                Some(MarkerSource { file: m.file, columns: m.columns, rows: m.rows, registration_rows, input })
            }
        },
        frame_spacing: positive("recording.frame_spacing_mm".into(), f.recording.frame_spacing_mm)? * MM,
        recording_id: f.recording.recording_id,
    })
}

/// The scene text with calibrated tubes and input model written in (for `cannula fit`).
/// Comments of the original are not kept; `header` is prepended as comment lines.
pub fn calibrated_toml(
    original: &str,
    robot: &Robot,
    input: &super::compare::InputModel,
    markers_file: Option<&str>,
    header: &str,
) -> Result<String> {
    let mut doc: toml::Table = original.parse().map_err(|e: toml::de::Error| Error::Scene { reason: e.to_string() })?;
    let tubes = doc.get_mut("tubes").and_then(|t| t.as_array_mut()).ok_or_else(|| Error::invalid("tubes", "missing"))?;
    for (t, tube) in tubes.iter_mut().zip(robot.tubes()) {
        let t = t.as_table_mut().ok_or_else(|| Error::invalid("tubes", "not a table"))?;
        t.insert("curvature_per_mm".into(), toml::Value::Float(tube.precurvature * MM));
        t.insert("bending_stiffness_nm2".into(), toml::Value::Float(tube.bending_stiffness));
        t.insert("torsional_stiffness_nm2".into(), toml::Value::Float(tube.torsional_stiffness));
    }
    if let Some(m) = doc.get_mut("markers").and_then(|m| m.as_table_mut()) {
        let arr = |v: &[f64], s: f64| toml::Value::Array(v.iter().map(|x| toml::Value::Float(x / s)).collect());
        m.insert("alpha_offset_deg".into(), arr(&input.alpha_offset, DEG));
        m.insert("alpha_lag_deg".into(), arr(&input.alpha_lag, DEG));
        m.insert("beta_lag_mm".into(), arr(&input.beta_lag, MM));
        if let Some(f) = markers_file {
            m.insert("file".into(), toml::Value::String(f.to_string()));
        }
    }
    if let Some(name) = doc.get_mut("name") {
        *name = toml::Value::String(format!("{}-calibrated", name.as_str().unwrap_or("scene")));
    }
    let body = toml::to_string(&doc).map_err(|e| Error::Scene { reason: e.to_string() })?;
    let head: String = header.lines().map(|l| format!("# {l}\n")).collect();
    Ok(head + &body)
}
