//! The input model for time-ordered data: zero offsets, a direction-dependent lag, and backlash
//! (a play operator with memory of the motion history) in the transmissions.

use super::markers::Marker;
use cannula_core::Configuration;

/// Input model for time-ordered data (per tube, SI units):
/// α_eff = P_h(α) + offset − lag_α · sign(α̇), β_eff = P_h(β) − lag_β · sign(β̇), where P_h is the
/// play (backlash) operator of half-width h: the output stays where it is until the command has
/// moved h past it, e_k = clamp(e_{k−1}, x_k − h, x_k + h), from e_0 = x_0 − h · sign(ẋ_0) (as if
/// the robot had been moving that way). The lag jumps by 2·lag the moment the motion reverses;
/// the play takes up its 2h over the first 2h of travel after a reversal.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct InputModel {
    /// Zero offsets of the rotations [rad].
    pub alpha_offset: Vec<f64>,
    /// Rotation lag [rad].
    pub alpha_lag: Vec<f64>,
    /// Translation lag [m].
    pub beta_lag: Vec<f64>,
    /// Rotation play (backlash half-width) [rad].
    pub alpha_play: Vec<f64>,
    /// Translation play [m].
    pub beta_play: Vec<f64>,
}

impl InputModel {
    /// No offsets, no lag, for `n` tubes.
    pub fn none(n: usize) -> InputModel {
        InputModel {
            alpha_offset: vec![0.0; n],
            alpha_lag: vec![0.0; n],
            beta_lag: vec![0.0; n],
            alpha_play: vec![0.0; n],
            beta_play: vec![0.0; n],
        }
    }

    /// The effective configurations of time-ordered rows (`signs` from [`motion_signs`]).
    pub fn effective(&self, markers: &[Marker], signs: &[MotionSigns]) -> Vec<Configuration> {
        let n = markers.first().map(|m| m.config.alpha.len()).unwrap_or(0);
        let alpha = unwrapped_alpha(markers);
        // Play: the output's offset from the command, per row and tube (0 without play).
        let play = |h: &[f64], x: &dyn Fn(usize, usize) -> f64, s0: &dyn Fn(usize) -> f64| -> Vec<Vec<f64>> {
            let mut out = vec![vec![0.0; n]; markers.len()];
            for i in (0..n).filter(|&i| h[i] > 0.0) {
                let mut e = x(0, i) - h[i] * s0(i);
                for k in 0..markers.len() {
                    e = e.clamp(x(k, i) - h[i], x(k, i) + h[i]);
                    out[k][i] = e - x(k, i);
                }
            }
            out
        };
        let first = signs.first();
        let pa = play(&self.alpha_play, &|k, i| alpha[k][i], &|i| first.map(|s| s.alpha[i]).unwrap_or(0.0));
        let pb = play(&self.beta_play, &|k, i| markers[k].config.beta[i], &|i| first.map(|s| s.beta[i]).unwrap_or(0.0));
        markers
            .iter()
            .zip(signs)
            .enumerate()
            .map(|(k, (m, sg))| {
                let c = self.apply(&m.config, sg);
                Configuration {
                    alpha: c.alpha.iter().zip(&pa[k]).map(|(a, p)| a + p).collect(),
                    beta: c.beta.iter().zip(&pb[k]).map(|(b, p)| b + p).collect(),
                }
            })
            .collect()
    }

    /// The effective configuration of a row with motion signs `signs`, without the play (which
    /// needs the history: [`Self::effective`]).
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
    let alpha = unwrapped_alpha(markers);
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

/// The rows' rotations unwrapped along the rows (the data wrap them to (−π, π]).
fn unwrapped_alpha(markers: &[Marker]) -> Vec<Vec<f64>> {
    let mut alpha: Vec<Vec<f64>> = markers.iter().map(|m| m.config.alpha.clone()).collect();
    for k in 1..alpha.len() {
        for i in 0..alpha[k].len() {
            let d = alpha[k][i] - alpha[k - 1][i];
            alpha[k][i] -= 2.0 * std::f64::consts::PI * (d / (2.0 * std::f64::consts::PI)).round();
        }
    }
    alpha
}
