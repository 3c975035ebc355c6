//! Starts of inverse kinematics spread over the actuator space: a Halton sequence over every α
//! (a full turn) and β (its stroke, projected into the limits), each solved from the torsionally
//! rigid guess (tip only) and kept where that equilibrium is stable with the margin; sorted by
//! the distance of its tip from the target.

use super::{Limits, Reach, Target};
use crate::models::bending_torsion::rigid_guess;
use crate::models::loaded::{LoadedEquilibrium, LoadedStart};
use crate::problem::Problem;
use crate::robot::{Configuration, Robot};
use rayon::prelude::*;

/// Bases of the Halton sequence: one prime per coordinate (2n ≤ 16 for 8 tubes).
const PRIMES: [u64; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];

/// A screened start: its configuration, the unknowns of its equilibrium and its tip's distance
/// from the target \[m\] (with the weighted direction error).
#[derive(Debug, Clone)]
pub struct Start {
    /// The actuator values.
    pub configuration: Configuration,
    /// The unloaded equilibrium's tip frame and tip angles.
    pub unknowns: LoadedStart,
    /// Distance from the target \[m\].
    pub distance: f64,
    /// Whether `unknowns` already hold under the loads (else they are unloaded and the loads
    /// are ramped in).
    pub under_loads: bool,
    /// The equilibrium there under the loads, if already solved (a path's current state).
    pub solved: Option<LoadedEquilibrium>,
}

/// Element `k` of the radical inverse in base `b`, in [0, 1).
fn radical_inverse(mut k: u64, b: u64) -> f64 {
    let (mut f, mut x) = (1.0, 0.0);
    while k > 0 {
        f /= b as f64;
        x += f * (k % b) as f64;
        k /= b;
    }
    x
}

/// Start `k` (k ≥ 1) before projection.
fn point(robot: &Robot, limits: &Limits, k: u64) -> Configuration {
    let n = robot.len();
    let alpha = (0..n).map(|i| std::f64::consts::TAU * (radical_inverse(k, PRIMES[i]) - 0.5)).collect();
    let beta = (0..n)
        .map(|i| {
            let (lo, hi) = limits.beta[i];
            lo + (hi - lo) * radical_inverse(k, PRIMES[n + i])
        })
        .collect();
    Configuration { alpha, beta }
}

/// The start at `cfg`: its equilibrium from the torsionally rigid guess (tip only), if that is
/// converged, stable and above the margin.
pub fn at(reach: &Reach, robot: &Robot, cfg: Configuration, target: &Target) -> Option<Start> {
    let prob = Problem::new(robot, &cfg).ok()?;
    let tip = reach.solver.shooting.solve_tip(&prob, &rigid_guess(robot, &cfg));
    let ok = tip.convergence.converged && tip.stability.stable && tip.stability.min_measure >= reach.margin;
    ok.then(|| {
        let mut distance = (tip.tip.position - target.position).norm();
        if let Some(d) = target.direction {
            distance += target.weight * tip.tip.frame.column(2).angle(&d);
        }
        Start {
            configuration: cfg,
            unknowns: LoadedStart { tip_frame: tip.tip.frame, tip_angles: tip.tip_angles, chord: None },
            distance,
            under_loads: false,
            solved: None,
        }
    })
}

/// The screened starts, closest first (deterministic: the order does not depend on threads).
/// Screened without loads: the refinement continues each start in the loads.
pub fn screen(reach: &Reach, robot: &Robot, limits: &Limits, target: &Target) -> Vec<Start> {
    let mut found: Vec<Start> = (1..=reach.starts as u64)
        .into_par_iter()
        .filter_map(|k| {
            let mut cfg = point(robot, limits, k);
            if !limits.project(robot, &mut cfg.beta) {
                return None;
            }
            at(reach, robot, cfg, target)
        })
        .collect();
    found.sort_by(|a, b| a.distance.total_cmp(&b.distance));
    found
}
