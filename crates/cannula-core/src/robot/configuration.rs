//! Actuator configurations: what the actuators set, and whether it is admissible.
//!
//! Arc length s = 0 is the constraint plate. Tube i's actuator sits at s = β_i ≤ 0 and
//! rotates it by α_i; its curve starts at β_i + straight_length and its tip is at
//! β_i + length. Behind the plate (s < 0) every tube is straight.

use super::layout::Layout;
use super::robot::Robot;
use crate::error::{Error, Field, Result};
use crate::tolerance::LENGTH_EPS;

/// Actuator inputs: rotation α_i \[rad\] and base position β_i \[m\] of every tube.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// Rotation of each tube at its actuator \[rad\], outermost first.
    pub alpha: Vec<f64>,
    /// Arc-length position of each tube's actuator \[m\] (≤ 0), outermost first.
    pub beta: Vec<f64>,
}

impl Configuration {
    /// Validates this configuration against a robot: matching lengths, finite values, every
    /// actuator behind or at the plate (β_i ≤ 0), inner actuators behind outer ones
    /// (β_{i+1} ≤ β_i), every tip beyond the plate.
    pub fn validate(&self, robot: &Robot) -> Result<()> {
        let n = robot.len();
        if self.alpha.len() != n {
            return Err(Error::invalid(
                Field::Alpha(None),
                f64::NAN,
                format!("has {} values for {n} tubes", self.alpha.len()),
            ));
        }
        if self.beta.len() != n {
            return Err(Error::invalid(
                Field::Beta(None),
                f64::NAN,
                format!("has {} values for {n} tubes", self.beta.len()),
            ));
        }
        for i in 0..n {
            let name = &robot.tubes()[i].name;
            let (alpha, beta) = (self.alpha[i], self.beta[i]);
            if !alpha.is_finite() {
                return Err(Error::invalid(Field::Alpha(Some(i)), alpha, format!("({name}) must be finite")));
            }
            let bad_beta =
                |reason: String| Err(Error::invalid(Field::Beta(Some(i)), beta, format!("({name}) {reason}")));
            if !beta.is_finite() {
                return bad_beta("must be finite".into());
            }
            if beta > LENGTH_EPS {
                return bad_beta("puts the actuator in front of the constraint plate (need β ≤ 0)".into());
            }
            if i > 0 && beta > self.beta[i - 1] + LENGTH_EPS {
                return bad_beta(format!(
                    "puts the actuator in front of the actuator of tube {} ({}), β = {}; inner tubes must start behind outer ones",
                    i - 1,
                    robot.tubes()[i - 1].name,
                    self.beta[i - 1]
                ));
            }
            if beta + robot.tubes()[i].length() <= 0.0 {
                return bad_beta("puts the tube's tip behind the constraint plate".into());
            }
        }
        Ok(())
    }

    /// Splits the backbone into segments of constant tube sets. Call after [`Self::validate`].
    pub fn layout(&self, robot: &Robot) -> Layout {
        Layout::new(robot, self)
    }
}
