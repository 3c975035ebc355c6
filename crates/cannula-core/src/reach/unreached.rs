//! Why a target was not reached, read off the first-order conditions at the closest answer: the
//! gradient of the distance, the limits the actuators sit on, and the steps the margin refused.

use super::Limits;
use crate::math::nnls::nnls;
use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// Why a target was not reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unreached {
    /// The limits stop it: at the closest tip the distance decreases only along steps that leave
    /// the limits the actuators sit on (its gradient lies in the cone of their outward normals).
    Limit,
    /// The margin stops it: the distance still decreases within the limits, but the steps toward
    /// the target were refused because the margin fell below the set value or the equilibrium
    /// left its stable branch (a fold is in the way).
    Margin,
    /// The target is outside the workspace: the distance has a minimum there whatever the limits
    /// (its gradient vanishes; the tip cannot move toward the target). Over every start, the
    /// smallest such minimum found.
    Workspace,
    /// None of these: the refinement stopped (out of iterations, or on a kink of the tip in β
    /// where a section end meets another, whose one-sided derivatives differ) where the distance
    /// still decreases within the limits and nothing refused the steps for the margin. More
    /// iterations or another start may come closer.
    Stopped,
}

impl Unreached {
    /// The reason's name in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Unreached::Limit => "limit",
            Unreached::Margin => "margin",
            Unreached::Workspace => "workspace",
            Unreached::Stopped => "stopped",
        }
    }

    /// What the reason means, in words for events and messages.
    pub fn meaning(self) -> &'static str {
        match self {
            Unreached::Limit => "the limits stop it: closer tips lie only beyond the strokes, the actuators' order or the exposed lengths",
            Unreached::Margin => "a fold ahead: the next steps would fall below the margin or leave the stable branch",
            Unreached::Workspace => "outside the workspace: the distance is at a minimum there",
            Unreached::Stopped => {
                "the steps stopped where the distance still decreases (out of iterations, or on a kink of the tip in β)"
            }
        }
    }
}

/// A gradient direction counts as zero below this: the largest cosine between the residual and
/// one actuator's tip velocity (each column of the Jacobian), and the distance of that scaled
/// gradient from the cone of the limits' normals, relative to the residual. Measured where the
/// tests' refinements stop at a minimum: 1e-12 to 7e-9 (workspace), 5e-10 to 9e-9 (limits);
/// elsewhere above 0.03.
const STATIONARY: f64 = 1e-4;

/// The reason for residual `r` with Jacobian `jac` = ∂r/∂(α, β) at actuators `beta`:
/// [`Unreached::Workspace`] where the scaled gradient is zero, [`Unreached::Limit`] where the
/// active limits' outward normals span it, else [`Unreached::Margin`] if the last iteration's
/// steps were refused for the margin or the branch, else [`Unreached::Stopped`].
pub(super) fn classify(
    robot: &Robot,
    limits: &Limits,
    beta: &[f64],
    r: &DVector<f64>,
    jac: &DMatrix<f64>,
    refused_by_margin: bool,
) -> Unreached {
    let n = beta.len();
    let rn = r.norm();
    // Each actuator scaled by its tip speed (so α [rad] and β [m] compare): the gradient's
    // entries are then the cosines between the residual and each actuator's tip velocity.
    let speed: Vec<f64> = (0..2 * n).map(|k| jac.column(k).norm()).collect();
    let floor = 1e-12 * speed.iter().cloned().fold(0.0, f64::max);
    let speed: Vec<f64> = speed.iter().map(|&s| s.max(floor).max(f64::MIN_POSITIVE)).collect();
    let descent = DVector::from_fn(2 * n, |k, _| -jac.column(k).dot(r) / (speed[k] * rn));
    if !descent.iter().all(|d| d.is_finite()) {
        return Unreached::Stopped;
    }
    if descent.amax() <= STATIONARY {
        return Unreached::Workspace;
    }
    let normals = limits.active_normals(robot, beta);
    if !normals.is_empty() {
        let cone =
            DMatrix::from_fn(2 * n, normals.len(), |k, j| if k < n { 0.0 } else { normals[j][k - n] / speed[k] });
        // (More active limits than the enumeration takes: not judged a limit.)
        if nnls(&cone, &descent).is_some_and(|(_, d)| d <= STATIONARY) {
            return Unreached::Limit;
        }
    }
    if refused_by_margin {
        Unreached::Margin
    } else {
        Unreached::Stopped
    }
}
