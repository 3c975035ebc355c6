//! External loads on the robot: a force and a moment at the distal tip and a force per length
//! along each tube (its weight, for example). World frame, SI units, dead loads (fixed in
//! direction and magnitude while the robot deforms).

use crate::error::{Error, Field, LoadQuantity, Result};
use crate::robot::Robot;
use nalgebra::Vector3;

/// Density of nitinol [kg/m³] (the usual handbook value, 6.45 g/cm³), the default for weights.
pub const NITINOL_DENSITY: f64 = 6450.0;

/// Standard gravity [m/s²].
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The external loads of one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Loads {
    /// Force applied at the distal tip \[N\], world frame.
    pub tip_force: Vector3<f64>,
    /// Moment applied at the distal tip [N·m], world frame. Its component along the tip tangent
    /// twists the tube(s) ending at the distal tip, shared in proportion to GJ_i.
    pub tip_moment: Vector3<f64>,
    /// Force per unit length carried by each tube in front of the plate [N/m], world frame,
    /// outermost first (behind the plate the actuation unit carries it).
    pub distributed: Vec<Vector3<f64>>,
}

impl Loads {
    /// No load on a robot of `tubes` tubes.
    pub fn none(tubes: usize) -> Loads {
        Loads { tip_force: Vector3::zeros(), tip_moment: Vector3::zeros(), distributed: vec![Vector3::zeros(); tubes] }
    }

    /// Only a tip force \[N\] on a robot of `tubes` tubes.
    pub fn tip_force(tubes: usize, force: Vector3<f64>) -> Loads {
        Loads { tip_force: force, ..Loads::none(tubes) }
    }

    /// Every load multiplied by `t` (the load parameter of a load sweep).
    pub fn scaled(&self, t: f64) -> Loads {
        Loads {
            tip_force: self.tip_force * t,
            tip_moment: self.tip_moment * t,
            distributed: self.distributed.iter().map(|f| f * t).collect(),
        }
    }

    /// All loads are zero.
    pub fn is_zero(&self) -> bool {
        self.tip_force == Vector3::zeros()
            && self.tip_moment == Vector3::zeros()
            && self.distributed.iter().all(|f| *f == Vector3::zeros())
    }

    /// Weight per length of each tube [N/m]: ρ_i A_i g with A_i = π (OD² − ID²)/4, for
    /// densities `density` [kg/m³] and gravity `g` [m/s²] (world frame, e.g. (0, 0, −9.81)).
    pub fn weights(robot: &Robot, density: &[f64], g: Vector3<f64>) -> Vec<Vector3<f64>> {
        robot
            .tubes()
            .iter()
            .zip(density)
            .map(|(t, rho)| {
                let area = std::f64::consts::FRAC_PI_4 * (t.outer_diameter.powi(2) - t.inner_diameter.powi(2));
                g * (rho * area)
            })
            .collect()
    }

    /// The distributed force per length at arc length `s` [N/m]: the sum over the tubes present
    /// there (tube i reaches to `tube_tips[i]`; in front of the plate, s ≥ 0).
    pub fn line_force(&self, tube_tips: &[f64], s: f64) -> Vector3<f64> {
        tube_tips.iter().zip(&self.distributed).filter(|(tip, _)| s < **tip).map(|(_, f)| *f).sum()
    }

    /// Checks every component is finite and there is one distributed load per tube.
    pub fn validate(&self, robot: &Robot) -> Result<()> {
        let bad = |load, axis, v: f64, why: &str| Err(Error::invalid(Field::Load { load, axis }, v, why));
        if self.distributed.len() != robot.len() {
            return bad(
                LoadQuantity::Distributed(self.distributed.len()),
                0,
                f64::NAN,
                &format!("has {} entries for {} tubes", self.distributed.len(), robot.len()),
            );
        }
        let all = [(LoadQuantity::TipForce, self.tip_force), (LoadQuantity::TipMoment, self.tip_moment)]
            .into_iter()
            .chain(self.distributed.iter().enumerate().map(|(i, f)| (LoadQuantity::Distributed(i), *f)));
        for (q, v) in all {
            for axis in 0..3 {
                if !v[axis].is_finite() {
                    return bad(q, axis, v[axis], "must be a finite number");
                }
            }
        }
        Ok(())
    }
}
