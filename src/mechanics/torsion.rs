//! The paper's bending-and-torsion model for any number of tubes, solved numerically.
//!
//! Method (`model.md`, "integrate from the tips"): guess every tube's angle at its own tip
//! (ψ_i' = 0 there: no torque at a free end), integrate the torsion equations towards the plate
//! with RK4 on a grid that has a node at every section boundary, read the actuator angles
//! α_i = ψ_i(0) + β_i ψ_i'(0) off the straight transmissions, and Newton on the tip angles.
//! The variational equations are integrated alongside, so the Jacobian ∂α/∂ψ_tip is exact for
//! the discretisation. The same pass integrates R' = R û, p' = R e_z from R(L) = I; the shape is
//! then re-based so that R(0) = I, p(0) = 0 (the equations are left-invariant).
//!
//! Stability: the Jacobi field matrix V(s) = ∂ψ(s)/∂ψ_tip starts at I at the tips; an
//! equilibrium is a strict energy minimum iff det V stays positive all the way to the actuators
//! (no conjugate point), which ends at det ∂α/∂ψ_tip. Both are reported.

use super::config::{Configuration, Layout};
use super::equilibrium::{Convergence, Equilibrium, Method, ModelKind, Stability};
use super::kinematics::{section_mechanics, steps_for, transmission_energy, SectionMech, Shape, MAX_TUBES};

/// Newton iterations allowed per start of the equilibrium search.
pub const SEARCH_ITERATIONS: usize = 20;

/// RK4 step of the equilibrium search before polishing [m].
pub const SEARCH_STEP: f64 = 2e-3;

/// Largest state vector of [`TorsionSolver::shoot`]: 2n + 2n² + 13 for n = MAX_TUBES.
const STATE_MAX: usize = 2 * MAX_TUBES + 2 * MAX_TUBES * MAX_TUBES + 13;

/// Offsets into the shooting state for n tubes: ψ (n), ψ' (n), V = ∂ψ/∂ψ_tip (n×n, row-major),
/// V' (n×n), stored energy (1), R (9, column-major), p (3). ψ starts at 0.
#[derive(Clone, Copy)]
struct StateLayout {
    dpsi: usize,
    v: usize,
    dv: usize,
    energy: usize,
    r: usize,
    p: usize,
}

impl StateLayout {
    const fn new(n: usize) -> StateLayout {
        let nv = n * n;
        StateLayout { dpsi: n, v: 2 * n, dv: 2 * n + nv, energy: 2 * n + 2 * nv, r: 2 * n + 2 * nv + 1, p: 2 * n + 2 * nv + 10 }
    }

    /// Entries integrated: through the energy, or through p with the shape.
    const fn dim(&self, with_shape: bool) -> usize {
        if with_shape { self.p + 3 } else { self.energy + 1 }
    }
}
use super::tube::Robot;
use crate::error::Result;
use crate::math::max_abs_diff;
use nalgebra::{DMatrix, DVector, Matrix3, Vector2, Vector3};

/// Tuning of the numerical boundary-value solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorsionSolver {
    /// Largest RK4 step along the backbone [m].
    pub max_step: f64,
    /// Newton stops when max |α(ψ_tip) − α| < `tolerance` [rad].
    pub tolerance: f64,
    /// Newton iteration limit.
    pub max_iterations: usize,
}

impl Default for TorsionSolver {
    fn default() -> Self {
        TorsionSolver { max_step: 2.5e-4, tolerance: 1e-12, max_iterations: 60 }
    }
}

/// Where to look for equilibria: a grid of relative tip-angle offsets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchRange {
    /// Grid points per 2π of relative tip angle.
    pub per_turn: usize,
    /// Half-width of the window around ψ_tip,i − ψ_tip,1 = α_i − α_1 [rad]; `None` uses the
    /// twist bound of [`twist_bound`] plus π.
    pub half_width: Option<f64>,
    /// Cap on the number of Newton starts (the grid is thinned to respect it).
    pub max_starts: usize,
}

impl Default for SearchRange {
    fn default() -> Self {
        SearchRange { per_turn: 12, half_width: None, max_starts: 1024 }
    }
}

/// An unloaded problem ready to shoot: robot, configuration, layout, segment constants.
pub struct Problem<'a> {
    /// The robot.
    pub robot: &'a Robot,
    /// The configuration.
    pub cfg: &'a Configuration,
    /// Its layout.
    pub layout: Layout,
    mech: Vec<SectionMech>,
}

impl<'a> Problem<'a> {
    /// Validates and lays out a configuration.
    pub fn new(robot: &'a Robot, cfg: &'a Configuration) -> Result<Problem<'a>> {
        cfg.validate(robot)?;
        let layout = cfg.layout(robot);
        let mech = section_mechanics(robot, &layout);
        Ok(Problem { robot, cfg, layout, mech })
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
    /// Smallest det V(s) on the way (only with `with_shape`).
    pub min_det: f64,
    /// Shape (only with `with_shape`).
    pub shape: Option<Shape>,
}

/// Bound on how far a tube's tip angle can lie from its actuator angle [rad]: torque at s is at
/// most EI_i κ_i κ_max times the curved length beyond s, so the twist is bounded by
/// (EI/GJ)_i κ_i κ_max (ℓ_i²/2 + ℓ_i D_i), ℓ_i the curved length in the robot, D_i its
/// straight length up to the curve.
pub fn twist_bound(robot: &Robot, layout: &Layout, cfg: &Configuration, i: usize) -> f64 {
    let t = &robot.tubes()[i];
    let kmax = robot.tubes().iter().map(|x| x.precurvature.abs()).fold(0.0, f64::max);
    let start = layout.curve_starts[i].max(0.0);
    let ell = (layout.tips[i] - start).max(0.0);
    let d = start - cfg.beta[i];
    t.bending_stiffness / t.torsional_stiffness * t.precurvature.abs() * kmax * (0.5 * ell * ell + ell * d)
}

impl TorsionSolver {
    /// Integrates from the tips for given tip angles.
    pub fn shoot(&self, prob: &Problem, tips: &[f64], with_shape: bool) -> Shot {
        let n = prob.robot.len();
        let StateLayout { dpsi: idp, v: iv, dv: idv, energy: ie, r: ir, p: ipos } = StateLayout::new(n);
        let ip = 0;
        let mut y = [0.0; STATE_MAX];
        y[ip..ip + n].copy_from_slice(tips);
        for i in 0..n {
            y[iv + i * n + i] = 1.0;
        }
        y[ir] = 1.0;
        y[ir + 4] = 1.0;
        y[ir + 8] = 1.0;
        // Recorded nodes (tip → base) when with_shape: (s, state, segment owning the node).
        let mut nodes: Vec<(f64, Vec<f64>, usize)> = Vec::new();
        let mut min_det = f64::INFINITY;
        macro_rules! run {
            ($($k:literal),*) => {
                match n {
                    $($k => self.integrate::<$k>(prob, &mut y, with_shape, &mut nodes, &mut min_det),)*
                    _ => unreachable!("Robot::new caps the number of tubes at MAX_TUBES"),
                }
            };
        }
        run!(1, 2, 3, 4, 5, 6, 7, 8);
        let cfg = prob.cfg;
        let alpha: Vec<f64> = (0..n).map(|i| y[ip + i] + cfg.beta[i] * y[idp + i]).collect();
        let jacobian = DMatrix::from_fn(n, n, |i, j| y[iv + i * n + j] + cfg.beta[i] * y[idv + i * n + j]);
        let psi0 = y[ip..ip + n].to_vec();
        let dpsi0 = y[idp..idp + n].to_vec();
        let energy = -y[ie] + transmission_energy(prob.robot, cfg, &dpsi0);
        let shape = with_shape.then(|| {
            // Behind the plate: tube i's Jacobi field continues linearly until its actuator.
            let lowest = cfg.beta.iter().cloned().fold(0.0, f64::min);
            for q in 1..=16 {
                let t = lowest * q as f64 / 16.0;
                let mm = DMatrix::from_fn(n, n, |i, j| {
                    y[iv + i * n + j] + t.max(cfg.beta[i]) * y[idv + i * n + j]
                });
                min_det = min_det.min(mm.determinant());
            }
            nodes.reverse();
            let r0 = Matrix3::from_column_slice(&y[ir..ir + 9]).transpose();
            let p0 = Vector3::from_column_slice(&y[ipos..ipos + 3]);
            let mut sh = Shape {
                s: Vec::with_capacity(nodes.len()),
                position: Vec::with_capacity(nodes.len()),
                frame: Vec::with_capacity(nodes.len()),
                psi: vec![Vec::with_capacity(nodes.len()); n],
                dpsi: vec![Vec::with_capacity(nodes.len()); n],
                curvature: Vec::with_capacity(nodes.len()),
                outermost: Vec::with_capacity(nodes.len()),
                tube_tips: prob.layout.tips.clone(),
            };
            for (s, yy, seg) in nodes.iter() {
                let r = Matrix3::from_column_slice(&yy[ir..ir + 9]);
                let p = Vector3::from_column_slice(&yy[ipos..ipos + 3]);
                sh.s.push(*s);
                sh.frame.push(r0 * r);
                sh.position.push(r0 * (p - p0));
                for i in 0..n {
                    sh.psi[i].push(yy[ip + i]);
                    sh.dpsi[i].push(yy[idp + i]);
                }
                sh.curvature.push(prob.mech[*seg].curvature(&yy[ip..ip + n]));
                sh.outermost.push(prob.layout.outermost(*seg));
            }
            sh
        });
        Shot { alpha, jacobian, psi0, dpsi0, energy, min_det, shape }
    }

    /// RK4 from the tips to the plate for a robot of `N` tubes (fixed sizes let the compiler
    /// unroll the state updates). Layout of `y`: ψ (N), ψ' (N), V (N×N, row-major), V' (N×N),
    /// energy (1), then R (9, column-major) and p (3), the last two only integrated `with_shape`.
    fn integrate<const N: usize>(
        &self,
        prob: &Problem,
        y: &mut [f64; STATE_MAX],
        with_shape: bool,
        nodes: &mut Vec<(f64, Vec<f64>, usize)>,
        min_det: &mut f64,
    ) {
        let nv = N * N;
        let layout = StateLayout::new(N);
        let StateLayout { dpsi: idp, v: iv, dv: idv, energy: ie, r: ir, p: ipos } = layout;
        let dim = layout.dim(with_shape);
        let (mut k1, mut k2, mut k3, mut k4, mut tmp) = ([0.0; STATE_MAX], [0.0; STATE_MAX], [0.0; STATE_MAX], [0.0; STATE_MAX], [0.0; STATE_MAX]);
        if with_shape {
            nodes.push((prob.layout.length(), y[..dim].to_vec(), prob.layout.segments.len() - 1));
            *min_det = det_small(N, &y[iv..iv + nv]);
        }
        for (k, seg) in prob.layout.segments.iter().enumerate().rev() {
            let m = &prob.mech[k];
            let mut w = [0.0; N];
            let mut kap = [Vector2::zeros(); N];
            let mut ratio = [0.0; N];
            let mut ei = [0.0; N];
            let mut gj = [0.0; N];
            let mut present = [false; N];
            for i in 0..N {
                w[i] = m.weight[i];
                kap[i] = if m.weight[i] != 0.0 { m.kappa[i] } else { Vector2::zeros() };
                ratio[i] = m.ratio[i];
                ei[i] = m.ei[i];
                gj[i] = m.gj[i];
                present[i] = m.present[i];
            }
            let rhs = |y: &[f64; STATE_MAX], dy: &mut [f64; STATE_MAX]| {
                let mut z = [Vector2::zeros(); N];
                let mut u = Vector2::zeros();
                for i in 0..N {
                    if kap[i].x != 0.0 || kap[i].y != 0.0 {
                        let (sn, cs) = y[i].sin_cos();
                        z[i] = Vector2::new(cs * kap[i].x - sn * kap[i].y, sn * kap[i].x + cs * kap[i].y);
                        u += w[i] * z[i];
                    }
                }
                let mut jac = [[0.0; N]; N];
                let mut energy = 0.0;
                for i in 0..N {
                    dy[i] = y[idp + i];
                    dy[idp + i] = ratio[i] * (u.x * z[i].y - u.y * z[i].x);
                    for q in 0..N {
                        jac[i][q] = -ratio[i] * w[q] * z[q].dot(&z[i]);
                    }
                    jac[i][i] += ratio[i] * u.dot(&z[i]);
                    if present[i] {
                        energy += 0.5 * ei[i] * (u - z[i]).norm_squared() + 0.5 * gj[i] * y[idp + i] * y[idp + i];
                    }
                }
                for q in 0..nv {
                    dy[iv + q] = y[idv + q];
                }
                for i in 0..N {
                    for j in 0..N {
                        let mut acc = 0.0;
                        for q in 0..N {
                            acc += jac[i][q] * y[iv + q * N + j];
                        }
                        dy[idv + i * N + j] = acc;
                    }
                }
                dy[ie] = energy;
                if with_shape {
                    // R' = R û with û = hat(u_x, u_y, 0); p' = R e_z. R is column-major in y.
                    let r = |row: usize, col: usize| y[ir + col * 3 + row];
                    for row in 0..3 {
                        // û columns: (0, 0, -u_y), (0, 0, u_x), (u_y, -u_x, 0).
                        dy[ir + row] = -u.y * r(row, 2);
                        dy[ir + 3 + row] = u.x * r(row, 2);
                        dy[ir + 6 + row] = u.y * r(row, 0) - u.x * r(row, 1);
                        dy[ipos + row] = r(row, 2);
                    }
                }
            };
            let steps = steps_for(seg.s0, seg.s1, self.max_step);
            let h = -(seg.s1 - seg.s0) / steps as f64;
            for j in 0..steps {
                rhs(y, &mut k1);
                for q in 0..dim {
                    tmp[q] = y[q] + 0.5 * h * k1[q];
                }
                rhs(&tmp, &mut k2);
                for q in 0..dim {
                    tmp[q] = y[q] + 0.5 * h * k2[q];
                }
                rhs(&tmp, &mut k3);
                for q in 0..dim {
                    tmp[q] = y[q] + h * k3[q];
                }
                rhs(&tmp, &mut k4);
                for q in 0..dim {
                    y[q] += h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q]);
                }
                if with_shape {
                    // A node belongs to the stretch that ends at it (segment 0 for s = 0).
                    let (s, owner) = if j + 1 == steps { (seg.s0, k.saturating_sub(1)) } else { (seg.s1 + (j + 1) as f64 * h, k) };
                    *min_det = min_det.min(det_small(N, &y[iv..iv + nv]));
                    nodes.push((s, y[..dim].to_vec(), owner));
                }
            }
        }
    }

    /// Newton from a guess of the tip angles. Always returns an equilibrium; check
    /// `convergence.converged` (the caller decides what to do with an unconverged one).
    pub fn solve_from(&self, prob: &Problem, guess: &[f64]) -> Equilibrium {
        let (x, convergence, shot) = self.newton_shots(prob, guess, true, &[]);
        self.equilibrium_from(prob, &x, convergence, shot)
    }

    /// Damped Newton on α(ψ_tip) = α; returns the last iterate and its convergence report.
    pub fn newton(&self, prob: &Problem, guess: &[f64]) -> (Vec<f64>, Convergence) {
        let (x, c, _) = self.newton_shots(prob, guess, false, &[]);
        (x, c)
    }

    /// Newton with line search. With `want_shape`, steps taken inside the quadratic region
    /// (residual below 1e-5 rad) integrate the shape too, so the converging shot doubles as the
    /// shape/stability pass. Iterates that come within 1e-3 rad of one of `known` stop early
    /// (unconverged: the search already has that equilibrium). Returns the iterate, the report
    /// and the shot at the iterate.
    fn newton_shots(&self, prob: &Problem, guess: &[f64], want_shape: bool, known: &[Vec<f64>]) -> (Vec<f64>, Convergence, Shot) {
        let target = DVector::from_column_slice(&prob.cfg.alpha);
        let mut x = DVector::from_column_slice(guess);
        let mut shot = self.shoot(prob, x.as_slice(), false);
        let mut f = DVector::from_column_slice(&shot.alpha) - &target;
        let mut res = f.amax();
        let mut iterations = 0;
        while res >= self.tolerance && iterations < self.max_iterations && res.is_finite() {
            iterations += 1;
            let Some(step) = shot.jacobian.clone().lu().solve(&f) else { break };
            let mut lambda = 1.0;
            let mut accepted = false;
            for _ in 0..12 {
                let xn = &x - &step * lambda;
                let sn = self.shoot(prob, xn.as_slice(), want_shape && res < 1e-5 && lambda == 1.0);
                let fnew = DVector::from_column_slice(&sn.alpha) - &target;
                let rn = fnew.amax();
                if rn.is_finite() && rn < res {
                    x = xn;
                    shot = sn;
                    f = fnew;
                    res = rn;
                    accepted = true;
                    break;
                }
                lambda *= 0.5;
            }
            if !accepted || known.iter().any(|k| max_abs_diff(k, x.as_slice()) < 1e-3) {
                break;
            }
        }
        (x.as_slice().to_vec(), Convergence { converged: res < self.tolerance, residual: res, iterations }, shot)
    }

    /// The full equilibrium (shape, energy, stability) at tip angles `x`, with the convergence
    /// report of the Newton run that produced them.
    pub fn equilibrium(&self, prob: &Problem, x: &[f64], convergence: Convergence) -> Equilibrium {
        self.equilibrium_from(prob, x, convergence, self.shoot(prob, x, true))
    }

    /// [`Self::equilibrium`] reusing a shot at `x` if it carries the shape.
    fn equilibrium_from(&self, prob: &Problem, x: &[f64], convergence: Convergence, shot: Shot) -> Equilibrium {
        let full = if shot.shape.is_some() { shot } else { self.shoot(prob, x, true) };
        let det = full.jacobian.determinant();
        let stable = det > 0.0 && full.min_det > 0.0;
        Equilibrium {
            model: ModelKind::BendingTorsion,
            method: Method::Shooting,
            shape: full.shape.unwrap(),
            energy: full.energy,
            tip_angles: x.to_vec(),
            base_twist_rate: full.dpsi0,
            stability: Stability { stable, measure: det, min_measure: full.min_det.min(det) },
            convergence,
            jacobian: full.jacobian.transpose().as_slice().to_vec(),
        }
    }

    /// Every equilibrium found from a grid of starts (see [`SearchRange`]); converged ones only,
    /// deduplicated, sorted by energy. Unconverged starts are counted in the second value.
    pub fn equilibria(&self, prob: &Problem, range: &SearchRange) -> (Vec<Equilibrium>, usize) {
        let n = prob.robot.len();
        let cfg = prob.cfg;
        let mut axes: Vec<Vec<f64>> = Vec::new();
        let step = 2.0 * std::f64::consts::PI / range.per_turn.max(1) as f64;
        for i in 1..n {
            let w = range.half_width.unwrap_or_else(|| {
                twist_bound(prob.robot, &prob.layout, cfg, i) + twist_bound(prob.robot, &prob.layout, cfg, 0) + std::f64::consts::PI
            });
            let count = ((2.0 * w / step).ceil() as usize).max(1);
            axes.push((0..=count).map(|k| -w + 2.0 * w * k as f64 / count as f64).collect());
        }
        // Thin the grid to respect max_starts.
        let total: usize = axes.iter().map(|a| a.len()).product();
        if total > range.max_starts && n > 1 {
            let per = (range.max_starts as f64).powf(1.0 / (n - 1) as f64).floor().max(2.0) as usize;
            for a in axes.iter_mut() {
                if a.len() > per {
                    let (lo, hi) = (a[0], *a.last().unwrap());
                    *a = (0..per).map(|k| lo + (hi - lo) * k as f64 / (per - 1) as f64).collect();
                }
            }
        }
        let mut found: Vec<Equilibrium> = Vec::new();
        let mut failed = 0;
        // Starts outside every basin wander; a start in one converges within a few iterations.
        // The search runs on a coarser grid (its roots differ from the fine ones by far less
        // than the basins' size) and every distinct candidate is then polished at `max_step`.
        let search = TorsionSolver {
            max_iterations: self.max_iterations.min(SEARCH_ITERATIONS),
            max_step: self.max_step.max(SEARCH_STEP),
            tolerance: self.tolerance.max(1e-10),
        };
        let mut candidates: Vec<Vec<f64>> = Vec::new();
        let mut idx = vec![0usize; n.saturating_sub(1)];
        loop {
            let mut guess = vec![cfg.alpha[0]; n];
            for i in 1..n {
                guess[i] = cfg.alpha[0] + (cfg.alpha[i] - cfg.alpha[0]) + axes[i - 1][idx[i - 1]];
            }
            let (x, conv, _) = search.newton_shots(prob, &guess, false, &candidates);
            if candidates.iter().any(|k| max_abs_diff(k, &x) < 1e-3) {
                // Heading for a candidate already found.
            } else if !conv.converged {
                failed += 1;
            } else {
                candidates.push(x);
            }
            // Next grid point.
            let mut d = 0;
            loop {
                if d == idx.len() {
                    for c in &candidates {
                        let (x, conv) = self.newton(prob, c);
                        if !conv.converged {
                            failed += 1;
                        } else if !found.iter().any(|e| max_abs_diff(&e.tip_angles, &x) < 1e-7) {
                            found.push(self.equilibrium(prob, &x, conv));
                        }
                    }
                    found.sort_by(|a, b| a.energy.partial_cmp(&b.energy).unwrap());
                    return (found, failed);
                }
                idx[d] += 1;
                if idx[d] < axes[d].len() {
                    break;
                }
                idx[d] = 0;
                d += 1;
            }
        }
    }

    /// Tip-angle guess for a configuration from the torsionally rigid limit (ψ_tip = α).
    pub fn rigid_guess(cfg: &Configuration) -> Vec<f64> {
        cfg.alpha.clone()
    }

    /// Warm start from a previous equilibrium `eq` at actuator angles `old_alpha`, using its
    /// stored Jacobian (δψ_tip = J⁻¹ δα, no integration); shifts by δα if it has none.
    pub fn predict_from(eq: &Equilibrium, old_alpha: &[f64], new: &Configuration) -> Vec<f64> {
        let n = eq.tip_angles.len();
        let da = DVector::from_iterator(n, new.alpha.iter().zip(old_alpha).map(|(a, b)| a - b));
        let step = if eq.jacobian.len() == n * n { DMatrix::from_row_slice(n, n, &eq.jacobian).lu().solve(&da) } else { None };
        let step = step.unwrap_or(da);
        eq.tip_angles.iter().zip(step.iter()).map(|(t, d)| t + d).collect()
    }
}

/// Determinant of a row-major n×n matrix (n ≤ MAX_TUBES) by Gaussian elimination with partial
/// pivoting, without allocating.
fn det_small(n: usize, m: &[f64]) -> f64 {
    let mut a = [0.0; MAX_TUBES * MAX_TUBES];
    a[..n * n].copy_from_slice(&m[..n * n]);
    let mut det = 1.0;
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i * n + c].abs().partial_cmp(&a[j * n + c].abs()).unwrap()).unwrap();
        if a[p * n + c] == 0.0 {
            return 0.0;
        }
        if p != c {
            for k in 0..n {
                a.swap(p * n + k, c * n + k);
            }
            det = -det;
        }
        det *= a[c * n + c];
        for r in c + 1..n {
            let f = a[r * n + c] / a[c * n + c];
            for k in c..n {
                a[r * n + k] -= f * a[c * n + k];
            }
        }
    }
    det
}

