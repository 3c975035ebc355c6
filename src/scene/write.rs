//! Writing scenes back: the calibrated scene of `cannula fit`.

use super::error::SceneError;
use crate::measurement::input_model::InputModel;
use crate::measurement::markers::RowSelection;
use crate::measurement::registration::Rigid;
use crate::units::{to_mm, to_per_mm, Unit};
use cannula_core::Robot;

/// What `cannula fit` writes back into a scene.
pub struct Calibrated<'a> {
    /// The calibrated robot (stiffnesses written explicitly).
    pub robot: &'a Robot,
    /// The calibrated input model.
    pub input: &'a InputModel,
    /// The marker file, absolute.
    pub markers_file: Option<&'a str>,
    /// The registration (model → marker frame) the comparison needs, if any.
    pub registration: Option<&'a Rigid>,
    /// Training and test rows (indices into the selected marker rows).
    pub rows: (&'a [usize], &'a [usize]),
}

/// A curvature table as the scene's inline `curvature_table` (mm, 1/mm).
fn table_toml(table: &cannula_core::CurvatureTable) -> toml::Table {
    let floats = |v: Vec<f64>| toml::Value::Array(v.into_iter().map(toml::Value::Float).collect());
    let column = |c: usize| floats(table.values().iter().map(|u| to_per_mm(u[c])).collect());
    let mut t = toml::Table::new();
    t.insert("s_mm".into(), floats(table.knots().iter().map(|&s| to_mm(s)).collect()));
    for (c, key) in ["x_per_mm", "y_per_mm", "z_per_mm"].into_iter().enumerate() {
        t.insert(key.into(), column(c));
    }
    let interpolation = match table.interpolation() {
        cannula_core::Interpolation::Linear => "linear",
        cannula_core::Interpolation::Cubic => "cubic",
    };
    t.insert("interpolation".into(), toml::Value::String(interpolation.into()));
    t
}

/// The scene text with calibrated tubes, input model, registration and row split written in (for
/// `cannula fit`): `solve` on it reproduces the fit's errors. Each tube gets explicit
/// `bending_stiffness_nm2` / `torsional_stiffness_nm2`, its (possibly fitted) curvature and
/// lengths, and loses `youngs_modulus_gpa`,
/// `poisson_ratio` and `shear_modulus_gpa` (they would contradict the fitted stiffnesses).
/// Comments of the original are not kept; `header` is prepended as comment lines.
pub fn calibrated_toml(original: &str, c: &Calibrated, header: &str) -> Result<String, SceneError> {
    let (robot, input, markers_file) = (c.robot, c.input, c.markers_file);
    let mut doc: toml::Table =
        original.parse().map_err(|e: toml::de::Error| SceneError::Format { reason: e.to_string() })?;
    let tubes = doc
        .get_mut("tubes")
        .and_then(|t| t.as_array_mut())
        .ok_or_else(|| SceneError::field("tubes", None, "missing"))?;
    for (t, tube) in tubes.iter_mut().zip(robot.tubes()) {
        let t = t.as_table_mut().ok_or_else(|| SceneError::field("tubes", None, "not a table"))?;
        match &tube.curve {
            cannula_core::Curve::Arc => {
                t.insert("curvature_per_mm".into(), toml::Value::Float(to_per_mm(tube.precurvature)));
            }
            // The (possibly fitted) table, inline: the calibrated scene stands alone.
            cannula_core::Curve::Table(table) => {
                t.insert("curvature_table".into(), toml::Value::Table(table_toml(table)));
            }
        }
        t.insert("straight_length_mm".into(), toml::Value::Float(to_mm(tube.straight_length)));
        t.insert("curved_length_mm".into(), toml::Value::Float(to_mm(tube.curved_length)));
        if tube.onset_width > 0.0 {
            t.insert("onset_width_mm".into(), toml::Value::Float(to_mm(tube.onset_width)));
        }
        t.insert("bending_stiffness_nm2".into(), toml::Value::Float(tube.bending_stiffness));
        t.insert("torsional_stiffness_nm2".into(), toml::Value::Float(tube.torsional_stiffness));
        for key in ["youngs_modulus_gpa", "poisson_ratio", "shear_modulus_gpa"] {
            t.remove(key);
        }
    }
    if let Some(m) = doc.get_mut("markers").and_then(|m| m.as_table_mut()) {
        let arr =
            |v: &[f64], u: Unit| toml::Value::Array(v.iter().map(|&x| toml::Value::Float(u.from_si(x))).collect());
        m.insert("alpha_offset_deg".into(), arr(&input.alpha_offset, Unit::Deg));
        m.insert("alpha_lag_deg".into(), arr(&input.alpha_lag, Unit::Deg));
        m.insert("beta_lag_mm".into(), arr(&input.beta_lag, Unit::Mm));
        m.insert("alpha_play_deg".into(), arr(&input.alpha_play, Unit::Deg));
        m.insert("beta_play_mm".into(), arr(&input.beta_play, Unit::Mm));
        m.insert("alpha_drag_deg".into(), arr(&input.alpha_drag, Unit::Deg));
        m.insert("beta_drag_mm".into(), arr(&input.beta_drag, Unit::Mm));
        m.insert("latency_s".into(), toml::Value::Float(input.latency));
        if let Some(f) = markers_file {
            m.insert("file".into(), toml::Value::String(f.to_string()));
        }
        let (train, test) = c.rows;
        m.insert("train_rows".into(), toml::Value::String(RowSelection::text_of(train)));
        m.insert("test_rows".into(), toml::Value::String(RowSelection::text_of(test)));
        m.insert("registration_rows".into(), toml::Value::String(RowSelection::text_of(train)));
        match c.registration {
            Some(reg) => {
                let v =
                    |x: nalgebra::Vector3<f64>| toml::Value::Array(x.iter().map(|&a| toml::Value::Float(a)).collect());
                let mut r = toml::Table::new();
                r.insert("rotation_vector_deg".into(), v(reg.rotation_vector_deg()));
                r.insert("translation_mm".into(), v(reg.translation.map(crate::units::to_mm)));
                m.insert("registration".into(), toml::Value::Table(r));
            }
            None => {
                m.remove("registration");
            }
        }
    }
    if let Some(name) = doc.get_mut("name") {
        *name = toml::Value::String(format!("{}-calibrated", name.as_str().unwrap_or("scene")));
    }
    let body = toml::to_string(&doc).map_err(|e| SceneError::Format { reason: e.to_string() })?;
    let head: String = header.lines().map(|l| format!("# {l}\n")).collect();
    Ok(head + &body)
}
