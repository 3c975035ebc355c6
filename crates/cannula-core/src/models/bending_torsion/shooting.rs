//! Integration from the tips (`model.md`, "integrate from the tips"): given every tube's angle at
//! its own tip (torsional strain q_i = ψ_i' − u*_iz = 0 there: no torque at a free end),
//! integrate the torsion equations towards the plate on a grid with a node at every section
//! boundary (Butcher's RK6 by default, RK4 on request), and read the actuator angles
//! α_i = ψ_i(0) + β_i ψ_i'(0) off the straight transmissions (where ψ' = q).
//!
//! The variational equations V' = ∂ψ'/∂ψ_tip ride along, so the Jacobian ∂α/∂ψ_tip is exact for
//! the discretisation. The passes ([`Pass`]): Newton's (twist and V only); the tip pass, which
//! adds the frame R' = R û, p' = R e_z from R(ℓ) = I (re-based so that R(0) = I, p(0) = 0: the
//! equations are left-invariant), the conjugate-point test (det V > 0 all the way to the
//! actuators) and, unless it is [`Pass::Tip`], ∂α/∂β; and the shape pass, which also records
//! every node.
//!
//! ∂α/∂β at fixed tip angles: moving actuator j by δβ_j slides tube j's whole precurvature
//! profile (tip, curve start, table) by δβ_j. Its columns (W, W') = ∂(ψ, q)/∂β_j ride along
//! from 0 at the tip: a section boundary of tube j at s_b adds the jump δβ_j (f_above − f_moved)
//! there (the right-hand side of the section above minus the one that holds there after the
//! move), and where tube j's precurvature varies inside a section the variational equations
//! gain the forcing ∂f/∂β_j = −∂f/∂σ_j. With ∂α/∂ψ_tip this is the predictor's β column and the
//! loaded model's β sensitivities use the same construction.

use super::state::{StateLayout, STATE_MAX};
use crate::backbone::frame_rates;
use crate::conjugate::min_behind_the_plate;
use crate::math::det::det_small;
use crate::math::runge_kutta::{steps_for, Butcher6, Classical4, Explicit, System, Tableau};
use crate::problem::Problem;
use crate::robot::{Segment, MAX_TUBES};
use crate::section::{torque_ratios, transmission_energy, Section, Shift};
use crate::shape::{Offsets, Shape};
use crate::tolerance::LENGTH_EPS;
use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};

/// The integrator of the shooting solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta.
    Rk4,
    /// Butcher's sixth-order, seven-stage Runge–Kutta (the default).
    #[default]
    Rk6,
}

impl Integrator {
    /// Order of accuracy.
    pub fn order(self) -> i32 {
        match self {
            Integrator::Rk4 => Classical4::ORDER,
            Integrator::Rk6 => Butcher6::ORDER,
        }
    }
}

/// Tuning of the numerical boundary-value solver of the bending-and-torsion model.
///
/// ```
/// use cannula_core::prelude::*;
///
/// let (robot, cfg) = cannula_core::catalogue::three_tube();
/// let prob = Problem::new(&robot, &cfg)?;
/// // The step for a tip within 1e-9 m of the converged answer [m].
/// let solver = ShootingSolver::default().for_accuracy(&prob, 1e-9).solver;
/// // Every equilibrium of this configuration, sorted by energy [J], and the starts that failed.
/// let (all, _failed) = solver.equilibria(&prob, &SearchRange::default());
/// let stable = all.iter().find(|e| e.stability.stable).expect("a stable equilibrium");
/// // Newton from the actuator angles α [rad] lands on a converged equilibrium too.
/// let e = solver.solve_from(&prob, &cfg.alpha);
/// assert!(e.convergence.converged && e.convergence.residual < 1e-10);
/// assert!(stable.shape.tip_position().z > 0.0); // [m], plate frame, +z along the plate's axis
/// # Ok::<(), cannula_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShootingSolver {
    /// Largest integration step along the backbone \[m\] (see [`ShootingSolver::for_accuracy`] to
    /// choose it from a tip accuracy in metres).
    pub max_step: f64,
    /// Newton stops when max |α(ψ_tip) − α| < `tolerance` \[rad\].
    pub tolerance: f64,
    /// Newton iteration limit.
    pub max_iterations: usize,
    /// The integrator.
    pub integrator: Integrator,
}

impl Default for ShootingSolver {
    /// RK6 with 1 mm steps: tips within about 1e-12 m of the converged answer on the catalogue's
    /// robots.
    fn default() -> Self {
        ShootingSolver { max_step: 1e-3, tolerance: 1e-12, max_iterations: 60, integrator: Integrator::Rk6 }
    }
}

/// What one integration from the tips computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// α(ψ_tip) and ∂α/∂ψ_tip (Newton's steps).
    Newton,
    /// Also the tip pose and the conjugate-point test.
    Tip,
    /// Also ∂α/∂β (2n² more columns: the fundamental matrix), the linearisation the predictor
    /// in α and β needs.
    TipLinearised,
    /// The tip pass with every node of the shape.
    Shape,
}

/// The tip pose of a shot, in the plate (world) frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipPose {
    /// Tip position \[m\].
    pub position: Vector3<f64>,
    /// Bishop frame at the tip (columns x, y, tangent).
    pub frame: Matrix3<f64>,
}

/// Result of one integration from the tips.
#[derive(Debug, Clone)]
pub struct Shot {
    /// Actuator angles implied by the tip angles \[rad\].
    pub(crate) alpha: Vec<f64>,
    /// ∂α/∂ψ_tip.
    pub(crate) jacobian: DMatrix<f64>,
    /// ψ_i'(0) [rad/m].
    pub(crate) dpsi0: Vec<f64>,
    /// Stored energy \[J\].
    pub(crate) energy: f64,
    /// Smallest det V(s) on the way to the actuators (tip and shape passes; NaN otherwise).
    pub(crate) min_det: f64,
    /// Tip pose (tip and shape passes).
    pub(crate) tip: Option<TipPose>,
    /// ∂α/∂β at fixed tip angles [rad/m] ([`Pass::TipLinearised`] and [`Pass::Shape`]).
    pub(crate) dalpha_dbeta: Option<DMatrix<f64>>,
    /// Shape (shape pass only).
    pub(crate) shape: Option<Shape>,
}

impl Shot {
    /// The actuator angles α_i implied by the tip angles shot from \[rad\].
    pub fn alpha(&self) -> &[f64] {
        &self.alpha
    }
}

/// A recorded node, tip → base: arc length, state, segment owning the node (the stretch that
/// ends at it; segment 0 for s = 0).
type Recorded = (f64, Vec<f64>, usize);

/// The torsion equations with their variational equations on one section, tip → base.
struct Backward<'a, const N: usize, const FRAME: bool, const RECORD: bool, const BETA: bool> {
    section: &'a Section,
    at: StateLayout,
    segment: usize,
    steps: usize,
    nodes: &'a mut Vec<Recorded>,
    min_det: &'a mut f64,
}

/// C = A·B for row-major N×N blocks of `y` at `a` (an N×N array) and `b`.
#[inline(always)]
fn times<const N: usize>(jac: &[[f64; N]; N], y: &[f64; STATE_MAX], b: usize, dy: &mut [f64; STATE_MAX], c: usize) {
    for i in 0..N {
        for j in 0..N {
            let mut v = 0.0;
            for q in 0..N {
                v += jac[i][q] * y[b + q * N + j];
            }
            dy[c + i * N + j] = v;
        }
    }
}

impl<const N: usize, const FRAME: bool, const RECORD: bool, const BETA: bool> System<STATE_MAX>
    for Backward<'_, N, FRAME, RECORD, BETA>
{
    #[inline(always)]
    fn rhs(&mut self, s: f64, y: &[f64; STATE_MAX], dy: &mut [f64; STATE_MAX]) {
        let StateLayout { dpsi: idp, v: iv, dv: idv, energy: ie, w: iw, dw: idw, r: ir, p: ipos } = self.at;
        let sec = self.section;
        let (l, shift) =
            if BETA { sec.local_and_shift::<N>(s, &y[..N]) } else { (sec.local::<N>(s, &y[..N]), Shift::none()) };
        let acc = sec.twist_acceleration(&l);
        let jac = sec.twist_jacobian(&l);
        for i in 0..N {
            dy[i] = y[idp + i] + l.twist[i];
        }
        dy[idp..idp + N].copy_from_slice(&acc);
        dy[iv..iv + N * N].copy_from_slice(&y[idv..idv + N * N]);
        times::<N>(&jac, y, iv, dy, idv);
        dy[ie] = sec.energy_density(&l, &y[idp..idp + N]);
        if FRAME {
            frame_rates(y, dy, ir, ipos, &l.u);
        }
        if BETA {
            dy[iw..iw + N * N].copy_from_slice(&y[idw..idw + N * N]);
            times::<N>(&jac, y, iw, dy, idw);
            if shift.any {
                for j in 0..N {
                    if sec.varying[j].is_some() {
                        let f = sec.twist_shift(&l, &shift, j);
                        dy[iw + j * N + j] += shift.dtwist[j];
                        for i in 0..N {
                            dy[idw + i * N + j] += f[i];
                        }
                    }
                }
            }
        }
    }

    fn node(&mut self, j: usize, s: f64, y: &[f64; STATE_MAX]) {
        if FRAME {
            *self.min_det = self.min_det.min(det_small(N, &y[self.at.v..self.at.v + N * N]));
        }
        if RECORD {
            let owner = if j + 1 == self.steps { self.segment.saturating_sub(1) } else { self.segment };
            self.nodes.push((s, y[..self.at.dim(true, false)].to_vec(), owner));
        }
    }
}

impl ShootingSolver {
    /// Integrates from the tips for given tip angles \[rad\]; see [`Pass`] for what is computed.
    pub fn shoot(&self, prob: &Problem, tips: &[f64], pass: Pass) -> Shot {
        match self.integrator {
            Integrator::Rk4 => self.shoot_with::<4, Classical4>(prob, tips, pass),
            Integrator::Rk6 => self.shoot_with::<7, Butcher6>(prob, tips, pass),
        }
    }

    fn shoot_with<const S: usize, T: Tableau<S>>(&self, prob: &Problem, tips: &[f64], pass: Pass) -> Shot {
        crate::with_tube_count!(prob.robot.len(), N => match pass {
            Pass::Newton => self.shoot_n::<N, false, false, false, S, T>(prob, tips),
            Pass::Tip => self.shoot_n::<N, true, false, false, S, T>(prob, tips),
            Pass::TipLinearised => self.shoot_n::<N, true, false, true, S, T>(prob, tips),
            Pass::Shape => self.shoot_n::<N, true, true, true, S, T>(prob, tips),
        })
    }

    fn shoot_n<
        const N: usize,
        const FRAME: bool,
        const RECORD: bool,
        const BETA: bool,
        const S: usize,
        T: Tableau<S>,
    >(
        &self,
        prob: &Problem,
        tips: &[f64],
    ) -> Shot {
        let at = StateLayout::new(N);
        let StateLayout { dpsi: idp, v: iv, dv: idv, energy: ie, r: ir, p: ipos, .. } = at;
        let nv = N * N;
        let mut y = [0.0; STATE_MAX];
        y[..N].copy_from_slice(&tips[..N]);
        for i in 0..N {
            y[iv + i * N + i] = 1.0;
        }
        (y[ir], y[ir + 4], y[ir + 8]) = (1.0, 1.0, 1.0);
        let mut nodes: Vec<Recorded> = Vec::new();
        let mut min_det = if FRAME { det_small(N, &y[iv..iv + nv]) } else { f64::NAN };
        let last = prob.layout.segments.len() - 1;
        if RECORD {
            nodes.reserve(2 + (prob.layout.length() / self.max_step) as usize + prob.layout.segments.len());
            nodes.push((prob.layout.length(), y[..at.dim(true, false)].to_vec(), last));
        }
        let mut rk = Explicit::<STATE_MAX, S, T>::default();
        for (k, seg) in prob.layout.segments.iter().enumerate().rev() {
            let above = (k < last).then_some(k + 1);
            // A stiffness step: the torque GJ q carries over (and so do its derivatives).
            let ratios = above.and_then(|a| torque_ratios::<N>(&prob.sections[a], &prob.sections[k]));
            let before = ratios.map(|_| y);
            if let Some(r) = ratios {
                for i in 0..N {
                    y[idp + i] *= r[i];
                    for j in 0..N {
                        y[idv + i * N + j] *= r[i];
                        y[at.dw + i * N + j] *= r[i];
                    }
                }
            }
            if BETA {
                let plus = before.as_ref().map(|b| (b, ratios.unwrap_or([1.0; N])));
                add_boundary_jumps::<N>(prob, (above, Some(k)), seg.s1, &mut y, plus, at);
            }
            let steps = steps_for(seg.s0, seg.s1, self.max_step);
            let mut sys = Backward::<N, FRAME, RECORD, BETA> {
                section: &prob.sections[k],
                at,
                segment: k,
                steps,
                nodes: &mut nodes,
                min_det: &mut min_det,
            };
            rk.integrate(&mut y, at.dim(FRAME, BETA), (seg.s1, seg.s0), steps, &mut sys);
        }
        if BETA {
            add_boundary_jumps::<N>(prob, (Some(0), None), 0.0, &mut y, None, at);
        }
        let cfg = prob.cfg;
        let lever = &prob.levers;
        let alpha: Vec<f64> = (0..N).map(|i| y[i] + lever[i] * y[idp + i]).collect();
        let jacobian = DMatrix::from_fn(N, N, |i, j| y[iv + i * N + j] + lever[i] * y[idv + i * N + j]);
        let dpsi0 = y[idp..idp + N].to_vec();
        let energy = -y[ie] + transmission_energy(prob.robot, cfg, &dpsi0);
        let (mut tip, mut dalpha_dbeta) = (None, None);
        if FRAME {
            // Behind the plate: tube i's Jacobi field continues linearly until its actuator.
            let mut m = [0.0; MAX_TUBES * MAX_TUBES];
            min_det = min_det.min(min_behind_the_plate(&cfg.beta, |t| {
                for i in 0..N {
                    for j in 0..N {
                        let l = prob.robot.tubes()[i].plate_lever(cfg.beta[i], t);
                        m[i * N + j] = y[iv + i * N + j] + l * y[idv + i * N + j];
                    }
                }
                det_small(N, &m)
            }));
            let r0 = Matrix3::from_column_slice(&y[ir..ir + 9]).transpose();
            let p0 = Vector3::from_column_slice(&y[ipos..ipos + 3]);
            tip = Some(TipPose { position: -(r0 * p0), frame: r0 });
            if BETA {
                dalpha_dbeta = Some(beta_columns::<N>(prob, &y, at));
            }
        }
        let shape = RECORD.then(|| assemble_shape(prob, &nodes, at));
        Shot { alpha, jacobian, dpsi0, energy, min_det, tip, dalpha_dbeta, shape }
    }
}

/// At the boundary s_b between segments `above` and `below` (`None`: beyond the distal tip, or
/// the straight transmissions behind the plate), in state `y` (just below s_b), adds to tube j's
/// β columns (W, W') the jump J f_above(y⁺) − f_moved(y) per unit δβ_j for every tube j whose
/// tip, curve start or stiffness step lies there (its other breakpoints keep u* continuous: no
/// jump); J scales q by the torque ratios where a stiffness step carried the state over
/// (`plus` = (y⁺, ratios)), else J = I and y⁺ = y. A boundary exactly at the plate moves only
/// distally: one-sided derivative.
fn add_boundary_jumps<const N: usize>(
    prob: &Problem,
    (above, below): (Option<usize>, Option<usize>),
    s_b: f64,
    y: &mut [f64; STATE_MAX],
    plus: Option<(&[f64; STATE_MAX], [f64; N])>,
    at: StateLayout,
) {
    let layout = &prob.layout;
    let at_boundary = |b: f64| (b - s_b).abs() <= LENGTH_EPS;
    // ψ' and q' of a section at s_b (none above the distal tip).
    let rates = |sec: Option<&Section>, y: &[f64; STATE_MAX]| -> ([f64; N], [f64; N]) {
        let Some(sec) = sec else { return ([0.0; N], [0.0; N]) };
        let l = sec.local::<N>(s_b, &y[..N]);
        let mut dpsi = [0.0; N];
        for i in 0..N {
            dpsi[i] = y[at.dpsi + i] + l.twist[i];
        }
        (dpsi, sec.twist_acceleration(&l))
    };
    for j in 0..N {
        if !moves_with(prob, j, at_boundary) {
            continue;
        }
        // The section just above s_b once tube j's boundary has moved past it: the section above
        // with tube j as it is below.
        let mut seg = match above {
            Some(k) => layout.segments[k].clone(),
            None => Segment {
                s0: s_b,
                s1: s_b,
                present: vec![false; N],
                curved: vec![false; N],
                precurvature: vec![Vector2::zeros(); N],
                twist: vec![0.0; N],
                varying: vec![false; N],
                stiffness: vec![(1.0, 1.0); N],
            },
        };
        match below {
            Some(k) => {
                let b = &layout.segments[k];
                (seg.present[j], seg.curved[j], seg.precurvature[j], seg.twist[j], seg.varying[j]) =
                    (b.present[j], b.curved[j], b.precurvature[j], b.twist[j], b.varying[j]);
                seg.stiffness[j] = b.stiffness[j];
            }
            None => {
                (seg.present[j], seg.curved[j], seg.precurvature[j], seg.twist[j], seg.varying[j]) =
                    (true, false, Vector2::zeros(), 0.0, false);
                let t = &prob.robot.tubes()[j];
                seg.stiffness[j] = t.stiffness_at(-prob.cfg.beta[j]);
            }
        }
        let after = Section::new(prob.robot, &prob.cfg.beta, &seg);
        let (psi_moved, q_moved) = rates(Some(&after), y);
        let (y_plus, ratio) = plus.unwrap_or((y, [1.0; N]));
        let (psi_above, mut q_above) = rates(above.map(|k| &prob.sections[k]), y_plus);
        for i in 0..N {
            q_above[i] *= ratio[i];
        }
        for i in 0..N {
            y[at.w + i * N + j] += psi_above[i] - psi_moved[i];
            y[at.dw + i * N + j] += q_above[i] - q_moved[i];
        }
    }
}

/// Tube j has a section end at the boundary `at_boundary` accepts: its tip, its curve's start
/// or a stiffness step (where the right-hand side jumps; its other breakpoints keep it continuous).
pub(crate) fn moves_with(prob: &Problem, j: usize, at_boundary: impl Fn(f64) -> bool) -> bool {
    let beta = prob.cfg.beta[j];
    at_boundary(prob.layout.tips[j])
        || at_boundary(prob.layout.curve_starts[j])
        || prob.robot.tubes()[j].stiffness_steps.iter().any(|s| at_boundary(beta + s.from))
}

/// ∂α/∂β at fixed tip angles: α_i = ψ_i(0) + β_i q_i(0), so W + β W' and the explicit q_i(0).
fn beta_columns<const N: usize>(prob: &Problem, y: &[f64; STATE_MAX], at: StateLayout) -> DMatrix<f64> {
    // dλ_i/dβ_i = 1: the plate slides along the transmission.
    let lever = &prob.levers;
    DMatrix::from_fn(N, N, |i, j| {
        let explicit = if i == j { y[at.dpsi + i] } else { 0.0 };
        y[at.w + i * N + j] + lever[i] * y[at.dw + i * N + j] + explicit
    })
}

/// The shape from nodes recorded tip → base, re-based so that R(0) = I and p(0) = 0.
fn assemble_shape(prob: &Problem, nodes: &[Recorded], at: StateLayout) -> Shape {
    let n = prob.robot.len();
    let base = &nodes[nodes.len() - 1].1;
    let to_plate = Matrix3::from_column_slice(&base[at.r..at.r + 9]).transpose();
    let p0 = Vector3::from_column_slice(&base[at.p..at.p + 3]);
    let offsets = Offsets { r: at.r, p: at.p, psi: 0, dpsi: at.dpsi };
    Shape::from_recorded(&prob.layout, n, nodes, (offsets, to_plate, p0), |k, y, seg| {
        prob.sections[seg].curvature(nodes[k].0, &y[..n])
    })
}
