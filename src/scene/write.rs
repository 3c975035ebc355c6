//! Writing scenes back: the calibrated scene of `cannula fit`.

use super::error::SceneError;
use crate::measurement::input_model::InputModel;
use crate::units::{to_per_mm, Unit};
use cannula_core::Robot;

/// The scene text with calibrated tubes and input model written in (for `cannula fit`).
/// Comments of the original are not kept; `header` is prepended as comment lines.
pub fn calibrated_toml(
    original: &str,
    robot: &Robot,
    input: &InputModel,
    markers_file: Option<&str>,
    header: &str,
) -> Result<String, SceneError> {
    let mut doc: toml::Table =
        original.parse().map_err(|e: toml::de::Error| SceneError::Format { reason: e.to_string() })?;
    let tubes = doc
        .get_mut("tubes")
        .and_then(|t| t.as_array_mut())
        .ok_or_else(|| SceneError::field("tubes", None, "missing"))?;
    for (t, tube) in tubes.iter_mut().zip(robot.tubes()) {
        let t = t.as_table_mut().ok_or_else(|| SceneError::field("tubes", None, "not a table"))?;
        t.insert("curvature_per_mm".into(), toml::Value::Float(to_per_mm(tube.precurvature)));
        t.insert("bending_stiffness_nm2".into(), toml::Value::Float(tube.bending_stiffness));
        t.insert("torsional_stiffness_nm2".into(), toml::Value::Float(tube.torsional_stiffness));
    }
    if let Some(m) = doc.get_mut("markers").and_then(|m| m.as_table_mut()) {
        let arr =
            |v: &[f64], u: Unit| toml::Value::Array(v.iter().map(|&x| toml::Value::Float(u.from_si(x))).collect());
        m.insert("alpha_offset_deg".into(), arr(&input.alpha_offset, Unit::Deg));
        m.insert("alpha_lag_deg".into(), arr(&input.alpha_lag, Unit::Deg));
        m.insert("beta_lag_mm".into(), arr(&input.beta_lag, Unit::Mm));
        if let Some(f) = markers_file {
            m.insert("file".into(), toml::Value::String(f.to_string()));
        }
    }
    if let Some(name) = doc.get_mut("name") {
        *name = toml::Value::String(format!("{}-calibrated", name.as_str().unwrap_or("scene")));
    }
    let body = toml::to_string(&doc).map_err(|e| SceneError::Format { reason: e.to_string() })?;
    let head: String = header.lines().map(|l| format!("# {l}\n")).collect();
    Ok(head + &body)
}
