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
//!   trigonometric function: cos θ̃ = sn² − cn², sin θ̃ = −2 sn cn) at the three Gauss nodes of
//!   each step, where they come from the addition theorems. The frame is carried base → tip by
//!   the sixth-order Magnus method on se(3) (`math::magnus`: one exponential per step, the
//!   rotation stays a rotation) and the energy by the same nodes' Gauss quadrature. On the
//!   paper's robot its tip error at a given step is about 25× smaller than RK6's (1e-9 m in 4
//!   steps instead of 7), each step three evaluations instead of seven stages.
//! - **Stability.** The Jacobi field J'' = (A/2) cos θ̃ J, J(L) = 1, J'(L) = 0, is carried
//!   tip → base by the same Magnus method on 2 × 2 matrices: dh/dθ_L = J(0) − L_eff J'(0) (the
//!   paper's fold test) and min J > 0 at the step ends of the link (no conjugate point).

use super::closed_form::ClosedForm;
use super::shooting::TipPose;
use crate::equilibrium::{Convergence, Stability};
use crate::math::elliptic::{add, jacobi, Jacobi, JacobiSteps};
use crate::math::magnus::{magnus6, se3_bracket, se3_exp, sl2_bracket, sl2_exp, GAUSS_NODES, GAUSS_WEIGHTS};
use crate::math::roots::brent;
use crate::math::runge_kutta::steps_for;
use crate::section::{sections, transmission_energy, Section};
use crate::tolerance::{CLOSED_FORM_RESIDUAL, TIP_ROOT_XTOL};
use nalgebra::{Matrix3, SVector, Vector2, Vector3};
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

/// The pendulum on the link for one tip value: (cos θ̃, sin θ̃, θ̃') at the Gauss nodes of every
/// step (t ascending, [`GAUSS_NODES`] within a step), θ̃(0) and θ̃'(0) \[rad, rad/m\].
struct LinkNodes {
    nodes: Vec<[f64; 3]>,
    theta0: f64,
    rate0: f64,
    rate_l: f64,
}

/// The link's section: what turns (cos θ̃, sin θ̃, θ̃') into the backbone curvature and the energy
/// density (and cos θ̃ into the Jacobi field's coefficient (A/2) cos θ̃).
struct LinkRates {
    /// u*₁, u*₂ in their material frames [1/m].
    u1: Vector2<f64>,
    u2: Vector2<f64>,
    /// w_i = EI_i / ΣEI, EI_i [N·m²], ψ₁' and ψ₂' per unit θ̃' (−GJ₂/ΣGJ, GJ₁/ΣGJ), GJ_i, A/2.
    w: [f64; 2],
    ei: [f64; 2],
    c: [f64; 2],
    gj: [f64; 2],
    half_a: f64,
    /// cos δ, sin δ (ψ₂ − ψ₁ = θ̃ − δ).
    delta: (f64, f64),
}

impl LinkRates {
    /// At one node: the backbone curvature in tube 1's material frame [1/m] and the
    /// stored-energy density [J/m].
    fn at(&self, &[ct, st, dth]: &[f64; 3]) -> (Vector3<f64>, f64) {
        let (cd, sd) = self.delta;
        let (c, s) = (ct * cd + st * sd, st * cd - ct * sd);
        // Tube 2's precurvature and the backbone curvature in tube 1's material frame.
        let z2 = Vector2::new(c * self.u2.x - s * self.u2.y, s * self.u2.x + c * self.u2.y);
        let ubar = self.w[0] * self.u1 + self.w[1] * z2;
        let energy = 0.5 * self.ei[0] * (ubar - self.u1).norm_squared()
            + 0.5 * self.ei[1] * (ubar - z2).norm_squared()
            + 0.5 * (self.gj[0] * self.c[0] * self.c[0] + self.gj[1] * self.c[1] * self.c[1]) * dth * dth;
        (Vector3::new(ubar.x, ubar.y, self.c[0] * dth), energy)
    }
}

fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = libm::sincos(a);
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

impl ClosedForm<'_> {
    /// Every equilibrium's tip, energy and stability (no shape), sorted by energy (ties by θ_L, as
    /// [`ClosedForm::equilibria`]); the link is
    /// integrated with sixth-order Magnus steps of at most `max_step` \[m\].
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
        let nodes = (l > 0.0).then(|| self.link_nodes(theta_l, steps));
        let (th_a, dth_a) = nodes.as_ref().map_or((theta_l, 0.0), |n| (n.theta0, n.rate0));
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
                let nodes = nodes.as_ref().unwrap_or_else(|| unreachable!("a link of positive length has nodes"));
                let Link { rotation: r, translation: p, energy: e, field: j, tip_rate } =
                    self.link_pass(nodes, l / steps as f64, sec, (c1, c2));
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
                    let (r, p) = se3_exp(Vector3::new(u.x, u.y, dpsi[c]) * d, Vector3::z() * d);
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

    /// The pendulum on the link at the Gauss nodes of `steps` equal steps: sn, cn and dn at the
    /// step ends and midpoints by the addition theorems ([`JacobiSteps`] of half a step), at the
    /// outer nodes (the midpoint ∓ (√15/10) h) by one more addition.
    fn link_nodes(&self, theta_l: f64, steps: usize) -> LinkNodes {
        let h = self.link_length / steps as f64;
        let Some(sw) = self.swing(theta_l) else {
            // At rest at the bottom (θ̃ = π) or the top (θ̃ = 0) of the pendulum.
            let (st, ct) = libm::sincos(theta_l);
            return LinkNodes { nodes: vec![[ct, st, 0.0]; 3 * steps], theta0: theta_l, rate0: 0.0, rate_l: 0.0 };
        };
        let mut seq = JacobiSteps::new(sw.u_start, sw.rate * 0.5 * h, sw.m);
        let ahead = jacobi(sw.rate * (GAUSS_NODES[2] - 0.5) * h, sw.m);
        let behind = Jacobi { sn: -ahead.sn, ..ahead };
        // cos θ̃ = sn² − cn², sin θ̃ = −2 sn cn (θ̃ = π + 2πj + 2 am).
        let node = |v: Jacobi| [v.sn * v.sn - v.cn * v.cn, -2.0 * v.sn * v.cn, sw.theta(v).1];
        // (The first value is a direct evaluation, am included.)
        let mut end = seq.next_value();
        let (theta0, rate0) = sw.theta(end);
        let mut nodes = Vec::with_capacity(3 * steps);
        for _ in 0..steps {
            let mid = seq.next_value();
            nodes.extend([node(add(&mid, &behind, sw.m)), node(mid), node(add(&mid, &ahead, sw.m))]);
            end = seq.next_value();
        }
        LinkNodes { nodes, theta0, rate0, rate_l: sw.theta(end).1 }
    }

    /// The link in tube 1's material frame: its rotation and translation from the link start
    /// (sixth-order Magnus on se(3), base → tip), energy (Gauss quadrature), the Jacobi field
    /// J'' = (A/2) cos θ̃ J from J(L) = 1, J'(L) = 0 (Magnus on 2 × 2, tip → base) with its
    /// minimum at the step ends, and θ̃'(L); steps of `h` \[m\].
    fn link_pass(&self, link: &LinkNodes, h: f64, sec: &Section, (c1, c2): (f64, f64)) -> Link {
        let (sd, cd) = libm::sincos(self.delta);
        let rates = LinkRates {
            u1: sec.precurvature[0],
            u2: sec.precurvature[1],
            w: [sec.weight[0], sec.weight[1]],
            ei: [sec.ei[0], sec.ei[1]],
            c: [-c2, c1],
            gj: [sec.gj[0], sec.gj[1]],
            half_a: 0.5 * self.a,
            delta: (cd, sd),
        };
        let (mut rot, mut pos, mut energy) = (Matrix3::identity(), Vector3::zeros(), 0.0);
        for step in link.nodes.chunks_exact(3) {
            let at: [(Vector3<f64>, f64); 3] = [0, 1, 2].map(|i| rates.at(&step[i]));
            // The frame moves with body curvature u and unit speed along its z axis: g' = g ξ.
            let twist = at.map(|(u, _)| SVector::<f64, 6>::new(u.x, u.y, u.z, 0.0, 0.0, 1.0));
            let o = magnus6(twist, h, |x, y| -se3_bracket(x, y));
            let (r, p) = se3_exp(o.fixed_rows::<3>(0).into(), o.fixed_rows::<3>(3).into());
            pos += rot * p;
            rot *= r;
            energy += h * (0..3).map(|i| GAUSS_WEIGHTS[i] * at[i].1).sum::<f64>();
        }
        // (J, J')' = [[0, 1], [(A/2) cos θ̃, 0]] (J, J'), from the tip: the nodes in reverse.
        let (mut j, mut dj, mut min_j) = (1.0, 0.0, 1.0f64);
        for step in link.nodes.chunks_exact(3).rev() {
            let m = [2, 1, 0].map(|i| SVector::<f64, 3>::new(0.0, 1.0, rates.half_a * step[i][0]));
            let e = sl2_exp(&magnus6(m, -h, sl2_bracket));
            (j, dj) = (e[0][0] * j + e[0][1] * dj, e[1][0] * j + e[1][1] * dj);
            min_j = min_j.min(j);
        }
        Link { rotation: rot, translation: pos, energy, field: (j, dj, min_j), tip_rate: link.rate_l }
    }
}
