//! The actuator limits of inverse kinematics and the projection onto them.

use crate::error::{Error, Field, Result};
use crate::robot::Robot;
use crate::tolerance::LENGTH_EPS;

/// Where the actuators may go. Per tube a β stroke `[lo, hi]` \[m\] (β ≤ 0: behind the plate;
/// the tip beyond it); each actuator at least `gap` \[m\] behind the one of the tube around it
/// (β_{i+1} ≤ β_i − gap); each inner tube at least `exposed` \[m\] out of the tube around it
/// (tip_{i+1} ≥ tip_i + exposed, tip_i = β_i + L_i: inner tubes never retracted inside outer
/// ones). α is free (the actuators turn without limit).
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// β range of each tube, outermost first \[m\].
    pub beta: Vec<(f64, f64)>,
    /// Smallest distance between consecutive actuators \[m\].
    pub gap: f64,
    /// Smallest exposed length of each inner tube beyond the tube around it \[m\].
    pub exposed: f64,
}

impl Limits {
    /// The widest limits of `robot`: each β from 1 mm short of pulling its tip behind the plate
    /// to the plate, no gap, inner tubes not retracted inside outer ones.
    pub fn of(robot: &Robot) -> Limits {
        let beta = robot.tubes().iter().map(|t| (-t.length() + 1e-3, 0.0)).collect();
        Limits { beta, gap: 0.0, exposed: 0.0 }
    }

    /// Checks the limits against the robot: one stroke per tube, finite, lo ≤ hi ≤ 0, tips
    /// beyond the plate, gap and exposed length ≥ 0, and some β satisfying them all.
    pub fn validate(&self, robot: &Robot) -> Result<()> {
        let n = robot.len();
        if self.beta.len() != n {
            return Err(Error::invalid(
                Field::Setting("limits.beta"),
                self.beta.len() as f64,
                format!("has that many strokes for {n} tubes"),
            ));
        }
        for (i, (&(lo, hi), t)) in self.beta.iter().zip(robot.tubes()).enumerate() {
            let bad =
                |v: f64, why: &str| Err(Error::invalid(Field::Beta(Some(i)), v, format!("({}) stroke {why}", t.name)));
            if !(lo.is_finite() && hi.is_finite()) || lo > hi {
                return bad(lo, "must be a finite range lo ≤ hi");
            }
            if hi > LENGTH_EPS {
                return bad(hi, "reaches in front of the constraint plate (need β ≤ 0)");
            }
            if lo + t.length() <= 0.0 {
                return bad(lo, "pulls the tube's tip behind the constraint plate");
            }
        }
        for (name, v) in [("limits.gap", self.gap), ("limits.exposed", self.exposed)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(Field::Setting(name), v, "must be finite and ≥ 0"));
            }
        }
        let mut beta: Vec<f64> = self.beta.iter().map(|&(lo, hi)| 0.5 * (lo + hi)).collect();
        if !self.project(robot, &mut beta) {
            return Err(Error::invalid(
                Field::Setting("limits"),
                f64::NAN,
                "no actuator position satisfies the strokes, the order of the actuators and the exposed lengths together",
            ));
        }
        Ok(())
    }

    /// The interval that tube i's β may take given tube i−1's: [β_{i−1} + L_{i−1} − L_i +
    /// exposed, β_{i−1} − gap].
    fn after(&self, robot: &Robot, i: usize, prev: f64) -> (f64, f64) {
        let (outer, inner) = (robot.tubes()[i - 1].length(), robot.tubes()[i].length());
        (prev + outer - inner + self.exposed, prev - self.gap)
    }

    /// Moves `beta` into the limits (alternating forward and backward passes over the chained
    /// constraints); `false` if it cannot be made to satisfy them.
    pub fn project(&self, robot: &Robot, beta: &mut [f64]) -> bool {
        let n = beta.len();
        for _ in 0..(2 * n + 2) {
            for i in 0..n {
                let (mut lo, mut hi) = self.beta[i];
                if i > 0 {
                    let (a, b) = self.after(robot, i, beta[i - 1]);
                    lo = lo.max(a);
                    hi = hi.min(b);
                }
                beta[i] = if lo <= hi { beta[i].clamp(lo, hi) } else { beta[i].clamp(self.beta[i].0, self.beta[i].1) };
            }
            for i in (1..n).rev() {
                // β_{i−1} ∈ [β_i + gap, β_i − L_{i−1} + L_i − exposed] within its own stroke.
                let (outer, inner) = (robot.tubes()[i - 1].length(), robot.tubes()[i].length());
                let (mut lo, mut hi) = self.beta[i - 1];
                lo = lo.max(beta[i] + self.gap);
                hi = hi.min(beta[i] - outer + inner - self.exposed);
                if lo <= hi {
                    beta[i - 1] = beta[i - 1].clamp(lo, hi);
                }
            }
            if self.satisfied(robot, beta) {
                return true;
            }
        }
        false
    }

    /// Whether `beta` lies within the limits (to 1e-12 m).
    pub fn satisfied(&self, robot: &Robot, beta: &[f64]) -> bool {
        (0..beta.len()).all(|i| {
            let (lo, hi) = self.beta[i];
            let own = beta[i] >= lo - LENGTH_EPS && beta[i] <= hi + LENGTH_EPS;
            own && (i == 0 || {
                let (a, b) = self.after(robot, i, beta[i - 1]);
                beta[i] >= a - LENGTH_EPS && beta[i] <= b + LENGTH_EPS
            })
        })
    }

    /// The outward normals in β (one entry per tube) of the limits `beta` sits on, to 1e-9 m: a
    /// step δβ with n · δβ > 0 for one of them leaves the limits. A stroke's end is ±e_i; the
    /// order of two actuators (β_i ≤ β_{i−1} − gap) e_i − e_{i−1}; an exposed length (β_i ≥
    /// β_{i−1} + L_{i−1} − L_i + exposed) e_{i−1} − e_i.
    pub fn active_normals(&self, robot: &Robot, beta: &[f64]) -> Vec<Vec<f64>> {
        let n = beta.len();
        let near = |a: f64, b: f64| (a - b).abs() < 1e-9;
        let unit = |pairs: &[(usize, f64)]| {
            let mut v = vec![0.0; n];
            for &(i, x) in pairs {
                v[i] = x;
            }
            v
        };
        let mut out = Vec::new();
        for i in 0..n {
            let (lo, hi) = self.beta[i];
            if near(beta[i], lo) {
                out.push(unit(&[(i, -1.0)]));
            }
            if near(beta[i], hi) {
                out.push(unit(&[(i, 1.0)]));
            }
            if i > 0 {
                let (a, b) = self.after(robot, i, beta[i - 1]);
                if near(beta[i], a) {
                    out.push(unit(&[(i - 1, 1.0), (i, -1.0)]));
                }
                if near(beta[i], b) {
                    out.push(unit(&[(i, 1.0), (i - 1, -1.0)]));
                }
            }
        }
        out
    }
}
