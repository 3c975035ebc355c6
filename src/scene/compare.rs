//! Model-versus-measurement comparison: tip errors, tangent errors, rigid registration (Kabsch),
//! and the direction-dependent input model (zero offsets and lag) applied to time-ordered data.

use super::markers::{stats, Marker, Stats};
use crate::mechanics::Configuration;
use nalgebra::{Matrix3, Vector3};

/// A rigid transform p ↦ R p + t (model frame → measurement frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rigid {
    /// Rotation.
    pub rotation: Matrix3<f64>,
    /// Translation [m].
    pub translation: Vector3<f64>,
}

impl Rigid {
    /// The identity.
    pub fn identity() -> Rigid {
        Rigid { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    /// Applies the transform to a point.
    pub fn apply(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// Rotation angle [deg].
    pub fn angle_deg(&self) -> f64 {
        ((self.rotation.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos().to_degrees()
    }
}

/// Least-squares rigid transform mapping `model` points onto `measured` (Kabsch, with the
/// reflection guard). Needs at least three non-collinear pairs; returns the identity otherwise.
pub fn kabsch(model: &[Vector3<f64>], measured: &[Vector3<f64>]) -> Rigid {
    let n = model.len().min(measured.len());
    if n < 3 {
        return Rigid::identity();
    }
    let cm = model[..n].iter().sum::<Vector3<f64>>() / n as f64;
    let cd = measured[..n].iter().sum::<Vector3<f64>>() / n as f64;
    let mut h = Matrix3::zeros();
    for k in 0..n {
        h += (model[k] - cm) * (measured[k] - cd).transpose();
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let mut d = Matrix3::identity();
    if (vt.transpose() * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    let r = vt.transpose() * d * u.transpose();
    Rigid { rotation: r, translation: cd - r * cm }
}

/// What a model predicted for one marker row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Tip position [m].
    pub tip: Vector3<f64>,
    /// Unit tip tangent.
    pub tangent: Vector3<f64>,
    /// Robot length (arc length to the tip) [m].
    pub length: f64,
}

/// Error statistics of a set of rows.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ErrorStats {
    /// Rows compared.
    pub rows: usize,
    /// Tip position error [mm].
    pub tip_mm: Stats,
    /// Tip error in % of the row's robot length.
    pub tip_percent_length: Stats,
    /// Tangent error [deg] (rows with a measured tangent).
    pub tangent_deg: Option<Stats>,
}

/// Tip and tangent errors of `pred` against `markers` after registration `reg`.
pub fn errors(pred: &[Prediction], markers: &[&Marker], reg: &Rigid) -> ErrorStats {
    let mut tip = Vec::new();
    let mut pct = Vec::new();
    let mut tan = Vec::new();
    for (p, m) in pred.iter().zip(markers) {
        let e = (reg.apply(&p.tip) - m.tip).norm();
        tip.push(e * 1e3);
        pct.push(e / p.length * 100.0);
        if let Some(t) = m.tangent {
            tan.push((reg.rotation * p.tangent).dot(&t).clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    ErrorStats { rows: pred.len(), tip_mm: stats(&tip), tip_percent_length: stats(&pct), tangent_deg: (!tan.is_empty()).then(|| stats(&tan)) }
}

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
    let sign = |d: f64| if d > 1e-9 { 1.0 } else if d < -1e-9 { -1.0 } else { 0.0 };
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
