//! Bending-only model: infinitely stiff in torsion, so each tube keeps its built-in twist,
//! ψ_i(s) = α_i + ∫ u*_iz (= α_i for planar tubes), and the curvature is piecewise constant
//! for arcs (the paper's baseline, its ref. \[6\] without torsion).

use super::{Method, ModelKind};
use crate::backbone::integrate_shape;
use crate::equilibrium::{Convergence, Equilibrium, Stability};
use crate::error::Result;
use crate::robot::{Configuration, Robot};

/// The single bending-only equilibrium, shape sampled at `max_step` \[m\].
pub fn solve(robot: &Robot, cfg: &Configuration, max_step: f64) -> Result<Equilibrium> {
    cfg.validate(robot)?;
    let layout = cfg.layout(robot);
    let profiles = robot.profiles();
    // Tube i's angle at backbone arc length s: α_i plus its built-in twist in front of the plate.
    let rigid =
        |i: usize, s: f64| cfg.alpha[i] + profiles[i].as_ref().map_or(0.0, |p| p.free_twist_in_front(cfg.beta[i], s));
    let twist = |_: usize, s: f64, psi: &mut [f64], dpsi: &mut [f64]| {
        for i in 0..psi.len() {
            psi[i] = rigid(i, s);
        }
        dpsi.iter_mut().for_each(|d| *d = 0.0);
    };
    let (shape, energy) = integrate_shape(robot, cfg, &layout, max_step, &twist);
    Ok(Equilibrium {
        model: ModelKind::BendingOnly,
        method: Method::Explicit,
        tip_angles: (0..robot.len()).map(|i| rigid(i, cfg.beta[i] + robot.tubes()[i].length())).collect(),
        base_twist_rate: vec![0.0; robot.len()],
        shape,
        energy,
        stability: Stability { stable: true, measure: 1.0, min_measure: 1.0 },
        convergence: Convergence { converged: true, residual: 0.0, iterations: 0 },
        dalpha_dtip: Vec::new(),
        dalpha_dbeta: Vec::new(),
    })
}
