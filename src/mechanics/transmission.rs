//! Transmission-torsion model (the paper's ref. [6], Webster et al.): tubes twist only along
//! their straight parts; each tube's curved part keeps one angle ψ_i^c, and those angles minimise
//!
//! U(ψ^c) = Σ_i GJ_i (ψ_i^c − α_i)² / (2 D_i) + Σ_segments ℓ · ½ Σ_i EI_i |ū − z_i|²,
//!
//! D_i the straight length of tube i from its actuator to where its curve starts in the robot.
//! For two tubes this is `model.md`'s (θ − Δα)²/(2K) + ½ L_c EI_1EI_2/(EI_1+EI_2)(κ_1² + κ_2² − 2κ_1κ_2 cos θ).
//! Every local minimum found from a grid of starts is reported; stability is the Hessian.

use super::config::Configuration;
use super::equilibrium::{Convergence, Equilibrium, Method, ModelKind, Stability};
use super::kinematics::{integrate_shape, section_mechanics};
use super::tube::Robot;
use crate::error::Result;
use crate::math::max_abs_diff;
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// All stationary points of the transmission model found from `starts` starts per relative
/// angle (2π window), sorted by energy; shapes at `max_step` [m]. Only converged stationary
/// points are returned (|∇U| < 1e-9 (1 + |U|) J/rad); if none converges the bending-only
/// angles are returned with `converged = false`.
pub fn solve(robot: &Robot, cfg: &Configuration, max_step: f64, starts: usize) -> Result<Vec<Equilibrium>> {
    cfg.validate(robot)?;
    let layout = cfg.layout(robot);
    let mech = section_mechanics(robot, &layout);
    let n = robot.len();
    let d: Vec<f64> = (0..n).map(|i| layout.curve_starts[i].max(0.0) - cfg.beta[i]).collect();
    let gj: Vec<f64> = robot.tubes().iter().map(|t| t.torsional_stiffness).collect();
    // A tube without transmission length (or without curve) keeps ψ^c = α.
    let free: Vec<usize> = (0..n).filter(|&i| d[i] > 1e-12 && robot.tubes()[i].precurvature != 0.0).collect();
    let grad_hess = |x: &[f64]| -> (f64, DVector<f64>, DMatrix<f64>) {
        let mut e = 0.0;
        let mut g = DVector::zeros(n);
        let mut h = DMatrix::zeros(n, n);
        let zeros = vec![0.0; n];
        let mut acc = vec![0.0; n];
        let mut jac = vec![0.0; n * n];
        for (k, seg) in layout.segments.iter().enumerate() {
            let len = seg.s1 - seg.s0;
            let m = &mech[k];
            let mut z = vec![nalgebra::Vector2::zeros(); n];
            m.rotated(x, &mut z);
            let u = m.curvature_of(&z);
            e += len * m.energy_of(&z, &zeros, &u);
            m.twist_acceleration(&z, &u, &mut acc);
            m.twist_jacobian(&z, &u, &mut jac);
            for i in 0..n {
                g[i] += len * gj[i] * acc[i];
                for q in 0..n {
                    h[(i, q)] += len * gj[i] * jac[i * n + q];
                }
            }
        }
        for &i in &free {
            e += 0.5 * gj[i] * (x[i] - cfg.alpha[i]).powi(2) / d[i];
            g[i] += gj[i] * (x[i] - cfg.alpha[i]) / d[i];
            h[(i, i)] += gj[i] / d[i];
        }
        (e, g, h)
    };
    let reduce = |g: &DVector<f64>, h: &DMatrix<f64>| {
        let gr = DVector::from_iterator(free.len(), free.iter().map(|&i| g[i]));
        let hr = DMatrix::from_fn(free.len(), free.len(), |a, b| h[(free[a], free[b])]);
        (gr, hr)
    };
    let mut found: Vec<(Vec<f64>, f64, usize, f64)> = Vec::new();
    let per = starts.max(1);
    let combos = per.pow(free.len().saturating_sub(1) as u32);
    for c in 0..combos.max(1) {
        let mut x = cfg.alpha.clone();
        let mut cc = c;
        for &i in free.iter().skip(1) {
            x[i] += -PI + 2.0 * PI * (cc % per) as f64 / per as f64;
            cc /= per;
        }
        let mut it = 0;
        let mut gnorm = f64::INFINITY;
        while it < 100 {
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
        let (e, _, h) = grad_hess(&x);
        let (_, hr) = reduce(&DVector::zeros(n), &h);
        let min_eig = if free.is_empty() { 1.0 } else { hr.symmetric_eigenvalues().min() };
        let converged = gnorm < 1e-9 * (1.0 + e.abs());
        if converged && !found.iter().any(|f| max_abs_diff(&f.0, &x) < 1e-7) {
            found.push((x, gnorm, it, min_eig));
        }
    }
    let mut out = Vec::new();
    for (x, gnorm, it, min_eig) in found {
        let psi_c = x.clone();
        let twist = |_: usize, s: f64, psi: &mut [f64], dpsi: &mut [f64]| {
            for i in 0..n {
                let cs = layout.curve_starts[i].max(0.0);
                if d[i] > 1e-12 && s < cs {
                    dpsi[i] = (psi_c[i] - cfg.alpha[i]) / d[i];
                    psi[i] = cfg.alpha[i] + dpsi[i] * (s - cfg.beta[i]);
                } else {
                    psi[i] = psi_c[i];
                    dpsi[i] = 0.0;
                }
            }
        };
        let (shape, energy) = integrate_shape(robot, cfg, &layout, max_step, &twist);
        out.push(Equilibrium {
            model: ModelKind::TransmissionTorsion,
            method: Method::Minimization,
            tip_angles: psi_c.clone(),
            base_twist_rate: (0..n).map(|i| if d[i] > 1e-12 { (psi_c[i] - cfg.alpha[i]) / d[i] } else { 0.0 }).collect(),
            shape,
            energy,
            stability: Stability { stable: min_eig > 0.0, measure: min_eig, min_measure: min_eig },
            convergence: Convergence { converged: true, residual: gnorm, iterations: it },
            jacobian: Vec::new(),
        });
    }
    out.sort_by(|a, b| a.energy.partial_cmp(&b.energy).unwrap());
    if out.is_empty() {
        let mut e = super::bending::solve(robot, cfg, max_step)?;
        e.model = ModelKind::TransmissionTorsion;
        e.convergence = Convergence { converged: false, residual: f64::NAN, iterations: 100 };
        e.stability = Stability { stable: false, measure: f64::NAN, min_measure: f64::NAN };
        out.push(e);
    }
    Ok(out)
}
