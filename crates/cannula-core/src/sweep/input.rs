//! The actuator input a sweep drives.

use crate::robot::Configuration;

/// The actuator input a sweep drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize),
    serde(rename_all = "snake_case", tag = "kind", content = "tube")
)]
pub enum Input {
    /// Rotation α_i of tube i \[rad\].
    Alpha(usize),
    /// Base position β_i of tube i \[m\].
    Beta(usize),
}

impl Input {
    /// The configuration with this input set to `v`.
    pub fn apply(&self, base: &Configuration, v: f64) -> Configuration {
        let mut c = base.clone();
        match *self {
            Input::Alpha(i) => c.alpha[i] = v,
            Input::Beta(i) => c.beta[i] = v,
        }
        c
    }

    /// The input's current value in `cfg`.
    pub fn value(&self, cfg: &Configuration) -> f64 {
        match *self {
            Input::Alpha(i) => cfg.alpha[i],
            Input::Beta(i) => cfg.beta[i],
        }
    }
}
