//! The direction-dependent input model for time-ordered data: zero offsets and lag.

use super::markers::Marker;
use cannula_core::Configuration;

/// Direction-dependent input model for time-ordered data (per tube, SI units):
/// α_eff = α + offset − lag_α · sign(α̇), β_eff = β − lag_β · sign(β̇).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct InputModel {
    /// Zero offsets of the rotations [rad].
    pub alpha_offset: Vec<f64>,
    /// Rotation lag [rad].
    pub alpha_lag: Vec<f64>,
    /// Translation lag [m].
    pub beta_lag: Vec<f64>,
}

impl InputModel {
    /// No offsets, no lag, for `n` tubes.
    pub fn none(n: usize) -> InputModel {
        InputModel { alpha_offset: vec![0.0; n], alpha_lag: vec![0.0; n], beta_lag: vec![0.0; n] }
    }

    /// The effective configuration of a row with motion signs `signs`.
    pub fn apply(&self, cfg: &Configuration, signs: &MotionSigns) -> Configuration {
        let n = cfg.alpha.len();
        Configuration {
            alpha: (0..n).map(|i| cfg.alpha[i] + self.alpha_offset[i] - self.alpha_lag[i] * signs.alpha[i]).collect(),
            beta: (0..n).map(|i| cfg.beta[i] - self.beta_lag[i] * signs.beta[i]).collect(),
        }
    }
}

/// Direction of motion of each input at one row (−1, 0 or +1).
#[derive(Debug, Clone, PartialEq)]
pub struct MotionSigns {
    /// sign(α̇_i).
    pub alpha: Vec<f64>,
    /// sign(β̇_i).
    pub beta: Vec<f64>,
}

/// Motion signs of every row of a time-ordered marker list (central differences of the unwrapped
/// inputs; changes below 1e-9 count as no motion; the end rows use one-sided differences).
pub fn motion_signs(markers: &[Marker]) -> Vec<MotionSigns> {
    let n = markers.first().map(|m| m.config.alpha.len()).unwrap_or(0);
    let len = markers.len();
    // Unwrap rotations (the data wrap them to (−π, π]).
    let mut alpha: Vec<Vec<f64>> = markers.iter().map(|m| m.config.alpha.clone()).collect();
    for k in 1..len {
        for i in 0..n {
            let d = alpha[k][i] - alpha[k - 1][i];
            alpha[k][i] -= 2.0 * std::f64::consts::PI * (d / (2.0 * std::f64::consts::PI)).round();
        }
    }
    let sign = |d: f64| {
        if d > 1e-9 {
            1.0
        } else if d < -1e-9 {
            -1.0
        } else {
            0.0
        }
    };
    (0..len)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(len - 1));
            MotionSigns {
                alpha: (0..n).map(|i| sign(alpha[b][i] - alpha[a][i])).collect(),
                beta: (0..n).map(|i| sign(markers[b].config.beta[i] - markers[a].config.beta[i])).collect(),
            }
        })
        .collect()
}
