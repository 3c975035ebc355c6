//! `cannula.Tube`: one precurved tube from keyword arguments in SI units.

use cannula_core::{Geometry, Material, Tube};
use pyo3::prelude::*;

/// One precurved superelastic tube: a straight part, then a circular arc at its distal end.
///
/// Keyword arguments, SI units: ``outer_diameter``, ``inner_diameter`` [m];
/// ``straight_length``, ``curved_length`` [m]; ``precurvature`` κ [1/m]; ``youngs_modulus`` E
/// [Pa]; ``poisson_ratio`` ν (G = E / (2(1 + ν))) or ``shear_modulus`` G [Pa];
/// ``precurvature_angle`` δ [rad] (0: the seed paper's convention, u* = (κ, 0, 0), the tube bends
/// towards −y at α = 0); ``precurvature_torsion`` u*_z [1/m] (a helix); ``onset_width`` [m]
/// (the smoothed ends of the curve, 0: off). EI = E π (OD⁴ − ID⁴)/64, GJ = 2 G I.
#[pyclass(module = "cannula", name = "Tube", frozen)]
#[derive(Clone)]
pub struct PyTube {
    pub tube: Tube,
}

#[pymethods]
impl PyTube {
    #[new]
    #[pyo3(signature = (name, *, outer_diameter, inner_diameter, straight_length, curved_length, precurvature,
        youngs_modulus, poisson_ratio = 0.3, shear_modulus = None, precurvature_angle = 0.0,
        precurvature_torsion = 0.0, onset_width = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        name: String,
        outer_diameter: f64,
        inner_diameter: f64,
        straight_length: f64,
        curved_length: f64,
        precurvature: f64,
        youngs_modulus: f64,
        poisson_ratio: f64,
        shear_modulus: Option<f64>,
        precurvature_angle: f64,
        precurvature_torsion: f64,
        onset_width: f64,
    ) -> PyResult<PyTube> {
        for (arg, v, unit) in
            [("youngs_modulus", youngs_modulus, "Pa"), ("shear_modulus", shear_modulus.unwrap_or(1.0), "Pa")]
        {
            if !(v.is_finite() && v > 0.0) {
                return Err(crate::errors::value(arg, v, &format!("must be a positive number [{unit}]")));
            }
        }
        if !(poisson_ratio.is_finite() && poisson_ratio > -1.0 && poisson_ratio < 0.5) {
            return Err(crate::errors::value("poisson_ratio", poisson_ratio, "must lie in (-1, 0.5)"));
        }
        let geometry = Geometry { outer_diameter, inner_diameter, straight_length, curved_length, precurvature };
        let mut tube = Tube::new(name, geometry, Material { youngs_modulus, poisson_ratio, shear_modulus });
        tube.precurvature_angle = precurvature_angle;
        tube.precurvature_torsion = precurvature_torsion;
        tube.onset_width = onset_width;
        tube.validate(0).map_err(crate::errors::from_core)?;
        Ok(PyTube { tube })
    }

    /// Name used in outputs.
    #[getter]
    fn name(&self) -> &str {
        &self.tube.name
    }

    /// Outer diameter [m].
    #[getter]
    fn outer_diameter(&self) -> f64 {
        self.tube.outer_diameter
    }

    /// Inner diameter [m].
    #[getter]
    fn inner_diameter(&self) -> f64 {
        self.tube.inner_diameter
    }

    /// Straight length from the actuator to the start of the curve [m].
    #[getter]
    fn straight_length(&self) -> f64 {
        self.tube.straight_length
    }

    /// Curved length at the distal end [m].
    #[getter]
    fn curved_length(&self) -> f64 {
        self.tube.curved_length
    }

    /// Precurvature κ of the arc [1/m].
    #[getter]
    fn precurvature(&self) -> f64 {
        self.tube.precurvature
    }

    /// Total length [m].
    #[getter]
    fn length(&self) -> f64 {
        self.tube.length()
    }

    /// Bending stiffness EI [N·m²] (before any stiffness step).
    #[getter]
    fn bending_stiffness(&self) -> f64 {
        self.tube.bending_stiffness
    }

    /// Torsional stiffness GJ [N·m²] (before any stiffness step).
    #[getter]
    fn torsional_stiffness(&self) -> f64 {
        self.tube.torsional_stiffness
    }

    fn __repr__(&self) -> String {
        let t = &self.tube;
        format!(
            "Tube({:?}, OD {:.3} mm, ID {:.3} mm, straight {:.1} mm, curved {:.1} mm, κ {:.4} 1/m)",
            t.name,
            t.outer_diameter * 1e3,
            t.inner_diameter * 1e3,
            t.straight_length * 1e3,
            t.curved_length * 1e3,
            t.precurvature
        )
    }
}
