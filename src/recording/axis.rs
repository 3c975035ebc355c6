//! The x axis of the step plots. Rerun's plots take their x axis from the time panel's
//! timeline, so where the scene's input changes monotonically — a one-way sweep, or a list in
//! which exactly one α or β changes, always in the same direction — the recording carries a
//! second sequence timeline whose value at each step is that input in its unit (times 10^k so
//! that every value is a whole number; the timeline's name says the unit, e.g.
//! `alpha_inner_deg` or `load_percent`), and the time panel opens on it. Elsewhere (up-and-back
//! sweeps, measured rows, lists where several inputs change) the x axis is the step.

use crate::scene::{Actuation, Scene};
use crate::units::Unit;

/// The input timeline of a scene, if its input is monotone.
#[derive(Debug, Clone, PartialEq)]
pub struct InputAxis {
    /// Timeline name, with the unit (and its power of ten).
    pub timeline: String,
    /// The timeline's value at each step of the full scene.
    pub values: Vec<i64>,
    /// What the axis shows, for titles: e.g. `alpha_inner \[deg\]`.
    pub title: String,
}

impl InputAxis {
    /// The axis of `scene` (its untruncated actuation), if its input is monotone.
    pub fn of(scene: &Scene) -> Option<InputAxis> {
        if scene.markers.is_some() {
            return None;
        }
        let (name, unit, si): (String, Unit, Vec<f64>) = match &scene.actuation {
            Actuation::Sweep { values, name, unit, .. } => (name.clone(), *unit, values.clone()),
            a => {
                let configs = a.configurations();
                let first = configs.first()?;
                let tubes = scene.robot.tubes();
                let mut changing = Vec::new();
                for i in 0..first.alpha.len() {
                    if configs.iter().any(|c| c.alpha[i] != first.alpha[i]) {
                        changing.push((
                            format!("alpha_{}", tubes[i].name),
                            Unit::Deg,
                            configs.iter().map(|c| c.alpha[i]).collect(),
                        ));
                    }
                    if configs.iter().any(|c| c.beta[i] != first.beta[i]) {
                        changing.push((
                            format!("beta_{}", tubes[i].name),
                            Unit::Mm,
                            configs.iter().map(|c| c.beta[i]).collect(),
                        ));
                    }
                }
                if changing.len() != 1 {
                    return None;
                }
                changing.pop()?
            }
        };
        let shown: Vec<f64> = si.iter().map(|&v| unit.from_si(v)).collect();
        let up = shown.windows(2).all(|w| w[1] > w[0]);
        let down = shown.windows(2).all(|w| w[1] < w[0]);
        if shown.len() < 2 || !(up || down) {
            return None;
        }
        // A load scale reads as a percentage.
        let (shown, unit_name) = if unit == Unit::Scale {
            (shown.iter().map(|v| v * 100.0).collect(), "percent".to_string())
        } else {
            (shown, unit.key().to_string())
        };
        let k = (0..=3).find(|&k| {
            let f = 10f64.powi(k);
            shown.iter().all(|v| ((v * f).round() - v * f).abs() < 1e-6 && (v * f).abs() < 1e15)
        })?;
        let f = 10f64.powi(k);
        let values = shown.iter().map(|v| (v * f).round() as i64).collect();
        let (timeline, title) = if k == 0 {
            (format!("{name}_{unit_name}"), format!("{name} [{unit_name}]"))
        } else {
            (format!("{name}_{unit_name}_x1e{k}"), format!("{name} [10^-{k} {unit_name}]"))
        };
        Some(InputAxis { timeline, values, title })
    }

    /// The range the plots show: the input's whole range and a margin [timeline units].
    pub fn range(&self) -> (i64, i64) {
        span(&self.values)
    }
}

/// [lo − pad, hi + pad] around `values`, pad 3 % of the span (at least 1): no point sits on the
/// edge of a plot.
pub fn span(values: &[i64]) -> (i64, i64) {
    let lo = values.iter().copied().min().unwrap_or(0);
    let hi = values.iter().copied().max().unwrap_or(0);
    let pad = ((hi - lo) as f64 * 0.03).ceil().max(1.0) as i64;
    (lo - pad, hi + pad)
}
