//! Transmission-torsion model (the paper's ref. \[6\], Webster et al.): tubes twist only along
//! their straight parts; each tube's curved part keeps one angle ψ_i^c, and those angles minimise
//!
//! U(ψ^c) = Σ_i GJ_i (ψ_i^c − α_i)² / (2 D_i) + Σ_segments ℓ · ½ Σ_i EI_i |ū − z_i|²,
//!
//! D_i the straight length of tube i from its actuator to where its curve starts in the robot.
//! For two tubes this is `model.md`'s (θ − Δα)²/(2K) + ½ L_c EI_1EI_2/(EI_1+EI_2)(κ_1² + κ_2² − 2κ_1κ_2 cos θ).
//! Every local minimum found from a grid of starts is reported; stability is the Hessian. A
//! tube with a torsional precurvature keeps its built-in twist on the curved part,
//! ψ_i(s) = ψ_i^c + ∫ u*_iz; where the precurvature varies along s the bending term is
//! integrated by Gauss–Legendre quadrature.

mod energy;

use energy::Energy;

use super::{bending_only, Method, ModelKind};
use crate::backbone::integrate_shape;
use crate::equilibrium::{Convergence, Equilibrium, Stability};
use crate::error::Result;
use crate::math::max_abs_diff;
use crate::robot::{Configuration, Robot};
use crate::section::sections;
use crate::tolerance::{LENGTH_EPS, SAME_EQUILIBRIUM};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// Newton iterations per start.
const ITERATIONS: usize = 100;

/// Largest number of Newton starts of the search (the grid is thinned for many tubes).
pub const MAX_STARTS: usize = 4096;

/// A stationary point has converged when the Newton step it would take is below this \[rad\].
const STEP_TOLERANCE: f64 = 1e-10;

/// All stationary points of the transmission model found from `starts` starts per relative
/// angle (2π window), sorted by energy; shapes at `max_step` \[m\]. Only converged stationary
/// points are returned (|∇U| < 1e-9 (1 + |U|) J/rad, or a Newton step below 1e-10 rad for
/// stiff tubes; the residual reported is |∇U|); if none converges the bending-only
/// angles are returned with `converged = false`.
pub fn solve(robot: &Robot, cfg: &Configuration, max_step: f64, starts: usize) -> Result<Vec<Equilibrium>> {
    cfg.validate(robot)?;
    let layout = cfg.layout(robot);
    let secs = sections(robot, &cfg.beta, &layout);
    let n = robot.len();
    let free_twist = robot.profiles();
    let d: Vec<f64> = (0..n).map(|i| layout.curve_starts[i].max(0.0) - cfg.beta[i]).collect();
    let tubes = robot.tubes();
    // A stepped transmission acts as one of length D_i with GJ = D_i / ∫ dσ/GJ.
    let transmission_gj: Vec<f64> = (0..n)
        .map(|i| match tubes[i].stiffness_steps.is_empty() {
            true => tubes[i].torsional_stiffness,
            false => d[i] / tubes[i].torsional_compliance(0.0, d[i]),
        })
        .collect();
    let model = Energy {
        sections: &secs,
        cfg,
        gj: transmission_gj.clone(),
        free: (0..n).filter(|&i| d[i] > LENGTH_EPS && robot.tubes()[i].max_precurvature() != 0.0).collect(),
        transmission: d.clone(),
        quadrature: energy::quadrature(&secs, &layout, &cfg.beta, &free_twist),
    };
    let free = &model.free;
    let grad_hess = |x: &[f64]| -> (f64, DVector<f64>, DMatrix<f64>) {
        let t = model.terms(x);
        (t.energy, DVector::from_vec(t.gradient), DMatrix::from_row_slice(n, n, &t.hessian))
    };
    let reduce = |g: &DVector<f64>, h: &DMatrix<f64>| {
        let gr = DVector::from_iterator(free.len(), free.iter().map(|&i| g[i]));
        let hr = DMatrix::from_fn(free.len(), free.len(), |a, b| h[(free[a], free[b])]);
        (gr, hr)
    };
    let mut found: Vec<(Vec<f64>, f64, usize, f64)> = Vec::new();
    // Starts per relative angle, thinned so that the grid has at most MAX_STARTS points.
    let dims = free.len().saturating_sub(1) as i32;
    let per = if dims == 0 {
        starts.max(1)
    } else {
        starts.max(1).min((MAX_STARTS as f64).powf(1.0 / dims as f64) as usize).max(1)
    };
    let combos = per.saturating_pow(dims as u32);
    for c in 0..combos.max(1) {
        let mut x = cfg.alpha.clone();
        let mut cc = c;
        for &i in free.iter().skip(1) {
            x[i] += -PI + 2.0 * PI * (cc % per) as f64 / per as f64;
            cc /= per;
        }
        let mut it = 0;
        let mut gnorm = f64::INFINITY;
        while it < ITERATIONS {
            let (e, g, h) = grad_hess(&x);
            let (gr, hr) = reduce(&g, &h);
            gnorm = gr.amax();
            if gnorm < 1e-14 * (1.0 + e.abs()) || free.is_empty() {
                break;
            }
            it += 1;
            // Newton on ∇U = 0 (finds minima and saddles alike); a scaled gradient step where the
            // Hessian is singular.
            let scale = hr.diagonal().amax().max(1e-300);
            let step = hr.clone().lu().solve(&gr).unwrap_or_else(|| gr.clone() / scale);
            let mut lambda = 1.0;
            let g0 = gr.norm();
            for _ in 0..30 {
                let mut xn = x.clone();
                for (a, &i) in free.iter().enumerate() {
                    xn[i] -= lambda * step[a];
                }
                let (_, gn, hn) = grad_hess(&xn);
                if reduce(&gn, &hn).0.norm() < g0 {
                    x = xn;
                    break;
                }
                lambda *= 0.5;
            }
        }
        let (e, g, h) = grad_hess(&x);
        let (gr, hr) = reduce(&g, &h);
        let min_eig = if free.is_empty() { 1.0 } else { hr.symmetric_eigenvalues().min() };
        // Converged: a small gradient, or (for stiff tubes, where the gradient's scale is GJ/D) a
        // Newton step below STEP_TOLERANCE.
        let newton_step = if free.is_empty() { 0.0 } else { hr.lu().solve(&gr).map_or(f64::INFINITY, |s| s.amax()) };
        let converged = gnorm < 1e-9 * (1.0 + e.abs()) || newton_step < STEP_TOLERANCE;
        if converged && !found.iter().any(|f| max_abs_diff(&f.0, &x) < SAME_EQUILIBRIUM) {
            found.push((x, gnorm, it, min_eig));
        }
    }
    let mut out = Vec::new();
    for (x, gnorm, it, min_eig) in found {
        let psi_c = x.clone();
        let twist = |_: usize, s: f64, psi: &mut [f64], dpsi: &mut [f64]| {
            for i in 0..n {
                let cs = layout.curve_starts[i].max(0.0);
                if d[i] > LENGTH_EPS && s < cs && tubes[i].stiffness_steps.is_empty() {
                    dpsi[i] = (psi_c[i] - cfg.alpha[i]) / d[i];
                    psi[i] = cfg.alpha[i] + dpsi[i] * (s - cfg.beta[i]);
                } else if d[i] > LENGTH_EPS && s < cs {
                    // The torque T = GJ_eff (ψ^c − α)/D_i, constant along the transmission.
                    let torque = transmission_gj[i] * (psi_c[i] - cfg.alpha[i]) / d[i];
                    let sigma = s - cfg.beta[i];
                    dpsi[i] = torque / tubes[i].stiffness_at(sigma).1;
                    psi[i] = cfg.alpha[i] + torque * tubes[i].torsional_compliance(0.0, sigma);
                } else {
                    psi[i] = psi_c[i] + free_twist[i].as_ref().map_or(0.0, |p| p.free_twist_in_front(cfg.beta[i], s));
                    dpsi[i] = 0.0;
                }
            }
        };
        let (shape, energy) = integrate_shape(robot, cfg, &layout, max_step, &twist);
        out.push(Equilibrium {
            model: ModelKind::TransmissionTorsion,
            method: Method::Minimization,
            tip_angles: psi_c.clone(),
            base_twist_rate: (0..n)
                .map(|i| match (d[i] > LENGTH_EPS, tubes[i].stiffness_steps.is_empty()) {
                    (false, _) => 0.0,
                    (true, true) => (psi_c[i] - cfg.alpha[i]) / d[i],
                    // q(0) = T / GJ(plate).
                    (true, false) => {
                        transmission_gj[i] * (psi_c[i] - cfg.alpha[i]) / d[i] / tubes[i].stiffness_at(-cfg.beta[i]).1
                    }
                })
                .collect(),
            shape,
            energy,
            stability: Stability { stable: min_eig > 0.0, measure: min_eig, min_measure: min_eig },
            convergence: Convergence { converged: true, residual: gnorm, iterations: it },
            dalpha_dtip: Vec::new(),
            dalpha_dbeta: Vec::new(),
        });
    }
    out.sort_by(|a, b| a.energy.total_cmp(&b.energy));
    if out.is_empty() {
        let mut e = bending_only::solve(robot, cfg, max_step)?;
        e.model = ModelKind::TransmissionTorsion;
        e.convergence = Convergence { converged: false, residual: f64::NAN, iterations: ITERATIONS };
        e.stability = Stability { stable: false, measure: f64::NAN, min_measure: f64::NAN };
        out.push(e);
    }
    Ok(out)
}
