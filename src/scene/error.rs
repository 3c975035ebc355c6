//! Errors of the scene format: they name the key as written in the file, its value in the
//! file's unit, and the reason.

use crate::units::{show, Unit};
use cannula_core::{Field, TubeQuantity};
use thiserror::Error;

/// A scene that cannot be used.
#[derive(Debug, Error, PartialEq)]
pub enum SceneError {
    /// Not valid TOML, or keys and types that do not match the format.
    #[error("{reason}")]
    Format {
        /// The TOML parser's message (with line and column).
        reason: String,
    },
    /// A value out of range.
    #[error("{key}{}: {reason}", value.as_ref().map(|v| format!(" = {v}")).unwrap_or_default())]
    Field {
        /// The key as written in the file, e.g. `tubes[1] (inner).outer_diameter_mm`.
        key: String,
        /// The value as written, in the key's unit (when it is one number).
        value: Option<String>,
        /// Why it is rejected.
        reason: String,
    },
}

impl SceneError {
    /// A rejected key with its value (already in the key's unit).
    pub fn field(key: impl Into<String>, value: Option<String>, reason: impl Into<String>) -> SceneError {
        SceneError::Field { key: key.into(), value, reason: reason.into() }
    }

    /// A core validation error named by the scene key that set the field, its value shown in
    /// that key's unit. `prefix` names the configuration (e.g. `actuation.configurations[2]`).
    pub fn from_core(e: cannula_core::Error, prefix: &str) -> SceneError {
        match e {
            cannula_core::Error::Invalid { field, value, reason } => {
                let (key, unit) = scene_key(&field, prefix);
                let value = value.is_finite().then(|| show(value, unit));
                SceneError::Field { key, value, reason }
            }
            other => SceneError::Format { reason: other.to_string() },
        }
    }
}

/// The scene key (and its unit) that sets a core field.
fn scene_key(field: &Field, prefix: &str) -> (String, Unit) {
    use cannula_core::LoadQuantity;
    use TubeQuantity::*;
    match field {
        Field::Tubes => ("tubes".into(), Unit::One),
        Field::Tube { index, name, quantity } => {
            let (key, unit) = match quantity {
                OuterDiameter => ("outer_diameter_mm", Unit::Mm),
                InnerDiameter => ("inner_diameter_mm", Unit::Mm),
                StraightLength => ("straight_length_mm", Unit::Mm),
                CurvedLength => ("curved_length_mm", Unit::Mm),
                Length => ("straight_length_mm + curved_length_mm", Unit::Mm),
                Precurvature => ("curvature_per_mm", Unit::PerMm),
                PrecurvatureAngle => ("precurvature_angle_deg", Unit::Deg),
                PrecurvatureTorsion => ("torsion_per_mm", Unit::PerMm),
                OnsetWidth => ("onset_width_mm", Unit::Mm),
                CurvatureTable => ("curvature_table.s_mm", Unit::Mm),
                StiffnessStepFrom(k) => {
                    return (format!("tubes[{index}] ({name}).stiffness_steps[{k}].from_mm"), Unit::Mm)
                }
                StiffnessStepBending(k) => {
                    return (format!("tubes[{index}] ({name}).stiffness_steps[{k}].bending_stiffness_nm2"), Unit::Nm2)
                }
                StiffnessStepTorsional(k) => {
                    return (format!("tubes[{index}] ({name}).stiffness_steps[{k}].torsional_stiffness_nm2"), Unit::Nm2)
                }
                // Derived from youngs_modulus_gpa or given directly.
                BendingStiffness => ("bending_stiffness_nm2 (or youngs_modulus_gpa)", Unit::Nm2),
                TorsionalStiffness => ("torsional_stiffness_nm2 (or youngs_modulus_gpa, poisson_ratio)", Unit::Nm2),
            };
            (format!("tubes[{index}] ({name}).{key}"), unit)
        }
        Field::Alpha(None) => (format!("{prefix}.alpha_deg"), Unit::Deg),
        Field::Alpha(Some(i)) => (format!("{prefix}.alpha_deg[{i}]"), Unit::Deg),
        Field::Beta(None) => (format!("{prefix}.beta_mm"), Unit::Mm),
        Field::Beta(Some(i)) => (format!("{prefix}.beta_mm[{i}]"), Unit::Mm),
        Field::Setting(s) => (s.to_string(), Unit::One),
        Field::Load { load, axis } => {
            let c = ["x", "y", "z"].get(*axis).copied().unwrap_or("?");
            match load {
                LoadQuantity::TipForce => (format!("loads.tip_force_n ({c})"), Unit::N),
                LoadQuantity::TipMoment => (format!("loads.tip_moment_nm ({c})"), Unit::Nm),
                LoadQuantity::Distributed(i) => {
                    (format!("loads.gravity_m_per_s2 / density_kg_per_m3 (weight of tube {i}, {c})"), Unit::One)
                }
            }
        }
    }
}
