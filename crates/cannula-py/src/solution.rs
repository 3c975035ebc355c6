//! `cannula.Equilibrium`: one equilibrium of one model as numpy arrays (SI units).

use crate::arrays::{array, matrices3, matrix, rows3};
use cannula_core::models::loaded::LoadedEquilibrium;
use cannula_core::{Equilibrium, Shape};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// One equilibrium of one model. Arrays in SI units: positions [m] in the plate frame (origin at
/// the constraint plate, z along the insertion), angles [rad], energy [J].
///
/// ``shape`` is a dict of arrays over K nodes: ``s`` (K,) [m], ``position`` (K, 3) [m],
/// ``frame`` (K, 3, 3) (the Bishop frame, columns x, y, tangent), ``phi`` (K,) [rad] (the
/// curvature direction φ(s)), ``psi`` (n, K) [rad] (each tube's twist ψ_i; beyond its tip a tube
/// keeps its tip value), ``dpsi`` (n, K) [rad/m], ``curvature`` (K, 2) [1/m], ``tube_tips`` (n,)
/// [m].
///
/// Under loads (bending + torsion only), ``jacobian_alpha`` (6, n) [m/rad, rad/rad] and
/// ``jacobian_beta`` (6, n) [m/m, rad/m] are ∂(tip position, tip rotation)/∂(α, β),
/// ``compliance`` (6, 6) is ∂(tip pose)/∂(F, M) [m/N, m/(N·m), rad/N, rad/(N·m)], and
/// ``base_force`` [N] / ``base_moment`` [N·m] are what the plate exerts; all None without loads.
#[pyclass(module = "cannula", name = "Equilibrium", frozen, get_all)]
pub struct PyEquilibrium {
    /// Model name: ``bending_only``, ``transmission_torsion`` or ``bending_torsion``.
    pub model: &'static str,
    /// How it was solved: ``explicit``, ``minimization``, ``shooting``, ``closed_form``,
    /// ``loaded_shooting``.
    pub method: String,
    /// Whether the robot is taken to be in it (the stable one nearest the branch followed, else
    /// of lowest energy).
    pub selected: bool,
    /// Local energy minimum (Jacobi conjugate-point test).
    pub stable: bool,
    /// The model's stability measure at the plate (positive: stable).
    pub stability_measure: f64,
    /// Smallest stability measure along the backbone.
    pub min_stability_measure: f64,
    /// Stored elastic energy [J] (under loads: minus the work of the loads).
    pub energy: f64,
    /// The residual fell below the tolerance.
    pub converged: bool,
    /// The final residual (rad for shooting).
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// ψ_i at each tube's own tip, (n,) [rad].
    pub tip_angles: Py<PyAny>,
    /// Tip position, (3,) [m].
    pub tip_position: Py<PyAny>,
    /// Bishop frame at the tip, (3, 3) (columns x, y, tangent).
    pub tip_frame: Py<PyAny>,
    /// The backbone (see the class doc), or None when not asked for.
    pub shape: Option<Py<PyAny>>,
    /// ∂(tip pose)/∂α under loads, (6, n); None without loads.
    pub jacobian_alpha: Option<Py<PyAny>>,
    /// ∂(tip pose)/∂β under loads, (6, n); None without loads.
    pub jacobian_beta: Option<Py<PyAny>>,
    /// ∂(tip pose)/∂(F, M) under loads, (6, 6); None without loads.
    pub compliance: Option<Py<PyAny>>,
    /// Force of the plate on the robot, (3,) [N]; None without loads.
    pub base_force: Option<Py<PyAny>>,
    /// Moment of the plate on the robot about its origin, (3,) [N·m]; None without loads.
    pub base_moment: Option<Py<PyAny>>,
}

#[pymethods]
impl PyEquilibrium {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let tip: Vec<f64> = self.tip_position.bind(py).extract()?;
        Ok(format!(
            "Equilibrium({}, tip [{:.3}, {:.3}, {:.3}] mm, energy {:.4e} J, {}, {})",
            self.model,
            tip[0] * 1e3,
            tip[1] * 1e3,
            tip[2] * 1e3,
            self.energy,
            if self.stable { "stable" } else { "unstable" },
            if self.converged { "converged" } else { "NOT converged" }
        ))
    }
}

/// The shape's arrays as a dict (see [`PyEquilibrium`]).
pub fn shape_dict<'py>(py: Python<'py>, s: &Shape) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let k = s.s.len();
    let n = s.psi.len();
    d.set_item("s", array(py, s.s.clone(), &[k])?)?;
    d.set_item("position", rows3(py, s.position.iter().map(|p| [p.x, p.y, p.z]))?)?;
    d.set_item("frame", matrices3(py, s.frame.iter().copied())?)?;
    d.set_item("phi", array(py, s.phi(), &[k])?)?;
    d.set_item("psi", array(py, s.psi.concat(), &[n, k])?)?;
    d.set_item("dpsi", array(py, s.dpsi.concat(), &[n, k])?)?;
    let curvature: Vec<f64> = s.curvature.iter().flat_map(|u| [u.x, u.y]).collect();
    d.set_item("curvature", array(py, curvature, &[k, 2])?)?;
    d.set_item("tube_tips", array(py, s.tube_tips.clone(), &[n])?)?;
    Ok(d)
}

/// The Python equilibrium of `e` (and of its loaded solution, if any).
pub fn equilibrium(
    py: Python<'_>,
    e: &Equilibrium,
    loaded: Option<&LoadedEquilibrium>,
    selected: bool,
    with_shape: bool,
) -> PyResult<PyEquilibrium> {
    let tip = e.shape.tip_position();
    let frame = e.shape.tip_frame();
    let v3 = |v: nalgebra::Vector3<f64>| -> PyResult<Py<PyAny>> { Ok(array(py, vec![v.x, v.y, v.z], &[3])?.unbind()) };
    let sens = loaded.map(|l| &l.sensitivity);
    Ok(PyEquilibrium {
        model: e.model.name(),
        method: format!("{:?}", e.method).chars().fold(String::new(), |mut s, c| {
            if c.is_uppercase() && !s.is_empty() {
                s.push('_');
            }
            s.push(c.to_ascii_lowercase());
            s
        }),
        selected,
        stable: e.stability.stable,
        stability_measure: e.stability.measure,
        min_stability_measure: e.stability.min_measure,
        energy: e.energy,
        converged: e.convergence.converged,
        residual: e.convergence.residual,
        iterations: e.convergence.iterations,
        tip_angles: array(py, e.tip_angles.clone(), &[e.tip_angles.len()])?.unbind(),
        tip_position: v3(tip)?,
        tip_frame: matrices3(py, std::iter::once(frame))?.call_method1("reshape", ((3, 3),))?.unbind(),
        shape: if with_shape { Some(shape_dict(py, &e.shape)?.into_any().unbind()) } else { None },
        jacobian_alpha: sens.map(|s| matrix(py, &s.alpha).map(Bound::unbind)).transpose()?,
        jacobian_beta: sens.map(|s| matrix(py, &s.beta).map(Bound::unbind)).transpose()?,
        compliance: sens
            .and_then(|s| s.compliance)
            .map(|c| matrix(py, &nalgebra::DMatrix::from_fn(6, 6, |i, j| c[(i, j)])).map(Bound::unbind))
            .transpose()?,
        base_force: loaded.map(|l| v3(l.base_force)).transpose()?,
        base_moment: loaded.map(|l| v3(l.base_moment)).transpose()?,
    })
}
