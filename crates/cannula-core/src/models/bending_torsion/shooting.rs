//! Integration from the tips (`model.md`, "integrate from the tips"): given every tube's angle at
//! its own tip (ψ_i' = 0 there: no torque at a free end), integrate the torsion equations towards
//! the plate with RK4 on a grid with a node at every section boundary, and read the actuator
//! angles α_i = ψ_i(0) + β_i ψ_i'(0) off the straight transmissions.
//!
//! The variational equations V' = ∂ψ'/∂ψ_tip ride along, so the Jacobian ∂α/∂ψ_tip is exact for
//! the discretisation. With the shape, the same pass integrates R' = R û, p' = R e_z from R(L) = I;
//! the shape is then re-based so that R(0) = I, p(0) = 0 (the equations are left-invariant).
//! V(s) also gives the conjugate-point test of stability: det V > 0 all the way to the actuators.

use super::problem::Problem;
use super::state::{StateLayout, STATE_MAX};
use crate::backbone::frame_rates;
use crate::math::det::det_small;
use crate::math::rk4::{steps_for, Rk4, System};
use crate::section::{transmission_energy, Section};
use crate::shape::{Node, Shape};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Tuning of the numerical boundary-value solver of the bending-and-torsion model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShootingSolver {
    /// Largest RK4 step along the backbone [m].
    pub max_step: f64,
    /// Newton stops when max |α(ψ_tip) − α| < `tolerance` [rad].
    pub tolerance: f64,
    /// Newton iteration limit.
    pub max_iterations: usize,
}

impl Default for ShootingSolver {
    fn default() -> Self {
        ShootingSolver { max_step: 2.5e-4, tolerance: 1e-12, max_iterations: 60 }
    }
}

/// Result of one integration from the tips.
#[derive(Debug, Clone)]
pub struct Shot {
    /// Actuator angles implied by the tip angles [rad].
    pub alpha: Vec<f64>,
    /// ∂α/∂ψ_tip.
    pub jacobian: DMatrix<f64>,
    /// ψ_i(0) [rad].
    pub psi0: Vec<f64>,
    /// ψ_i'(0) [rad/m].
    pub dpsi0: Vec<f64>,
    /// Stored energy [J].
    pub energy: f64,
    /// Smallest det V(s) on the way (only with the shape).
    pub min_det: f64,
    /// Shape (only with the shape).
    pub shape: Option<Shape>,
}

/// A recorded node, tip → base: arc length, state, segment owning the node (the stretch that
/// ends at it; segment 0 for s = 0).
type Recorded = (f64, Vec<f64>, usize);

/// The torsion equations with their variational equations on one section, tip → base.
struct Backward<'a, const N: usize, const SHAPE: bool> {
    section: &'a Section,
    at: StateLayout,
    segment: usize,
    steps: usize,
    nodes: &'a mut Vec<Recorded>,
    min_det: &'a mut f64,
}

impl<const N: usize, const SHAPE: bool> System<STATE_MAX> for Backward<'_, N, SHAPE> {
    #[inline(always)]
    fn rhs(&mut self, _s: f64, y: &[f64; STATE_MAX], dy: &mut [f64; STATE_MAX]) {
        let StateLayout { dpsi: idp, v: iv, dv: idv, energy: ie, r: ir, p: ipos } = self.at;
        let sec = self.section;
        let l = sec.local::<N>(&y[..N]);
        let acc = sec.twist_acceleration(&l);
        let jac = sec.twist_jacobian(&l);
        dy[..N].copy_from_slice(&y[idp..idp + N]);
        dy[idp..idp + N].copy_from_slice(&acc);
        dy[iv..iv + N * N].copy_from_slice(&y[idv..idv + N * N]);
        for i in 0..N {
            for j in 0..N {
                let mut v = 0.0;
                for q in 0..N {
                    v += jac[i][q] * y[iv + q * N + j];
                }
                dy[idv + i * N + j] = v;
            }
        }
        dy[ie] = sec.energy_density(&l, &y[idp..idp + N]);
        if SHAPE {
            frame_rates(y, dy, ir, ipos, &l.u);
        }
    }

    fn node(&mut self, j: usize, s: f64, y: &[f64; STATE_MAX]) {
        if SHAPE {
            let owner = if j + 1 == self.steps { self.segment.saturating_sub(1) } else { self.segment };
            *self.min_det = self.min_det.min(det_small(N, &y[self.at.v..self.at.v + N * N]));
            self.nodes.push((s, y[..self.at.dim(true)].to_vec(), owner));
        }
    }
}

impl ShootingSolver {
    /// Integrates from the tips for given tip angles [rad]; with the shape, also the backbone
    /// and the conjugate-point test.
    pub fn shoot(&self, prob: &Problem, tips: &[f64], with_shape: bool) -> Shot {
        crate::with_tube_count!(prob.robot.len(), N => if with_shape {
            self.shoot_n::<N, true>(prob, tips)
        } else {
            self.shoot_n::<N, false>(prob, tips)
        })
    }

    fn shoot_n<const N: usize, const SHAPE: bool>(&self, prob: &Problem, tips: &[f64]) -> Shot {
        let at = StateLayout::new(N);
        let StateLayout { dpsi: idp, v: iv, dv: idv, energy: ie, r: ir, .. } = at;
        let nv = N * N;
        let mut y = [0.0; STATE_MAX];
        y[..N].copy_from_slice(&tips[..N]);
        for i in 0..N {
            y[iv + i * N + i] = 1.0;
        }
        (y[ir], y[ir + 4], y[ir + 8]) = (1.0, 1.0, 1.0);
        let mut nodes: Vec<Recorded> = Vec::new();
        let mut min_det = f64::INFINITY;
        if SHAPE {
            nodes.push((prob.layout.length(), y[..at.dim(true)].to_vec(), prob.layout.segments.len() - 1));
            min_det = det_small(N, &y[iv..iv + nv]);
        }
        let mut rk = Rk4::<STATE_MAX>::default();
        for (k, seg) in prob.layout.segments.iter().enumerate().rev() {
            let steps = steps_for(seg.s0, seg.s1, self.max_step);
            let mut sys = Backward::<N, SHAPE> {
                section: &prob.sections[k],
                at,
                segment: k,
                steps,
                nodes: &mut nodes,
                min_det: &mut min_det,
            };
            rk.integrate(&mut y, at.dim(SHAPE), (seg.s1, seg.s0), steps, &mut sys);
        }
        let cfg = prob.cfg;
        let alpha: Vec<f64> = (0..N).map(|i| y[i] + cfg.beta[i] * y[idp + i]).collect();
        let jacobian = DMatrix::from_fn(N, N, |i, j| y[iv + i * N + j] + cfg.beta[i] * y[idv + i * N + j]);
        let psi0 = y[..N].to_vec();
        let dpsi0 = y[idp..idp + N].to_vec();
        let energy = -y[ie] + transmission_energy(prob.robot, cfg, &dpsi0);
        let shape = SHAPE.then(|| {
            // Behind the plate: tube i's Jacobi field continues linearly until its actuator.
            let lowest = cfg.beta.iter().cloned().fold(0.0, f64::min);
            for q in 1..=16 {
                let t = lowest * q as f64 / 16.0;
                let m = DMatrix::from_fn(N, N, |i, j| y[iv + i * N + j] + t.max(cfg.beta[i]) * y[idv + i * N + j]);
                min_det = min_det.min(m.determinant());
            }
            assemble_shape(prob, &mut nodes, at)
        });
        Shot { alpha, jacobian, psi0, dpsi0, energy, min_det, shape }
    }
}

/// The shape from nodes recorded tip → base, re-based so that R(0) = I and p(0) = 0.
fn assemble_shape(prob: &Problem, nodes: &mut [Recorded], at: StateLayout) -> Shape {
    let n = prob.robot.len();
    let (ir, ipos, idp) = (at.r, at.p, at.dpsi);
    nodes.reverse();
    let base = &nodes[0].1;
    let r0 = Matrix3::from_column_slice(&base[ir..ir + 9]).transpose();
    let p0 = Vector3::from_column_slice(&base[ipos..ipos + 3]);
    let mut shape = Shape::with_capacity(n, nodes.len(), prob.layout.tips.clone());
    for (s, y, seg) in nodes.iter() {
        let r = Matrix3::from_column_slice(&y[ir..ir + 9]);
        let p = Vector3::from_column_slice(&y[ipos..ipos + 3]);
        shape.push(Node {
            s: *s,
            position: r0 * (p - p0),
            frame: r0 * r,
            psi: &y[..n],
            dpsi: &y[idp..idp + n],
            curvature: prob.sections[*seg].curvature(&y[..n]),
            outermost: prob.layout.outermost(*seg),
        });
    }
    shape
}
