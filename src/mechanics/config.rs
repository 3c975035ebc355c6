//! Actuator configurations and the piecewise layout of tube sections along the backbone.
//!
//! Arc length s = 0 is the constraint plate. Tube i's actuator sits at s = β_i ≤ 0 and
//! rotates it by α_i; its curve starts at β_i + straight_length and its tip is at
//! β_i + length. Behind the plate (s < 0) every tube is straight.

use super::tube::Robot;
use crate::error::{Error, Result};

/// Actuator inputs: rotation α_i [rad] and base position β_i [m] of every tube.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// Rotation of each tube at its actuator [rad], outermost first.
    pub alpha: Vec<f64>,
    /// Arc-length position of each tube's actuator [m] (≤ 0), outermost first.
    pub beta: Vec<f64>,
}

/// One stretch of backbone on which the set of present and of curved tubes is constant.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Start arc length [m].
    pub s0: f64,
    /// End arc length [m].
    pub s1: f64,
    /// Tube i occupies this stretch.
    pub present: Vec<bool>,
    /// Tube i is in its curved part here (implies present).
    pub curved: Vec<bool>,
}

/// The segments of a configuration, from s = 0 to the distal tip of the longest tube.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Segments in ascending s, contiguous.
    pub segments: Vec<Segment>,
    /// Tip arc length of each tube [m].
    pub tips: Vec<f64>,
    /// Arc length where each tube's curve starts [m] (may be < 0).
    pub curve_starts: Vec<f64>,
}

impl Layout {
    /// Total backbone length [m].
    pub fn length(&self) -> f64 {
        self.segments.last().map(|s| s.s1).unwrap_or(0.0)
    }

    /// Index of the outermost tube present on segment `k`.
    pub fn outermost(&self, k: usize) -> usize {
        self.segments[k].present.iter().position(|&p| p).unwrap_or(0)
    }
}

impl Configuration {
    /// Validates this configuration against a robot: matching lengths, finite values, every
    /// actuator behind or at the plate (β_i ≤ 0), inner actuators behind outer ones
    /// (β_{i+1} ≤ β_i), every tip beyond the plate.
    pub fn validate(&self, robot: &Robot) -> Result<()> {
        let n = robot.len();
        if self.alpha.len() != n {
            return Err(Error::invalid("alpha", format!("has {} values for {n} tubes", self.alpha.len())));
        }
        if self.beta.len() != n {
            return Err(Error::invalid("beta", format!("has {} values for {n} tubes", self.beta.len())));
        }
        for i in 0..n {
            let name = &robot.tubes()[i].name;
            if !self.alpha[i].is_finite() {
                return Err(Error::invalid(format!("alpha[{i}] ({name})"), "must be finite"));
            }
            if !self.beta[i].is_finite() {
                return Err(Error::invalid(format!("beta[{i}] ({name})"), "must be finite"));
            }
            if self.beta[i] > 1e-12 {
                return Err(Error::invalid(
                    format!("beta[{i}] ({name})"),
                    format!("actuator at s = {} m is in front of the constraint plate (need β ≤ 0)", self.beta[i]),
                ));
            }
            if i > 0 && self.beta[i] > self.beta[i - 1] + 1e-12 {
                return Err(Error::invalid(
                    format!("beta[{i}] ({name})"),
                    format!(
                        "actuator at {} m is in front of the actuator of the tube around it ({} m); inner tubes must start behind outer ones",
                        self.beta[i],
                        self.beta[i - 1]
                    ),
                ));
            }
            let tip = self.beta[i] + robot.tubes()[i].length();
            if tip <= 0.0 {
                return Err(Error::invalid(
                    format!("beta[{i}] ({name})"),
                    format!("tip at s = {tip} m is behind the constraint plate"),
                ));
            }
        }
        Ok(())
    }

    /// Splits the backbone into segments of constant tube sets. Call after [`Self::validate`].
    pub fn layout(&self, robot: &Robot) -> Layout {
        let n = robot.len();
        let tips: Vec<f64> = (0..n).map(|i| self.beta[i] + robot.tubes()[i].length()).collect();
        let curve_starts: Vec<f64> =
            (0..n).map(|i| self.beta[i] + robot.tubes()[i].straight_length).collect();
        let end = tips.iter().cloned().fold(0.0, f64::max);
        let mut cuts: Vec<f64> = vec![0.0, end];
        for i in 0..n {
            for &b in &[tips[i], curve_starts[i]] {
                if b > 0.0 && b < end {
                    cuts.push(b);
                }
            }
        }
        cuts.sort_by(|a, b| a.partial_cmp(b).unwrap());
        cuts.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        let mut segments = Vec::new();
        for w in cuts.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            let present: Vec<bool> = (0..n).map(|i| mid < tips[i]).collect();
            let curved: Vec<bool> = (0..n)
                .map(|i| present[i] && mid > curve_starts[i] && robot.tubes()[i].precurvature != 0.0)
                .collect();
            segments.push(Segment { s0: w[0], s1: w[1], present, curved });
        }
        Layout { segments, tips, curve_starts }
    }
}
