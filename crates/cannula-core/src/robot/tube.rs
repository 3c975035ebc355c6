//! One precurved tube and the material it is made of. SI units: metres, pascals, N·m².

use super::precurvature::{Curve, Profile};
use super::stiffness::{self, StiffnessStep};
use crate::error::{Error, Field, Result, TubeQuantity};
use nalgebra::{Vector2, Vector3};

/// One precurved superelastic tube: a straight part followed by a curved part.
///
/// The curved part is by default a circular arc, u* = (κ cos δ, κ sin δ, τ) in the tube's
/// material frame, with κ = `precurvature`,
/// δ = `precurvature_angle` and τ = `precurvature_torsion` (0: a planar arc; ≠ 0: a helix).
/// δ = 0 is the convention of the seed paper and `model.md` (curvature about the material x
/// axis, so at α = 0 the tube bends towards −y); δ = π/2 is the Dupont-lab convention
/// (u* = (0, κ, 0), bends towards +x). `curve` may instead hold a table of u* along the curve,
/// and `onset_width` smooths both ends of the curve (see [`Profile`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Tube {
    /// Name used in outputs.
    pub name: String,
    /// Outer diameter \[m\].
    pub outer_diameter: f64,
    /// Inner diameter \[m\] (0 for a wire).
    pub inner_diameter: f64,
    /// Straight length from the actuator to the start of the curve \[m\].
    pub straight_length: f64,
    /// Curved length at the distal end \[m\].
    pub curved_length: f64,
    /// Precurvature magnitude κ [1/m] (may be 0 for a straight tube).
    pub precurvature: f64,
    /// Direction δ of the precurvature in the material frame \[rad\].
    pub precurvature_angle: f64,
    /// Torsional precurvature u*_z of an arc [1/m] (rad/m of built-in twist; 0 for a planar arc).
    pub precurvature_torsion: f64,
    /// The curved part: an arc (default) or a table of u* along it.
    pub curve: Curve,
    /// Width of the smoothed ends of the curve \[m\] (0: off, the curvature switches on and off
    /// sharply).
    pub onset_width: f64,
    /// Bending stiffness EI [N·m²].
    pub bending_stiffness: f64,
    /// Torsional stiffness GJ [N·m²].
    pub torsional_stiffness: f64,
    /// Where EI and GJ change along the tube (ascending `from`; empty: uniform). Before the first
    /// step the tube has `bending_stiffness` and `torsional_stiffness`.
    pub stiffness_steps: Vec<StiffnessStep>,
}

/// Material and geometry from which stiffnesses are derived.
#[derive(Debug, Clone, Copy)]
pub struct Material {
    /// Young's modulus E \[Pa\].
    pub youngs_modulus: f64,
    /// Poisson's ratio ν (G = E / (2(1 + ν)) unless `shear_modulus` is given).
    pub poisson_ratio: f64,
    /// Optional shear modulus override \[Pa\].
    pub shear_modulus: Option<f64>,
}

/// What a tube is made into, before its stiffnesses: cross section, lengths and precurvature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Outer diameter \[m\].
    pub outer_diameter: f64,
    /// Inner diameter \[m\] (0 for a wire).
    pub inner_diameter: f64,
    /// Straight length from the actuator to the start of the curve \[m\].
    pub straight_length: f64,
    /// Curved length at the distal end \[m\].
    pub curved_length: f64,
    /// Precurvature κ of the curved part [1/m] (0 for a straight tube).
    pub precurvature: f64,
}

impl Tube {
    /// A tube of `geometry` whose stiffnesses follow from its annular cross section and
    /// `material`: I = π (OD⁴ − ID⁴)/64, J = 2I, EI = E·I, GJ = G·J. The precurvature lies along
    /// the material x axis (δ = 0, the seed paper's convention); set `precurvature_angle` for
    /// another.
    ///
    /// ```
    /// use cannula_core::{Geometry, Material, Tube};
    ///
    /// let nitinol = Material { youngs_modulus: 60e9, poisson_ratio: 0.3, shear_modulus: None }; // \[Pa\]
    /// let geometry = Geometry {
    ///     outer_diameter: 1.6e-3, // \[m\]
    ///     inner_diameter: 1.2e-3, // \[m\]
    ///     straight_length: 0.020, // \[m\]
    ///     curved_length: 0.125,   // \[m\]
    ///     precurvature: 5.0,      // [1/m]: a 200 mm radius
    /// };
    /// let outer = Tube::new("outer", geometry, nitinol);
    /// assert!((outer.length() - 0.145).abs() < 1e-15);
    /// // EI = E π (OD⁴ − ID⁴)/64 [N·m²]; EI/GJ = 1 + ν.
    /// assert!((outer.bending_stiffness - 60e9 * std::f64::consts::PI * (1.6e-3f64.powi(4) - 1.2e-3f64.powi(4)) / 64.0).abs() < 1e-12);
    /// assert!((outer.bending_stiffness / outer.torsional_stiffness - 1.3).abs() < 1e-12);
    /// ```
    pub fn new(name: impl Into<String>, geometry: Geometry, material: Material) -> Tube {
        let Geometry { outer_diameter, inner_diameter, straight_length, curved_length, precurvature } = geometry;
        let i = std::f64::consts::PI * (outer_diameter.powi(4) - inner_diameter.powi(4)) / 64.0;
        let g = material.shear_modulus.unwrap_or(material.youngs_modulus / (2.0 * (1.0 + material.poisson_ratio)));
        Tube {
            name: name.into(),
            outer_diameter,
            inner_diameter,
            straight_length,
            curved_length,
            precurvature,
            precurvature_angle: 0.0,
            precurvature_torsion: 0.0,
            curve: Curve::Arc,
            onset_width: 0.0,
            bending_stiffness: material.youngs_modulus * i,
            torsional_stiffness: g * 2.0 * i,
            stiffness_steps: Vec::new(),
        }
    }

    /// Total length \[m\].
    pub fn length(&self) -> f64 {
        self.straight_length + self.curved_length
    }

    /// Precurvature vector (u*_x, u*_y) in the material frame [1/m].
    pub fn precurvature_vector(&self) -> Vector2<f64> {
        let (s, c) = self.precurvature_angle.sin_cos();
        Vector2::new(self.precurvature * c, self.precurvature * s)
    }

    /// The tube's precurvature along its length, as the integrators evaluate it.
    pub fn profile(&self) -> Profile {
        let k = self.precurvature_vector();
        let table = match &self.curve {
            Curve::Arc => None,
            Curve::Table(t) => Some(t.clone()),
        };
        let twisted = match &table {
            None => self.precurvature_torsion != 0.0,
            Some(t) => t.values().iter().any(|v| v.z != 0.0),
        };
        Profile {
            start: self.straight_length,
            end: self.length(),
            arc: Vector3::new(k.x, k.y, self.precurvature_torsion),
            table,
            width: self.onset_width,
            twisted,
        }
    }

    /// Precurvature u* = (u*_x, u*_y, u*_z) in the material frame at arc length σ from the
    /// tube's proximal end [1/m]: 0 on the straight part.
    pub fn precurvature_at(&self, sigma: f64) -> Vector3<f64> {
        self.profile().at(sigma).0
    }

    /// A planar circular arc with sharp ends and uniform stiffness: the tube the two-tube closed
    /// form, the snap-free design test and the paper's models assume.
    pub fn is_plain_arc(&self) -> bool {
        self.curve == Curve::Arc
            && self.precurvature_torsion == 0.0
            && self.onset_width == 0.0
            && self.stiffness_steps.is_empty()
    }

    /// (EI, GJ) at arc length σ from the proximal end [N·m²].
    pub fn stiffness_at(&self, sigma: f64) -> (f64, f64) {
        stiffness::at((self.bending_stiffness, self.torsional_stiffness), &self.stiffness_steps, sigma)
    }

    /// The plate lever λ(t) at arc length t ∈ [β, 0] behind the plate (actuator at β \[m\]):
    /// the transmission's angle there is ψ(0) + λ(t) q(0), λ(t) = −GJ(plate) ∫ dσ/GJ from t to
    /// the plate (= max(t, β) for a uniform tube); λ(β) gives the actuator angle α.
    pub fn plate_lever(&self, beta: f64, t: f64) -> f64 {
        let t = t.max(beta);
        if self.stiffness_steps.is_empty() {
            return t;
        }
        let plate = -beta;
        -self.stiffness_at(plate).1 * self.torsional_compliance(t - beta, plate)
    }

    /// ∫ dσ/GJ(σ) from σ0 to σ1 along the tube [1/(N·m)].
    pub fn torsional_compliance(&self, sigma0: f64, sigma1: f64) -> f64 {
        stiffness::torsional_compliance(
            (self.bending_stiffness, self.torsional_stiffness),
            &self.stiffness_steps,
            (sigma0, sigma1),
        )
    }

    /// Energy stored in the transmission behind the plate for the torsional strain `q0` just in
    /// front of it \[J\] (actuator at β \[m\]): ½ T² ∫ dσ/GJ with T = GJ(plate) q0.
    pub fn transmission_energy(&self, beta: f64, q0: f64) -> f64 {
        if self.stiffness_steps.is_empty() {
            return 0.5 * self.torsional_stiffness * q0 * q0 * (-beta);
        }
        let torque = self.stiffness_at(-beta).1 * q0;
        0.5 * torque * torque * self.torsional_compliance(0.0, -beta)
    }

    /// The largest EI/GJ along the tube.
    pub fn max_stiffness_ratio(&self) -> f64 {
        self.stiffness_steps
            .iter()
            .map(|s| s.bending / s.torsional)
            .fold(self.bending_stiffness / self.torsional_stiffness, f64::max)
    }

    /// The largest bending precurvature |(u*_x, u*_y)| along the tube [1/m].
    pub fn max_precurvature(&self) -> f64 {
        match &self.curve {
            Curve::Arc => self.precurvature.abs(),
            Curve::Table(t) => t.values().iter().map(|v| v.xy().norm()).fold(0.0, f64::max),
        }
    }

    /// Validates this tube's own numbers; `index` names it in errors.
    pub fn validate(&self, index: usize) -> Result<()> {
        let field = |quantity| Field::Tube { index, name: self.name.clone(), quantity };
        let check = |quantity, v: f64, ok: bool, reason: &str| -> Result<()> {
            if ok {
                Ok(())
            } else {
                Err(Error::invalid(field(quantity), v, reason))
            }
        };
        use TubeQuantity::*;
        for (q, v) in [
            (OuterDiameter, self.outer_diameter),
            (InnerDiameter, self.inner_diameter),
            (StraightLength, self.straight_length),
            (CurvedLength, self.curved_length),
            (Precurvature, self.precurvature),
            (PrecurvatureAngle, self.precurvature_angle),
            (PrecurvatureTorsion, self.precurvature_torsion),
            (OnsetWidth, self.onset_width),
            (BendingStiffness, self.bending_stiffness),
            (TorsionalStiffness, self.torsional_stiffness),
        ] {
            check(q, v, v.is_finite(), "must be a finite number")?;
        }
        check(OuterDiameter, self.outer_diameter, self.outer_diameter > 0.0, "must be positive")?;
        check(
            InnerDiameter,
            self.inner_diameter,
            self.inner_diameter >= 0.0 && self.inner_diameter < self.outer_diameter,
            "must be at least 0 and less than the outer diameter",
        )?;
        check(StraightLength, self.straight_length, self.straight_length >= 0.0, "must not be negative")?;
        check(CurvedLength, self.curved_length, self.curved_length >= 0.0, "must not be negative")?;
        check(Length, self.length(), self.length() > 0.0, "straight + curved length must be positive")?;
        check(OnsetWidth, self.onset_width, self.onset_width >= 0.0, "must not be negative")?;
        check(
            OnsetWidth,
            self.onset_width,
            2.0 * self.onset_width <= self.curved_length,
            "is wider than half the curve: the rising and falling ends would overlap",
        )?;
        if let Curve::Table(t) = &self.curve {
            let last = *t.knots().last().unwrap_or(&0.0);
            check(
                CurvatureTable,
                last,
                last <= self.curved_length * (1.0 + 1e-12),
                "is a knot beyond the tube's curved part",
            )?;
        }
        check(BendingStiffness, self.bending_stiffness, self.bending_stiffness > 0.0, "must be positive")?;
        let mut from = 0.0;
        for (k, s) in self.stiffness_steps.iter().enumerate() {
            let quantity = StiffnessStepFrom(k);
            check(
                quantity,
                s.from,
                s.from.is_finite() && s.from > from && s.from < self.length(),
                "must lie inside the tube, after the step before it",
            )?;
            check(
                StiffnessStepBending(k),
                s.bending,
                s.bending.is_finite() && s.bending > 0.0,
                "must be a positive number",
            )?;
            check(
                StiffnessStepTorsional(k),
                s.torsional,
                s.torsional.is_finite() && s.torsional > 0.0,
                "must be a positive number",
            )?;
            from = s.from;
        }
        check(TorsionalStiffness, self.torsional_stiffness, self.torsional_stiffness > 0.0, "must be positive")?;
        Ok(())
    }
}
