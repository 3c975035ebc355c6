//! Bending-only model: infinitely stiff in torsion, so ψ_i(s) = α_i everywhere and the
//! curvature is piecewise constant (the paper's baseline, its ref. \[6\] without torsion).

use super::{Method, ModelKind};
use crate::backbone::integrate_shape;
use crate::equilibrium::{Convergence, Equilibrium, Stability};
use crate::error::Result;
use crate::robot::{Configuration, Robot};

/// The single bending-only equilibrium, shape sampled at `max_step` \[m\].
pub fn solve(robot: &Robot, cfg: &Configuration, max_step: f64) -> Result<Equilibrium> {
    cfg.validate(robot)?;
    let layout = cfg.layout(robot);
    let twist = |_: usize, _: f64, psi: &mut [f64], dpsi: &mut [f64]| {
        psi.copy_from_slice(&cfg.alpha);
        dpsi.iter_mut().for_each(|d| *d = 0.0);
    };
    let (shape, energy) = integrate_shape(robot, cfg, &layout, max_step, &twist);
    Ok(Equilibrium {
        model: ModelKind::BendingOnly,
        method: Method::Explicit,
        tip_angles: cfg.alpha.clone(),
        base_twist_rate: vec![0.0; robot.len()],
        shape,
        energy,
        stability: Stability { stable: true, measure: 1.0, min_measure: 1.0 },
        convergence: Convergence { converged: true, residual: 0.0, iterations: 0 },
        dalpha_dtip: Vec::new(),
        dalpha_dbeta: Vec::new(),
    })
}
