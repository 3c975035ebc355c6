//! What every model returns: one or more equilibria with shape, energy, stability and the
//! solver's own account of convergence.

use crate::models::{Method, ModelKind};
use crate::shape::Shape;

/// Convergence report of the solver that produced an equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Convergence {
    /// The residual fell below the tolerance.
    pub converged: bool,
    /// Final residual (max |α(ψ_tip) − α| \[rad\] for shooting, |θ'(L)| [rad/m] for the closed form,
    /// gradient norm [J/rad] for the transmission model, 0 for explicit).
    pub residual: f64,
    /// Newton (or root-finder) iterations.
    pub iterations: usize,
}

/// Stability of an equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Stability {
    /// Local energy minimum.
    pub stable: bool,
    /// The model's stability measure: det ∂α/∂ψ_tip (shooting), ∂Δα/∂θ_L (closed form),
    /// the smallest Hessian eigenvalue (transmission model), 1 for bending-only.
    pub measure: f64,
    /// Smallest value of the measure along the backbone (Jacobi conjugate-point test; equal to
    /// `measure` where not applicable).
    pub min_measure: f64,
}

/// One equilibrium of one model.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The model.
    pub model: ModelKind,
    /// How it was computed.
    pub method: Method,
    /// Backbone and twists.
    pub shape: Shape,
    /// Stored elastic energy \[J\], transmissions included.
    pub energy: f64,
    /// ψ_i at each tube's own tip \[rad\].
    pub tip_angles: Vec<f64>,
    /// ψ_i'(0) at the plate [rad/m].
    pub base_twist_rate: Vec<f64>,
    /// Stability.
    pub stability: Stability,
    /// Convergence.
    pub convergence: Convergence,
    /// ∂α/∂ψ_tip row-major (numerical solver only; empty otherwise), for warm starts.
    pub dalpha_dtip: Vec<f64>,
    /// ∂α/∂β at fixed tip angles, row-major [rad/m] (numerical solver only; empty otherwise),
    /// for warm starts when the actuators translate.
    pub dalpha_dbeta: Vec<f64>,
}

impl Equilibrium {
    /// θ(0) = ψ_2(0) − ψ_1(0) at the plate for two-tube robots \[rad\].
    pub fn theta0(&self) -> Option<f64> {
        (self.shape.psi.len() == 2).then(|| self.shape.psi[1][0] - self.shape.psi[0][0])
    }
}
