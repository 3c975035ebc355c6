//! The two-tube closed form without the shape: every equilibrium's tip pose, energy and
//! stability in a few microseconds.
//!
//! - **Roots.** A snap-free design (the O(1) test of `model.md`) has a monotone h(θ_L) and one
//!   root: it is bracketed by h(x) − x being 2π-periodic (h(x₀ − 2πk) = h(x₀) − 2πk) and polished
//!   by Brent. Other designs use the full scan of [`ClosedForm::tip_roots`].
//! - **Tip.** On every segment but the doubly curved link at most one tube is curved and the
//!   twist is linear, so in that tube's material frame the curvature (w u*, ψ') is constant and
//!   the segment is an exact screw motion (Rodrigues). On the link the frame of tube 1 turns with
//!   (w₁ u*₁ + w₂ R(ψ₂ − ψ₁) u*₂, ψ₁'), which needs only sn, cn and dn of the Jacobi solution (no
//!   trigonometric function: cos θ̃ = sn² − cn², sin θ̃ = −2 sn cn), integrated tip → base with
//!   RK6 on a grid where the Jacobi functions come from the addition theorems.
//! - **Stability.** The same pass carries the Jacobi field J'' = (A/2) cos θ̃ J, J(L) = 1,
//!   J'(L) = 0: dh/dθ_L = J(0) − L_eff J'(0) (the paper's fold test) and min J > 0 on the link
//!   (no conjugate point).

use super::closed_form::ClosedForm;
use super::shooting::TipPose;
use crate::equilibrium::{Convergence, Stability};
use crate::math::elliptic::JacobiSteps;
use crate::math::roots::brent;
use crate::math::runge_kutta::{steps_for, Rk6, System};
use crate::section::{sections, transmission_energy, Section};
use crate::tolerance::{CLOSED_FORM_RESIDUAL, TIP_ROOT_XTOL};
use nalgebra::{Matrix3, Vector2, Vector3};
use std::f64::consts::PI;

/// One equilibrium of the closed form without its shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedTip {
    /// Tip value θ̃(L) of the link \[rad\].
    pub theta_l: f64,
    /// Tip pose (Bishop frame), plate frame.
    pub tip: TipPose,
    /// Stored energy \[J\], transmissions included.
    pub energy: f64,
    /// dh/dθ_L and the smallest Jacobi field on the link (stable iff both > 0).
    pub stability: Stability,
    /// |θ̃'(L)| + |h(θ_L) − Δα| \[rad\].
    pub convergence: Convergence,
}

/// What the link pass returns: its motion in tube 1's frame (rotation, translation from the link
/// start \[m\]), energy \[J\], the Jacobi field (J(0), J'(0), min J) and θ̃'(L) [rad/m].
struct Link {
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
    energy: f64,
    field: (f64, f64, f64),
    tip_rate: f64,
}

/// State on the link: Y (9, column-major), q (3), energy (1), J, J' (2).
const DIM: usize = 15;

/// Values on the link's grid (spacing h/6, t ascending): cos and sin of ψ₂ − ψ₁, θ̃', cos θ̃.
struct LinkRates<'a> {
    grid: &'a [[f64; 4]],
    spacing: f64,
    /// u*₁, u*₂ in their material frames [1/m].
    u1: Vector2<f64>,
    u2: Vector2<f64>,
    /// w_i = EI_i / ΣEI, EI_i [N·m²], ψ₁' and ψ₂' per unit θ̃' (−GJ₂/ΣGJ, GJ₁/ΣGJ), GJ_i, A/2.
    w: [f64; 2],
    ei: [f64; 2],
    c: [f64; 2],
    gj: [f64; 2],
    half_a: f64,
    min_j: f64,
}

impl System<DIM> for LinkRates<'_> {
    fn rhs(&mut self, t: f64, y: &[f64; DIM], dy: &mut [f64; DIM]) {
        // The nearest grid node (t ≥ 0 up to rounding; the cast saturates at 0).
        let g = self.grid[((t / self.spacing + 0.5) as usize).min(self.grid.len() - 1)];
        let (c, s, dth, cos_th) = (g[0], g[1], g[2], g[3]);
        // Tube 2's precurvature and the backbone curvature in tube 1's material frame.
        let z2 = Vector2::new(c * self.u2.x - s * self.u2.y, s * self.u2.x + c * self.u2.y);
        let ubar = self.w[0] * self.u1 + self.w[1] * z2;
        let u = Vector3::new(ubar.x, ubar.y, self.c[0] * dth);
        let at = |row: usize, col: usize| y[col * 3 + row];
        for row in 0..3 {
            // Y' = Y û: columns of û are (0, u_z, −u_y), (−u_z, 0, u_x), (u_y, −u_x, 0).
            dy[row] = u.z * at(row, 1) - u.y * at(row, 2);
            dy[3 + row] = -u.z * at(row, 0) + u.x * at(row, 2);
            dy[6 + row] = u.y * at(row, 0) - u.x * at(row, 1);
            dy[9 + row] = at(row, 2);
        }
        dy[12] = 0.5 * self.ei[0] * (ubar - self.u1).norm_squared()
            + 0.5 * self.ei[1] * (ubar - z2).norm_squared()
            + 0.5 * (self.gj[0] * self.c[0] * self.c[0] + self.gj[1] * self.c[1] * self.c[1]) * dth * dth;
        dy[13] = y[14];
        dy[14] = self.half_a * cos_th * y[13];
    }

    fn node(&mut self, _: usize, _: f64, y: &[f64; DIM]) {
        self.min_j = self.min_j.min(y[13]);
    }
}

/// exp(Ω̂ d) and ∫₀^d exp(Ω̂ τ) e_z dτ for a constant body rate Ω (Rodrigues).
fn screw(w: Vector3<f64>, d: f64) -> (Matrix3<f64>, Vector3<f64>) {
    let th = w.norm() * d;
    let k = w.cross_matrix();
    let k2 = k * k;
    let (a, b, c) = if th < 1e-6 {
        (d - th * th * d / 6.0, d * d / 2.0 - th * th * d * d / 24.0, d * d * d / 6.0)
    } else {
        let n2 = w.norm_squared();
        (th.sin() / w.norm(), (1.0 - th.cos()) / n2, (th - th.sin()) / (n2 * w.norm()))
    };
    let rot = Matrix3::identity() + k * a + k2 * b;
    let int = (Matrix3::identity() * d + k * b + k2 * c) * Vector3::z();
    (rot, int)
}

fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = libm::sincos(a);
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

impl ClosedForm<'_> {
    /// Every equilibrium's tip, energy and stability (no shape), sorted by energy (ties by θ_L, as
    /// [`ClosedForm::equilibria`]); the link is
    /// integrated with RK6 steps of at most `max_step` \[m\].
    pub fn tips(&self, max_step: f64) -> Vec<ClosedTip> {
        let roots = if self.is_snap_free() {
            self.unique_root().into_iter().collect()
        } else {
            self.tip_roots(super::closed_form::ROOT_SAMPLES)
        };
        let sections = sections(self.robot(), &self.cfg().beta, self.layout());
        let mut out: Vec<(f64, ClosedTip)> =
            roots.into_iter().map(|x| (x, self.tip_on(x, max_step, &sections))).collect();
        super::closed_form::by_energy(&mut out, |t| t.energy);
        out.into_iter().map(|(_, t)| t).collect()
    }

    /// The one root of a monotone h: bracketed from h(x) − x being 2π-periodic, then Brent.
    fn unique_root(&self) -> Option<f64> {
        let target = self.cfg().alpha[1] - self.cfg().alpha[0];
        if self.link_length == 0.0 {
            return Some(self.delta_alpha);
        }
        let g = |x: f64| self.input_for(x) - target;
        let x0 = self.delta_alpha;
        let g0 = g(x0);
        if g0 == 0.0 {
            return Some(x0);
        }
        // First try the bracket the slope bounds give: dh/dθ_L lies between its values at rest
        // at the bottom (cos ωL − L_eff ω sin ωL, the snap-free margin) and at the top
        // (cosh ωL + L_eff ω sinh ωL) of the pendulum; Brent checks the sign change; else the
        // bracket of the 2π-periodicity.
        let wl = (0.5 * self.a).sqrt() * self.link_length;
        let w = (0.5 * self.a).sqrt();
        let (lo, hi) = (wl.cos() - self.l_eff * w * wl.sin(), wl.cosh() + self.l_eff * w * wl.sinh());
        if lo > 0.0 {
            let (near, far) = (x0 - g0 / hi, x0 - g0 / lo);
            let pad = 1e-9 * (far - near).abs().max(1e-9);
            let (a, b) = if near < far { (near - pad, far + pad) } else { (far - pad, near + pad) };
            // Brent refuses a bracket without a sign change.
            if let Some(r) = brent(g, a, b, TIP_ROOT_XTOL, 200) {
                return Some(r.x);
            }
        }
        let shift = -g0.signum() * 2.0 * PI * (g0.abs() / (2.0 * PI)).ceil().max(1.0);
        let (a, b) = if shift < 0.0 { (x0 + shift, x0) } else { (x0, x0 + shift) };
        brent(g, a, b, TIP_ROOT_XTOL, 200).map(|r| r.x)
    }

    /// Tip, energy and stability of the equilibrium with tip value θ_L (assumed a root).
    pub fn tip_at(&self, theta_l: f64, max_step: f64) -> ClosedTip {
        self.tip_on(theta_l, max_step, &sections(self.robot(), &self.cfg().beta, self.layout()))
    }

    /// [`ClosedForm::tip_at`] with the layout's sections already built (they do not depend on θ_L).
    fn tip_on(&self, theta_l: f64, max_step: f64, sections: &[Section]) -> ClosedTip {
        let robot = self.robot();
        let cfg = self.cfg();
        let layout = self.layout();
        let t = robot.tubes();
        let (gj1, gj2) = (t[0].torsional_stiffness, t[1].torsional_stiffness);
        let (c1, c2) = (gj1 / (gj1 + gj2), gj2 / (gj1 + gj2));
        let (sa, l) = (self.link_start, self.link_length);
        let steps = if l > 0.0 { steps_for(0.0, l, max_step) } else { 1 };
        let (grid, th_a, dth_a) = if l > 0.0 {
            let (g, th0) = self.link_grid(theta_l, steps);
            let d0 = g[0][2];
            (g, th0, d0)
        } else {
            (Vec::new(), theta_l, 0.0)
        };
        let dpsi_a = [-c2 * dth_a, c1 * dth_a];
        let psi_a = [cfg.alpha[0] + dpsi_a[0] * self.transmission[0], cfg.alpha[1] + dpsi_a[1] * self.transmission[1]];
        let psi_end = [psi_a[0] - c2 * (theta_l - th_a), psi_a[1] + c1 * (theta_l - th_a)];
        // ψ and ψ' on a segment from s0 (outside the link: linear).
        let twist = |s0: f64| -> ([f64; 2], [f64; 2]) {
            if l == 0.0 || s0 < sa {
                ([cfg.alpha[0] + dpsi_a[0] * (s0 - cfg.beta[0]), cfg.alpha[1] + dpsi_a[1] * (s0 - cfg.beta[1])], dpsi_a)
            } else {
                (psi_end, [0.0, 0.0])
            }
        };
        let (mut rot, mut pos) = (Matrix3::identity(), Vector3::zeros());
        let mut energy = transmission_energy(robot, cfg, &dpsi_a);
        let mut field = (1.0f64, 0.0f64, 1.0f64); // J(0), J'(0), min J
        let mut dth_tip = 0.0;
        for (seg, sec) in layout.segments.iter().zip(sections) {
            let d = seg.s1 - seg.s0;
            let is_link =
                l > 0.0 && seg.s0 >= sa - 1e-12 && seg.s1 <= sa + l + 1e-12 && sec.ratio[0] > 0.0 && sec.ratio[1] > 0.0;
            if is_link {
                let Link { rotation: r, translation: p, energy: e, field: j, tip_rate } =
                    self.link_pass((&grid, steps), sec, (c1, c2));
                dth_tip = tip_rate;
                let base = rot * rz(psi_a[0]);
                pos += base * p;
                rot = base * r * rz(-psi_end[0]);
                energy += e;
                field = j;
                continue;
            }
            let (psi, dpsi) = twist(seg.s0);
            energy += sec.energy(seg.s0, &psi, &dpsi) * d;
            let curved =
                (0..2).find(|&i| sec.ratio[i] > 0.0 || (sec.present[i] && sec.precurvature[i] != Vector2::zeros()));
            match curved {
                Some(c) => {
                    let u = sec.weight[c] * sec.precurvature[c];
                    let (r, p) = screw(Vector3::new(u.x, u.y, dpsi[c]), d);
                    let base = rot * rz(psi[c]);
                    pos += base * p;
                    rot = base * r * rz(-(psi[c] + dpsi[c] * d));
                }
                None => pos += rot * Vector3::z() * d,
            }
        }
        let slope = field.0 - self.l_eff * field.1;
        let h = th_a - self.l_eff * dth_a - self.delta;
        let residual = dth_tip.abs() + (h - (cfg.alpha[1] - cfg.alpha[0])).abs();
        ClosedTip {
            theta_l,
            tip: TipPose { position: pos, frame: rot },
            energy,
            stability: Stability {
                stable: slope > 0.0 && field.2 > 0.0,
                measure: slope,
                min_measure: slope.min(field.2),
            },
            convergence: Convergence { converged: residual < CLOSED_FORM_RESIDUAL, residual, iterations: 0 },
        }
    }

    /// The link's grid of t = 0, h/6, …, L for `steps` RK6 steps: cos and sin of ψ₂ − ψ₁, θ̃'
    /// and cos θ̃ (see [`LinkRates`]), and θ̃(0) \[rad\].
    fn link_grid(&self, theta_l: f64, steps: usize) -> (Vec<[f64; 4]>, f64) {
        let spacing = self.link_length / (6 * steps) as f64;
        let (sd, cd) = libm::sincos(self.delta);
        let Some(sw) = self.swing(theta_l) else {
            // At rest at the bottom (θ̃ = π) or the top (θ̃ = 0) of the pendulum.
            let th = theta_l;
            return (vec![[(th - self.delta).cos(), (th - self.delta).sin(), 0.0, th.cos()]; 6 * steps + 1], th);
        };
        let mut seq = JacobiSteps::new(sw.u_start, sw.rate * spacing, sw.m);
        let mut theta0 = f64::NAN;
        let grid = (0..=6 * steps)
            .map(|_| {
                let v = seq.next_value();
                if theta0.is_nan() {
                    theta0 = sw.theta(v).0;
                }
                let (ct, st) = (v.sn * v.sn - v.cn * v.cn, -2.0 * v.sn * v.cn);
                // ψ₂ − ψ₁ = θ̃ − δ.
                [ct * cd + st * sd, st * cd - ct * sd, sw.theta(v).1, ct]
            })
            .collect();
        (grid, theta0)
    }

    /// The link in tube 1's material frame, tip → base: its rotation and translation (from the
    /// link start, in that frame), energy, (J(0), J'(0), min J) and θ̃'(L).
    fn link_pass(&self, (grid, steps): (&[[f64; 4]], usize), sec: &Section, (c1, c2): (f64, f64)) -> Link {
        let l = self.link_length;
        let spacing = l / (6 * steps) as f64;
        let mut sys = LinkRates {
            grid,
            spacing,
            u1: sec.precurvature[0],
            u2: sec.precurvature[1],
            w: [sec.weight[0], sec.weight[1]],
            ei: [sec.ei[0], sec.ei[1]],
            c: [-c2, c1],
            gj: [sec.gj[0], sec.gj[1]],
            half_a: 0.5 * self.a,
            min_j: 1.0,
        };
        let mut y = [0.0; DIM];
        (y[0], y[4], y[8]) = (1.0, 1.0, 1.0);
        y[13] = 1.0;
        Rk6::<DIM>::default().integrate(&mut y, DIM, (l, 0.0), steps, &mut sys);
        let min_j = sys.min_j;
        let y0 = Matrix3::from_column_slice(&y[0..9]);
        let r = y0.transpose();
        let p = -(r * Vector3::new(y[9], y[10], y[11]));
        Link {
            rotation: r,
            translation: p,
            energy: -y[12],
            field: (y[13], y[14], min_j),
            tip_rate: grid[grid.len() - 1][2],
        }
    }
}
