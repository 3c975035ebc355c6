//! The input model for time-ordered data: zero offsets, a direction-dependent lag, backlash
//! (a play operator with memory of the motion history) in the transmissions, and the drag of a
//! tube by friction with the tube that turns or slides inside it.

use super::markers::Marker;
use cannula_core::Configuration;

/// Input model for time-ordered data (per tube, SI units):
/// α_eff,i = P_h(α_i) + offset_i − lag_i · sign(α̇_i) + D_i, β_eff = P_h(β) − lag_β · sign(β̇),
/// where P_h is the play (backlash) operator of half-width h: the output stays where it is until
/// the command has moved h past it, e_k = clamp(e_{k−1}, x_k − h, x_k + h), from
/// e_0 = x_0 − h · sign(ẋ_0) (as if the robot had been moving that way). The lag jumps by 2·lag
/// the moment the motion reverses; the play takes up its 2h over the first 2h of travel after a
/// reversal.
///
/// D_i is the **drag** of tube i by the tube turning inside it: friction between the two turns
/// tube i against its torsionally compliant (or loose) mount. It is a friction element with
/// memory (a Jenkins element): tube i sticks to its inner neighbour, D_k = clamp(D_{k−1} + Δx_k,
/// −d, d) with x = α_{i+1} − α_i the relative rotation, until the mount's torque equals the
/// sliding friction at |D| = d; then it slides, and it stays where it was when the motion stops.
/// From D_0 = d · sign(ẋ_0), so D = x − P_d(x). The innermost tube has no drag.
///
/// A **latency** τ (the tracker's sample lagging the encoders', or the other way) takes each
/// row's commands at t_k − τ, linear between the rows (α unwrapped), before everything above.
///
/// The **axial drag** D^β_i is the same element on the translations: tube i slides with its
/// inner neighbour, x = β_{i+1} − β_i, up to d^β, and β_eff,i gains D^β_i.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct InputModel {
    /// Zero offsets of the rotations \[rad\].
    pub alpha_offset: Vec<f64>,
    /// Rotation lag \[rad\].
    pub alpha_lag: Vec<f64>,
    /// Translation lag \[m\].
    pub beta_lag: Vec<f64>,
    /// Rotation play (backlash half-width) \[rad\].
    pub alpha_play: Vec<f64>,
    /// Translation play \[m\].
    pub beta_play: Vec<f64>,
    /// Largest rotation of tube i dragged by its inner neighbour (the mount's sliding limit d)
    /// \[rad\]; 0 for the innermost tube.
    pub alpha_drag: Vec<f64>,
    /// Largest translation of tube i dragged by its inner neighbour \[m\]; 0 for the innermost
    /// tube.
    pub beta_drag: Vec<f64>,
    /// Latency of the measured tip behind the commands \[s\] (0: none; needs the rows' times).
    pub latency: f64,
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
            alpha_drag: vec![0.0; n],
            beta_drag: vec![0.0; n],
            latency: 0.0,
        }
    }

    /// The commands of each row and their rotations unwrapped along the rows: the rows' own, or
    /// with a latency τ the commands at t_k − τ, linear between the rows in the unwrapped
    /// rotations (the first row's before the first time).
    fn commands(&self, markers: &[Marker]) -> (Vec<Configuration>, Vec<Vec<f64>>) {
        let alpha = unwrapped_alpha(markers);
        let times: Option<Vec<f64>> = markers.iter().map(|m| m.time).collect();
        let (Some(t), true) = (times, self.latency != 0.0) else {
            return (markers.iter().map(|m| m.config.clone()).collect(), alpha);
        };
        let mut j = 0;
        let shifted: Vec<Configuration> = (0..markers.len())
            .map(|k| {
                let own = |r: usize| Configuration { alpha: alpha[r].clone(), beta: markers[r].config.beta.clone() };
                let at = t[k] - self.latency;
                while j + 1 < t.len() && t[j + 1] <= at {
                    j += 1;
                }
                if at <= t[0] || j + 1 >= t.len() || t[j + 1] <= t[j] {
                    return own(if at <= t[0] { 0 } else { j });
                }
                let w = (at - t[j]) / (t[j + 1] - t[j]);
                let (a, b) = (own(j), own(j + 1));
                let mix = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p + w * (q - p)).collect();
                Configuration { alpha: mix(&a.alpha, &b.alpha), beta: mix(&a.beta, &b.beta) }
            })
            .collect();
        let unwrapped = shifted.iter().map(|c| c.alpha.clone()).collect();
        (shifted, unwrapped)
    }

    /// The effective configurations of time-ordered rows (`signs` from [`motion_signs`]).
    pub fn effective(&self, markers: &[Marker], signs: &[MotionSigns]) -> Vec<Configuration> {
        let n = markers.first().map(|m| m.config.alpha.len()).unwrap_or(0);
        let (commands, alpha) = self.commands(markers);
        let first = signs.first();
        let s0 = |v: fn(&MotionSigns) -> &Vec<f64>, i: usize| first.and_then(|s| v(s).get(i).copied()).unwrap_or(0.0);
        let pa = play_offsets(&self.alpha_play, markers.len(), |k, i| alpha[k][i], |i| s0(|s| &s.alpha, i));
        let beta = |k: usize, i: usize| commands[k].beta[i];
        let pb = play_offsets(&self.beta_play, markers.len(), beta, |i| s0(|s| &s.beta, i));
        // The drag D = x − P_d(x) of the relative rotation x = α_{i+1} − α_i (and translation).
        let limit = |d: &[f64]| -> Vec<f64> { (0..n).map(|i| if i + 1 < n { d[i] } else { 0.0 }).collect() };
        let pd = play_offsets(
            &limit(&self.alpha_drag),
            markers.len(),
            |k, i| alpha[k][i + 1] - alpha[k][i],
            |i| s0(|s| &s.relative, i),
        );
        let pdb = play_offsets(
            &limit(&self.beta_drag),
            markers.len(),
            |k, i| beta(k, i + 1) - beta(k, i),
            |i| s0(|s| &s.relative_beta, i),
        );
        commands
            .iter()
            .zip(signs)
            .enumerate()
            .map(|(k, (m, sg))| {
                let c = self.apply(m, sg);
                Configuration {
                    alpha: (0..n).map(|i| c.alpha[i] + pa[k][i] - pd[k][i]).collect(),
                    beta: (0..n).map(|i| c.beta[i] + pb[k][i] - pdb[k][i]).collect(),
                }
            })
            .collect()
    }

    /// The effective configuration of a row with motion signs `signs`, without the play and the
    /// drag (which need the history: [`Self::effective`]).
    pub fn apply(&self, cfg: &Configuration, signs: &MotionSigns) -> Configuration {
        let n = cfg.alpha.len();
        Configuration {
            alpha: (0..n).map(|i| cfg.alpha[i] + self.alpha_offset[i] - self.alpha_lag[i] * signs.alpha[i]).collect(),
            beta: (0..n).map(|i| cfg.beta[i] - self.beta_lag[i] * signs.beta[i]).collect(),
        }
    }
}

/// The play operator's output minus its input, P_h(x)_k − x_k, per row k and input i with a
/// half-width h_i > 0 (0 elsewhere), for inputs `x(k, i)` starting as if moving with sign `s0(i)`.
fn play_offsets(h: &[f64], rows: usize, x: impl Fn(usize, usize) -> f64, s0: impl Fn(usize) -> f64) -> Vec<Vec<f64>> {
    let mut out = vec![vec![0.0; h.len()]; rows];
    for i in (0..h.len()).filter(|&i| h[i] > 0.0) {
        let mut e = if rows > 0 { x(0, i) - h[i] * s0(i) } else { 0.0 };
        for (k, o) in out.iter_mut().enumerate() {
            e = e.clamp(x(k, i) - h[i], x(k, i) + h[i]);
            o[i] = e - x(k, i);
        }
    }
    out
}

/// Direction of motion of each input at one row (−1, 0 or +1).
#[derive(Debug, Clone, PartialEq)]
pub struct MotionSigns {
    /// sign(α̇_i).
    pub alpha: Vec<f64>,
    /// sign(β̇_i).
    pub beta: Vec<f64>,
    /// sign(α̇_{i+1} − α̇_i), the relative rotation of tube i's inner neighbour (n − 1 entries).
    pub relative: Vec<f64>,
    /// sign(β̇_{i+1} − β̇_i), its relative translation (n − 1 entries).
    pub relative_beta: Vec<f64>,
}

/// Motion signs of every row of a time-ordered marker list (central differences of the unwrapped
/// inputs; changes below 1e-9 count as no motion; the end rows use one-sided differences).
pub fn motion_signs(markers: &[Marker]) -> Vec<MotionSigns> {
    let n = markers.first().map(|m| m.config.alpha.len()).unwrap_or(0);
    let len = markers.len();
    let alpha = unwrapped_alpha(markers);
    let beta = |k: usize, i: usize| markers[k].config.beta[i];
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
                relative: (1..n).map(|i| sign(alpha[b][i] - alpha[b][i - 1] - alpha[a][i] + alpha[a][i - 1])).collect(),
                relative_beta: (1..n)
                    .map(|i| sign(beta(b, i) - beta(b, i - 1) - beta(a, i) + beta(a, i - 1)))
                    .collect(),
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
