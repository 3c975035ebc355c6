//! Tubes and the robot they form. SI units throughout: metres, pascals, newton-metres².

use crate::error::{Error, Result};
use nalgebra::Vector2;

/// One precurved superelastic tube: a straight part followed by a circular arc.
///
/// The precurvature vector in the tube's material frame is u* = κ (cos δ, sin δ, 0) with
/// κ = `precurvature` and δ = `precurvature_angle`. δ = 0 is the convention of the seed paper
/// and `model.md` (curvature about the material x axis, so at α = 0 the tube bends towards −y);
/// δ = π/2 is the Dupont-lab convention (u* = (0, κ, 0), bends towards +x).
#[derive(Debug, Clone, PartialEq)]
pub struct Tube {
    /// Name used in outputs.
    pub name: String,
    /// Outer diameter [m].
    pub outer_diameter: f64,
    /// Inner diameter [m] (0 for a wire).
    pub inner_diameter: f64,
    /// Straight length from the actuator to the start of the curve [m].
    pub straight_length: f64,
    /// Curved length at the distal end [m].
    pub curved_length: f64,
    /// Precurvature magnitude κ [1/m] (may be 0 for a straight tube).
    pub precurvature: f64,
    /// Direction δ of the precurvature in the material frame [rad].
    pub precurvature_angle: f64,
    /// Bending stiffness EI [N·m²].
    pub bending_stiffness: f64,
    /// Torsional stiffness GJ [N·m²].
    pub torsional_stiffness: f64,
}

/// Material and geometry from which stiffnesses are derived.
#[derive(Debug, Clone, Copy)]
pub struct Material {
    /// Young's modulus E [Pa].
    pub youngs_modulus: f64,
    /// Poisson's ratio ν (G = E / (2(1 + ν)) unless `shear_modulus` is given).
    pub poisson_ratio: f64,
    /// Optional shear modulus override [Pa].
    pub shear_modulus: Option<f64>,
}

impl Tube {
    /// Builds a tube whose stiffnesses follow from its annular cross section and material:
    /// I = π (OD⁴ − ID⁴)/64, J = 2I, EI = E·I, GJ = G·J.
    #[allow(clippy::too_many_arguments)]
    pub fn from_material(
        name: impl Into<String>,
        outer_diameter: f64,
        inner_diameter: f64,
        straight_length: f64,
        curved_length: f64,
        precurvature: f64,
        material: Material,
    ) -> Tube {
        let i = std::f64::consts::PI * (outer_diameter.powi(4) - inner_diameter.powi(4)) / 64.0;
        let g = material
            .shear_modulus
            .unwrap_or(material.youngs_modulus / (2.0 * (1.0 + material.poisson_ratio)));
        Tube {
            name: name.into(),
            outer_diameter,
            inner_diameter,
            straight_length,
            curved_length,
            precurvature,
            precurvature_angle: 0.0,
            bending_stiffness: material.youngs_modulus * i,
            torsional_stiffness: g * 2.0 * i,
        }
    }

    /// Total length [m].
    pub fn length(&self) -> f64 {
        self.straight_length + self.curved_length
    }

    /// Precurvature vector (u*_x, u*_y) in the material frame [1/m].
    pub fn precurvature_vector(&self) -> Vector2<f64> {
        let (s, c) = self.precurvature_angle.sin_cos();
        Vector2::new(self.precurvature * c, self.precurvature * s)
    }

    /// Validates this tube's own numbers; `idx` names it in errors.
    pub fn validate(&self, idx: usize) -> Result<()> {
        let f = |name: &str| format!("tubes[{idx}] ({}).{name}", self.name);
        let finite = [
            ("outer_diameter", self.outer_diameter),
            ("inner_diameter", self.inner_diameter),
            ("straight_length", self.straight_length),
            ("curved_length", self.curved_length),
            ("precurvature", self.precurvature),
            ("precurvature_angle", self.precurvature_angle),
            ("bending_stiffness", self.bending_stiffness),
            ("torsional_stiffness", self.torsional_stiffness),
        ];
        for (name, v) in finite {
            if !v.is_finite() {
                return Err(Error::invalid(f(name), format!("must be a finite number, got {v}")));
            }
        }
        if self.outer_diameter <= 0.0 {
            return Err(Error::invalid(f("outer_diameter"), "must be positive"));
        }
        if self.inner_diameter < 0.0 || self.inner_diameter >= self.outer_diameter {
            return Err(Error::invalid(
                f("inner_diameter"),
                format!(
                    "must satisfy 0 ≤ ID < OD (ID = {} m, OD = {} m)",
                    self.inner_diameter, self.outer_diameter
                ),
            ));
        }
        if self.straight_length < 0.0 {
            return Err(Error::invalid(f("straight_length"), "must not be negative"));
        }
        if self.curved_length < 0.0 {
            return Err(Error::invalid(f("curved_length"), "must not be negative"));
        }
        if self.length() <= 0.0 {
            return Err(Error::invalid(f("length"), "straight + curved length must be positive"));
        }
        if self.bending_stiffness <= 0.0 {
            return Err(Error::invalid(f("bending_stiffness"), "must be positive"));
        }
        if self.torsional_stiffness <= 0.0 {
            return Err(Error::invalid(f("torsional_stiffness"), "must be positive"));
        }
        Ok(())
    }
}

/// A validated set of nested tubes, outermost first.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    tubes: Vec<Tube>,
}

impl Robot {
    /// Validates each tube and the nesting (tube i+1 fits inside tube i: OD_{i+1} ≤ ID_i).
    pub fn new(tubes: Vec<Tube>) -> Result<Robot> {
        if tubes.is_empty() {
            return Err(Error::invalid("tubes", "at least one tube is needed"));
        }
        if tubes.len() > super::kinematics::MAX_TUBES {
            return Err(Error::invalid("tubes", format!("at most {} tubes are supported", super::kinematics::MAX_TUBES)));
        }
        for (i, t) in tubes.iter().enumerate() {
            t.validate(i)?;
        }
        for i in 1..tubes.len() {
            if tubes[i].outer_diameter > tubes[i - 1].inner_diameter {
                return Err(Error::invalid(
                    format!("tubes[{i}] ({}).outer_diameter", tubes[i].name),
                    format!(
                        "{} m does not fit inside tube {} ({}) with inner diameter {} m (tubes are listed outermost first)",
                        tubes[i].outer_diameter,
                        i - 1,
                        tubes[i - 1].name,
                        tubes[i - 1].inner_diameter
                    ),
                ));
            }
        }
        Ok(Robot { tubes })
    }

    /// The tubes, outermost first.
    pub fn tubes(&self) -> &[Tube] {
        &self.tubes
    }

    /// Number of tubes.
    pub fn len(&self) -> usize {
        self.tubes.len()
    }

    /// Always false: a robot has at least one tube.
    pub fn is_empty(&self) -> bool {
        false
    }
}
