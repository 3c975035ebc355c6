//! Warm starts for the shooting solver: the torsionally rigid guess and the first-order
//! predictor from a neighbouring equilibrium.

use crate::equilibrium::Equilibrium;
use crate::robot::Configuration;
use nalgebra::{DMatrix, DVector};

/// Tip-angle guess from the torsionally rigid limit (ψ_tip = α).
pub fn rigid_guess(cfg: &Configuration) -> Vec<f64> {
    cfg.alpha.clone()
}

/// Warm start from equilibrium `eq` at actuator angles `old_alpha`, using its stored Jacobian
/// (δψ_tip = J⁻¹ δα, no integration); shifts by δα if it has none. A change of β alone
/// predicts no change.
pub fn predict_from(eq: &Equilibrium, old_alpha: &[f64], new: &Configuration) -> Vec<f64> {
    let n = eq.tip_angles.len();
    let da = DVector::from_iterator(n, new.alpha.iter().zip(old_alpha).map(|(a, b)| a - b));
    let step =
        if eq.jacobian.len() == n * n { DMatrix::from_row_slice(n, n, &eq.jacobian).lu().solve(&da) } else { None };
    let step = step.unwrap_or(da);
    eq.tip_angles.iter().zip(step.iter()).map(|(t, d)| t + d).collect()
}
