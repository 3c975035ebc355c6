//! Warm starts for the shooting solver: the torsionally rigid guess and the first-order
//! predictor from a neighbouring solution, in α and β.

use crate::equilibrium::Equilibrium;
use crate::robot::{Configuration, Robot};
use nalgebra::{DMatrix, DVector};

/// Tip-angle guess from the torsionally rigid limit: ψ_tip = α plus each tube's built-in twist
/// ∫ u*_z in front of the plate (0 for planar tubes).
pub fn rigid_guess(robot: &Robot, cfg: &Configuration) -> Vec<f64> {
    let profiles = robot.profiles();
    let tubes = robot.tubes().iter().zip(&profiles).zip(cfg.alpha.iter().zip(&cfg.beta));
    tubes.map(|((t, p), (a, b))| p.as_ref().map_or(*a, |p| a + p.free_twist_in_front(*b, b + t.length()))).collect()
}

/// A solution's first-order dependence on the actuators: α(ψ_tip, β) near its tip angles.
#[derive(Debug, Clone, Copy)]
pub struct Linearisation<'a> {
    /// Tip angles \[rad\].
    pub tip_angles: &'a [f64],
    /// ∂α/∂ψ_tip, row-major (empty: unknown).
    pub dalpha_dtip: &'a [f64],
    /// ∂α/∂β at fixed tip angles, row-major [rad/m] (empty: unknown).
    pub dalpha_dbeta: &'a [f64],
}

impl<'a> Linearisation<'a> {
    /// The linearisation an equilibrium carries (numerical solver only; otherwise empty).
    pub fn of(eq: &'a Equilibrium) -> Linearisation<'a> {
        Linearisation { tip_angles: &eq.tip_angles, dalpha_dtip: &eq.dalpha_dtip, dalpha_dbeta: &eq.dalpha_dbeta }
    }

    /// Tip angles predicted at `new` from the solution at `old`: δψ_tip = (∂α/∂ψ_tip)⁻¹ (δα −
    /// ∂α/∂β δβ), no integration. Without a Jacobian the tip angles shift by δα; without a β
    /// Jacobian a change of β predicts no change.
    pub fn predict(&self, old: &Configuration, new: &Configuration) -> Vec<f64> {
        let n = self.tip_angles.len();
        let mut rhs = DVector::from_iterator(n, new.alpha.iter().zip(&old.alpha).map(|(a, b)| a - b));
        if self.dalpha_dbeta.len() == n * n {
            let db = DVector::from_iterator(n, new.beta.iter().zip(&old.beta).map(|(a, b)| a - b));
            rhs -= DMatrix::from_row_slice(n, n, self.dalpha_dbeta) * db;
        }
        let step = if self.dalpha_dtip.len() == n * n {
            DMatrix::from_row_slice(n, n, self.dalpha_dtip).lu().solve(&rhs)
        } else {
            None
        };
        let step = step.unwrap_or(rhs);
        self.tip_angles.iter().zip(step.iter()).map(|(t, d)| t + d).collect()
    }
}

/// Warm start at `new` from equilibrium `eq` at configuration `old` ([`Linearisation::predict`]).
pub fn predict_from(eq: &Equilibrium, old: &Configuration, new: &Configuration) -> Vec<f64> {
    Linearisation::of(eq).predict(old, new)
}
