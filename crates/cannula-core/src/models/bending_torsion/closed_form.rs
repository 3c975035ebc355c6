//! The paper's closed form for two tubes (Sections II–III, `model.md`).
//!
//! On the doubly curved link (local coordinate t ∈ [0, L] from its start s_a) the relative angle
//! θ̃ = ψ_2 − ψ_1 + δ_2 − δ_1 (δ_i: precurvature direction in tube i's material frame) obeys
//! θ̃'' = (A/2) sin θ̃ with θ̃'(L) = 0. Parametrised by its tip value θ_L, the solution is the
//! Jacobi amplitude with parameter m = 2/(1 + cos θ_L) ≥ 1 (the paper's eq. 18):
//!
//! θ̃(t) = π + 2πj + 2 am(u_L − ωk(L − t) | m),  θ̃'(t) = 2ωk dn(u_L − ωk(L − t) | m),
//!
//! with ω = √(A/2), k = 1/√m = |cos(θ_L/2)|, u_L = ±k K(k²) (the turning point of am) and j the
//! winding number of θ_L about π. The straight transmissions impose
//! h(θ_L) := θ̃(0) − L_eff θ̃'(0) = Δα̃, L_eff = (GJ_1 D_2 + GJ_2 D_1)/(GJ_1 + GJ_2); every root of
//! that scalar equation is an equilibrium, and dh/dθ_L > 0 (with the Jacobi field ∂θ̃(t)/∂θ_L
//! positive along the link) marks a stable one.

use crate::backbone::integrate_shape;
use crate::equilibrium::{Convergence, Equilibrium, Stability};
use crate::error::{Error, Result};
use crate::math::elliptic::{complete_k, jacobi, jacobi_sequence, Agm};
use crate::math::roots::{all_roots, brent, brent_bracketed};
use crate::math::runge_kutta::steps_for;
use crate::models::{Method, ModelKind};
use crate::robot::{Configuration, Layout, Robot};
use crate::tolerance::{CLOSED_FORM_RESIDUAL, SAME_TIP_ROOT, TIP_ROOT_XTOL};

use std::f64::consts::PI;

/// The closed-form two-tube problem for one configuration.
///
/// ```
/// use cannula_core::prelude::*;
///
/// let (robot, cfg) = cannula_core::catalogue::cross_check();
/// let closed = ClosedForm::new(&robot, &cfg)?;
/// // Every equilibrium, the shape sampled every 0.25 mm [m].
/// let eqs = closed.equilibria(2.5e-4);
/// let tip = eqs[0].shape.tip_position(); // [m]
/// // The shooting solver agrees to 1e-9 m.
/// let numeric = ShootingSolver::default().solve_from(&Problem::new(&robot, &cfg)?, &cfg.alpha);
/// assert!((numeric.shape.tip_position() - tip).amax() < 1e-9);
/// // A design is snap-free when λ < π²/4 (its margin is positive).
/// assert!(closed.is_snap_free());
/// # Ok::<(), cannula_core::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct ClosedForm<'a> {
    /// A of eq. 14 [1/m²] (with |κ_i|).
    pub a: f64,
    /// Start of the doubly curved link \[m\].
    pub link_start: f64,
    /// Length L of the doubly curved link \[m\] (0 if the curves do not overlap).
    pub link_length: f64,
    /// Transmission lengths D_i from each actuator to the link start \[m\].
    pub transmission: [f64; 2],
    /// Effective transmission length L_eff \[m\].
    pub l_eff: f64,
    /// δ_2 − δ_1 \[rad\].
    pub delta: f64,
    /// Δα̃ = α_2 − α_1 + δ \[rad\].
    pub delta_alpha: f64,
    gj: [f64; 2],
    robot: &'a Robot,
    cfg: &'a Configuration,
    layout: Layout,
}

/// A tip value wound about the pendulum's top: θ_L = π + winding + φ_L with |φ_L| ≤ π, the
/// modulus k = |sin(φ_L/2)| and cos(φ_L/2).
struct Wound {
    winding: f64,
    phi_l: f64,
    k: f64,
    cos_half: f64,
}

impl Wound {
    /// `None` at rest at the bottom or the top (k = 0 or 1: θ̃ ≡ θ_L on the link).
    fn new(theta_l: f64) -> Option<Wound> {
        let j = ((theta_l - PI) / (2.0 * PI)).round();
        let phi_l = theta_l - PI - 2.0 * PI * j;
        let (s, cos_half) = libm::sincos(0.5 * phi_l);
        let k = s.abs();
        (k >= 1e-300 && 1.0 - k >= 1e-16).then_some(Wound { winding: 2.0 * PI * j, phi_l, k, cos_half })
    }
}

/// θ̃(t) = π + 2πj + 2 am(u(t) | m), θ̃'(t) = 2ωk dn(u(t) | m), u(t) = u_start + ωk t on the link.
#[derive(Debug, Clone, Copy)]
pub(super) struct Swing {
    /// 2πj, the winding of θ_L about π \[rad\].
    pub winding: f64,
    /// m = 1/k² ≥ 1.
    pub m: f64,
    /// ωk [1/m].
    pub rate: f64,
    /// u at the link start.
    pub u_start: f64,
}

impl Swing {
    /// θ̃ and θ̃' from the Jacobi functions at u(t) [rad, rad/m].
    pub fn theta(&self, jf: crate::math::elliptic::Jacobi) -> (f64, f64) {
        (PI + self.winding + 2.0 * jf.am, 2.0 * self.rate * jf.dn)
    }
}

/// Sorts (θ_L, equilibrium) pairs by energy; energies equal to 1e-12 (relative) keep the smaller
/// tip value θ_L first: a symmetric configuration (Δα = π on the paper's robot) has mirror-image
/// equilibria of equal energy, which rounding alone would otherwise order.
pub(super) fn by_energy<T>(items: &mut [(f64, T)], energy: impl Fn(&T) -> f64) {
    items.sort_by(|a, b| energy(&a.1).total_cmp(&energy(&b.1)));
    let tie = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
    for _ in 0..items.len() {
        let mut swapped = false;
        for k in 1..items.len() {
            if tie(energy(&items[k - 1].1), energy(&items[k].1)) && items[k].0 < items[k - 1].0 {
                items.swap(k - 1, k);
                swapped = true;
            }
        }
        if !swapped {
            break;
        }
    }
}

/// Samples per 2π of θ_L in the root scan away from the pendulum's top (closer to it, see
/// [`ClosedForm::scan_points`]). Against a scan 1024 times denser on 2400 random designs
/// (ωL 0.4–13.7, up to 45 equilibria), 8 per turn with twice the [`TOP_STEP`] lost no root: 16
/// keeps a factor 2 on both.
pub const ROOT_SAMPLES: usize = 16;

/// Step of the root scan near the pendulum's top, as a fraction of one of h's features there
/// (see [`ClosedForm::scan_points`]).
pub const TOP_STEP: f64 = 0.3;

/// How far past the last feature near the pendulum's top the root scan goes, in units of its
/// quarter period K (see [`ClosedForm::scan_points`]).
pub const TOP_MARGIN: f64 = 3.0;

/// Largest window of tip values θ_L, in turns, that the root scan may have to cover; a robot whose
/// twist can exceed it (absurd curvatures or lengths) is refused by [`ClosedForm::new`] rather than
/// scanned without bound.
pub const MAX_TWIST_TURNS: f64 = 1000.0;

/// Derivative step for dh/dθ_L and the Jacobi field \[rad\].
const FD: f64 = 1e-6;

impl<'a> ClosedForm<'a> {
    /// Sets up the closed form; needs exactly two tubes, and refuses a robot whose twist could
    /// need a root scan wider than [`MAX_TWIST_TURNS`] (|θ̃'| ≤ √(2A) on the link, so the input
    /// h(θ_L) − θ_L stays within √(2A)(L + L_eff) of δ).
    pub fn new(robot: &'a Robot, cfg: &'a Configuration) -> Result<ClosedForm<'a>> {
        if robot.len() != 2 {
            return Err(Error::NotApplicable {
                model: "closed form",
                reason: format!("needs exactly two tubes, robot has {}", robot.len()),
            });
        }
        if let Some(t) = robot.tubes().iter().find(|t| !t.is_plain_arc()) {
            return Err(Error::NotApplicable {
                model: "closed form",
                reason: format!(
                    "holds only for planar arcs of constant curvature; tube {} has a torsional precurvature, a curvature table or smoothed ends",
                    t.name
                ),
            });
        }
        cfg.validate(robot)?;
        let layout = cfg.layout(robot);
        let t = robot.tubes();
        let (ei, gj) =
            ([t[0].bending_stiffness, t[1].bending_stiffness], [t[0].torsional_stiffness, t[1].torsional_stiffness]);
        let (k1, k2) = (t[0].precurvature.abs(), t[1].precurvature.abs());
        let a = 2.0 * k1 * k2 * ei[0] * ei[1] * (gj[0] + gj[1]) / (gj[0] * gj[1] * (ei[0] + ei[1]));
        let start = layout.curve_starts[0].max(layout.curve_starts[1]).max(0.0);
        let end = layout.tips[0].min(layout.tips[1]);
        let link_length = if a > 0.0 { (end - start).max(0.0) } else { 0.0 };
        let transmission = [start - cfg.beta[0], start - cfg.beta[1]];
        let l_eff = (gj[0] * transmission[1] + gj[1] * transmission[0]) / (gj[0] + gj[1]);
        let sgn = |k: f64| if k < 0.0 { PI } else { 0.0 };
        let delta =
            (t[1].precurvature_angle + sgn(t[1].precurvature)) - (t[0].precurvature_angle + sgn(t[0].precurvature));
        let twist_turns = (2.0 * a).sqrt() * (link_length + l_eff.abs()) / PI;
        if link_length > 0.0 && (twist_turns.is_nan() || twist_turns > MAX_TWIST_TURNS) {
            return Err(Error::NotApplicable {
                model: "closed form",
                reason: format!(
                    "the twist on the doubly curved link can reach {twist_turns:.3e} turns (more than {MAX_TWIST_TURNS}): \
                     curvatures or lengths out of any physical range"
                ),
            });
        }
        Ok(ClosedForm {
            a,
            link_start: start,
            link_length,
            transmission,
            l_eff,
            delta,
            delta_alpha: cfg.alpha[1] - cfg.alpha[0] + delta,
            gj,
            robot,
            cfg,
            layout,
        })
    }

    /// λ = (A/2) L² of the snap-free test.
    pub fn lambda(&self) -> f64 {
        0.5 * self.a * self.link_length * self.link_length
    }

    /// b = L_eff / L of the snap-free test (∞ for an empty link).
    pub fn b(&self) -> f64 {
        self.l_eff / self.link_length
    }

    /// Snap-free margin cos √λ − b √λ sin √λ (> 0 with √λ < π/2 ⇔ no snap for any Δα).
    pub fn snap_free_margin(&self) -> f64 {
        let r = self.lambda().sqrt();
        if r >= PI / 2.0 {
            return (PI / 2.0 - r).min(r.cos() - self.b() * r * r.sin());
        }
        r.cos() - self.l_eff / self.link_length * r * r.sin()
    }

    /// The design test of `model.md`: √λ tan √λ < 1/b with √λ < π/2.
    pub fn is_snap_free(&self) -> bool {
        self.link_length == 0.0 || self.snap_free_margin() > 0.0
    }

    /// The link's pendulum for tip value θ_L: `None` at rest at the bottom (θ̃ = π) or the top
    /// (θ̃ = 0), where θ̃ ≡ θ_L.
    pub(super) fn swing(&self, theta_l: f64) -> Option<Swing> {
        let Wound { winding, phi_l, k, .. } = Wound::new(theta_l)?;
        let omega = (0.5 * self.a).sqrt();
        let u_l = phi_l.signum() * k * complete_k(k * k);
        Some(Swing { winding, m: 1.0 / (k * k), rate: omega * k, u_start: u_l - omega * k * self.link_length })
    }

    /// θ̃(t) and θ̃'(t) on the link for tip value θ_L (t from the link start) [rad, rad/m].
    pub fn theta_at(&self, theta_l: f64, t: f64) -> (f64, f64) {
        match self.swing(theta_l).filter(|_| self.link_length > 0.0) {
            None => (theta_l, 0.0),
            Some(sw) => sw.theta(jacobi(sw.u_start + sw.rate * t, sw.m)),
        }
    }

    /// θ̃ and θ̃' at t = 0, δ, 2δ, … up to the link length (inclusive), via [`jacobi_sequence`].
    pub fn theta_grid(&self, theta_l: f64, delta: f64) -> Vec<(f64, f64)> {
        let n = (self.link_length / delta).round() as usize;
        match self.swing(theta_l) {
            None => vec![(theta_l, 0.0); n + 1],
            Some(sw) => {
                jacobi_sequence(sw.u_start, sw.rate * delta, n, sw.m).into_iter().map(|jf| sw.theta(jf)).collect()
            }
        }
    }

    /// θ̃(0) and θ̃'(0) for tip value θ_L [rad, rad/m], from one AGM sequence: in the
    /// reciprocal-modulus functions of parameter k² (DLMF 22.17), the link start lies at
    /// σK(k²) − ωL (σ = sign of θ_L − π − 2πj), and K comes from the same sequence.
    pub fn theta_base(&self, theta_l: f64) -> (f64, f64) {
        if self.link_length == 0.0 {
            return (theta_l, 0.0);
        }
        let Some(Wound { winding, phi_l, k, cos_half }) = Wound::new(theta_l) else {
            return (theta_l, 0.0);
        };
        // m_c = 1 − k² = cos²(φ_L/2), without the cancellation near the top.
        let agm = Agm::new(cos_half * cos_half);
        let omega = (0.5 * self.a).sqrt();
        let (sn, cn, dn) = agm.sncndn(phi_l.signum() * agm.complete_k() - omega * self.link_length);
        // am = atan(k sn / dn) ∈ (−π/2, π/2): dn > 0 for a parameter below 1.
        (PI + winding + 2.0 * (k * sn / dn).atan(), 2.0 * omega * k * cn)
    }

    /// h(θ_L) − δ: the input difference α_2 − α_1 that holds tip value θ_L in equilibrium.
    pub fn input_for(&self, theta_l: f64) -> f64 {
        let (th0, dth0) = self.theta_base(theta_l);
        th0 - self.l_eff * dth0 - self.delta
    }

    /// Smallest Jacobi field ∂θ̃(t)/∂θ_L on the link (64 intervals).
    fn jacobi_field_min(&self, theta_l: f64) -> f64 {
        let delta = self.link_length / 64.0;
        let (a, b) = (self.theta_grid(theta_l + FD, delta), self.theta_grid(theta_l - FD, delta));
        a.iter().zip(&b).map(|(p, q)| (p.0 - q.0) / (2.0 * FD)).fold(f64::INFINITY, f64::min)
    }

    /// dh/dθ_L: > 0 on the stable branch [–].
    pub fn slope(&self, theta_l: f64) -> f64 {
        (self.input_for(theta_l + FD) - self.input_for(theta_l - FD)) / (2.0 * FD)
    }

    /// Sample points of the root scan on half a period, x ∈ [0, π] ascending (x = 0: the
    /// pendulum's top, x = π: its bottom), from 0 to π: at most 2π/`per_turn` apart, and near
    /// the top where h's features shrink like e^(−ωL), geometric: the pendulum's quarter
    /// period K(k) ≈ ln(8/x) there, and h changes by one feature where ωL/K passes an integer,
    /// so the step is x ln(8/x)·[`TOP_STEP`]/ωL (a fixed fraction of a feature), down to
    /// 8e^(−ωL − [`TOP_MARGIN`]), where the pendulum no longer leaves the top (h is linear in x
    /// below it), or 1e-15 rad (h is evaluated through x − π, which resolves no finer).
    pub fn scan_points(&self, per_turn: usize) -> Vec<f64> {
        let n = 2 * (per_turn / 2).max(8);
        let uniform = 2.0 * PI / n as f64;
        let wl = (0.5 * self.a).sqrt() * self.link_length;
        let mut x = (8.0 * (-(wl + TOP_MARGIN)).exp()).max(1e-15);
        let mut xs = Vec::with_capacity(n / 2 + 2 + (wl / TOP_STEP * (wl + TOP_MARGIN).ln().max(1.0)) as usize);
        xs.push(0.0);
        // x max(ln(8/x), 1) increases on (0, π]: once the feature step reaches the uniform one,
        // it stays above it (and needs no logarithm).
        let feature = |x: f64| x * (8.0 / x).ln().max(1.0) * TOP_STEP / wl.max(1e-300);
        let mut near_top = true;
        // (Not within rounding of π, which closes the list.)
        while x < PI - 1e-9 {
            xs.push(x);
            let step = if near_top { feature(x).min(uniform) } else { uniform };
            near_top &= step < uniform;
            x += step;
        }
        xs.push(PI);
        xs
    }

    /// Every tip value θ_L with h(θ_L) = Δα̃ (sorted). P(x) = h(x) − x is 2π-periodic and odd
    /// about π (P(2π − x) = −P(x): the pendulum from rest at π − φ mirrors the one from π + φ),
    /// so P is evaluated at the [`ClosedForm::scan_points`] of half a period only, and those
    /// samples serve the whole window where roots can lie (x = Δα − P(x): P's range, widened
    /// by its largest change between samples and a fixed margin, bounds it). Each sign change
    /// is polished by Brent to 1e-14 rad. Root pairs closer than the sample spacing are caught
    /// too: at a local extremum of the samples that could reach the target — the parabola
    /// through its three samples comes within a factor 4 of it, or the steeper of the two
    /// secants, held over the wider spacing, reaches it (a V-shaped extremum) — the extremum of
    /// h is located (Brent on dh/dθ_L) and, if h crosses the target there, both roots are
    /// polished.
    pub fn tip_roots(&self, per_turn: usize) -> Vec<f64> {
        if self.link_length == 0.0 {
            return vec![self.delta_alpha];
        }
        let target = self.cfg.alpha[1] - self.cfg.alpha[0];
        let g = |x: f64| self.input_for(x) - target;
        // One period, x ∈ [0, 2π): P at the half period's points and their mirror images,
        // then p = P − δ.
        let half = self.scan_points(per_turn);
        let m = half.len() - 1;
        let p_half: Vec<f64> = half.iter().map(|&x| self.input_for(x) + self.delta - x).collect();
        let period: Vec<(f64, f64)> = (0..2 * m)
            .map(|q| if q <= m { (half[q], p_half[q]) } else { (2.0 * PI - half[2 * m - q], -p_half[2 * m - q]) })
            .map(|(x, p)| (x, p - self.delta))
            .collect();
        let jump = period
            .windows(2)
            .map(|w| (w[1].1 - w[0].1).abs())
            .fold((period[0].1 - period[2 * m - 1].1).abs(), f64::max);
        let lo = period.iter().map(|v| v.1).fold(f64::INFINITY, f64::min) - jump;
        let hi = period.iter().map(|v| v.1).fold(f64::NEG_INFINITY, f64::max) + jump;
        let (wa, wb) = (target - hi - 0.1, target - lo + 0.1);
        if !(wa.is_finite() && wb.is_finite()) {
            // h is not finite anywhere on the samples: nothing to bracket (and no end to a scan).
            return Vec::new();
        }
        let mut roots: Vec<f64> = Vec::new();
        // (Brent from a bracket of samples (x, g) already evaluated.)
        let polish = |l: (f64, f64), r: (f64, f64), roots: &mut Vec<f64>| {
            if let Some(z) = brent_bracketed(g, l, r, TIP_ROOT_XTOL, 200) {
                roots.push(z.x);
            }
        };
        // A sign change between consecutive samples (x, g) a and b.
        let crossing = |(xa, ga): (f64, f64), (xb, gb): (f64, f64), roots: &mut Vec<f64>| {
            if ga == 0.0 {
                roots.push(xa);
            } else if ga * gb < 0.0 {
                let found = roots.len();
                polish((xa, ga), (xb, gb), roots);
                if roots.len() == found {
                    // The samples' signs come from the mirrored period, Brent's from direct
                    // evaluations: they disagree only for a root within rounding of a sample.
                    roots.push(if ga.abs() < gb.abs() { xa } else { xb });
                }
            }
        };
        // A local extremum at the middle of three samples with no sign change around it: two
        // hidden roots?
        let hidden_pair = |(x0, g0): (f64, f64), (x1, g1): (f64, f64), (x2, g2): (f64, f64), roots: &mut Vec<f64>| {
            let extremum = (g1 - g0) * (g2 - g1) < 0.0;
            let no_crossing = g0 * g1 > 0.0 && g1 * g2 > 0.0;
            if !(extremum && no_crossing) {
                return;
            }
            // The parabola through the three samples, g₁ + b (x − x₁) + c (x − x₁)², has its
            // vertex b²/(4|c|) beyond the middle sample. Near the pendulum's top h's extrema can
            // be V-shaped, far deeper than the parabola, so the steeper secant held over the
            // wider spacing bounds the depth too. An extremum that cannot come near the target
            // by either needs no search.
            let (d0, d1) = (x1 - x0, x2 - x1);
            let (f0, f1) = ((g1 - g0) / d0, (g2 - g1) / d1);
            let c = (f1 - f0) / (d0 + d1);
            let b = (f0 * d1 + f1 * d0) / (d0 + d1);
            let beyond = b * b / (4.0 * c.abs());
            let v_shaped = f0.abs().max(f1.abs()) * d0.max(d1);
            if 4.0 * beyond < g1.abs() && v_shaped < g1.abs() {
                return;
            }
            if let Some(ex) = brent(|x| self.slope(x), x0, x2, 1e-13, 200) {
                let gx = g(ex.x);
                if gx * g1 < 0.0 {
                    polish((x0, g0), (ex.x, gx), roots);
                    polish((ex.x, gx), (x2, g2), roots);
                }
            }
        };
        // The samples in ascending x, from a turn's start at or below wa to the first at or
        // above wb, two behind kept.
        let (mut before, mut last) = (None, None::<(f64, f64)>);
        let mut turn = (wa / (2.0 * PI)).floor();
        'scan: loop {
            let base = 2.0 * PI * turn;
            for &(xq, pq) in &period {
                let x = base + xq;
                let here = (x, pq + x - target);
                if let Some(b) = last {
                    crossing(b, here, &mut roots);
                    if let Some(a) = before {
                        hidden_pair(a, b, here, &mut roots);
                    }
                }
                (before, last) = (last, Some(here));
                if x >= wb {
                    break 'scan;
                }
            }
            turn += 1.0;
        }
        roots.sort_by(f64::total_cmp);
        roots.dedup_by(|x, y| (*x - *y).abs() < SAME_TIP_ROOT);
        roots
    }

    /// Fold points of the branch diagram: (θ_L, α_2 − α_1) where dh/dθ_L = 0, over one period
    /// of θ_L starting at `from`.
    pub fn folds(&self, from: f64, per_turn: usize) -> Vec<(f64, f64)> {
        if self.link_length == 0.0 {
            return Vec::new();
        }
        all_roots(|x| self.slope(x), from, from + 2.0 * PI, per_turn, 1e-12)
            .into_iter()
            .map(|r| (r.x, self.input_for(r.x)))
            .collect()
    }

    /// Every equilibrium, with shapes integrated at `max_step` \[m\], sorted by energy; of
    /// energies equal to 1e-12 (relative), the smaller tip value θ_L first (mirror images).
    pub fn equilibria(&self, max_step: f64) -> Vec<Equilibrium> {
        let mut out: Vec<(f64, Equilibrium)> =
            self.tip_roots(ROOT_SAMPLES).into_iter().map(|x| (x, self.equilibrium(x, max_step))).collect();
        by_energy(&mut out, |e| e.energy);
        out.into_iter().map(|(_, e)| e).collect()
    }

    /// Polishes a root with Brent near `theta_l` (used by continuation) and builds the shape.
    pub fn equilibrium_near(&self, theta_l: f64, max_step: f64) -> Option<Equilibrium> {
        let target = self.cfg.alpha[1] - self.cfg.alpha[0];
        let f = |x: f64| self.input_for(x) - target;
        let w = 0.05;
        brent(f, theta_l - w, theta_l + w, TIP_ROOT_XTOL, 200).map(|r| self.equilibrium(r.x, max_step))
    }

    /// The equilibrium with tip value θ_L (assumed a root), shape included.
    pub fn equilibrium(&self, theta_l: f64, max_step: f64) -> Equilibrium {
        let (gj1, gj2) = (self.gj[0], self.gj[1]);
        let sum = gj1 + gj2;
        let (th_a, dth_a) = self.theta_at(theta_l, 0.0);
        let dpsi_a = [-gj2 / sum * dth_a, gj1 / sum * dth_a];
        let psi_a = [
            self.cfg.alpha[0] + dpsi_a[0] * self.transmission[0],
            self.cfg.alpha[1] + dpsi_a[1] * self.transmission[1],
        ];
        let (sa, l) = (self.link_start, self.link_length);
        let cfg = &self.cfg;
        // θ̃ on the RK4 half-step grid of the link (the link is one segment of the layout), by
        // the addition theorems; other arguments fall back to a direct evaluation.
        let half = 0.5 * l / steps_for(sa, sa + l, max_step) as f64;
        let table = if l > 0.0 { self.theta_grid(theta_l, half) } else { Vec::new() };
        let theta = |t: f64| -> (f64, f64) {
            let j = (t / half).round();
            if (t - j * half).abs() < 1e-12 * l.max(1e-3) && (j as usize) < table.len() {
                table[j as usize]
            } else {
                self.theta_at(theta_l, t)
            }
        };
        let twist = |_seg: usize, s: f64, psi: &mut [f64], dpsi: &mut [f64]| {
            if s <= sa || l == 0.0 {
                for i in 0..2 {
                    psi[i] = cfg.alpha[i] + dpsi_a[i] * (s - cfg.beta[i]);
                    dpsi[i] = dpsi_a[i];
                }
            } else {
                let t = (s - sa).min(l);
                let (th, dth) = theta(t);
                let inside = s < sa + l;
                psi[0] = psi_a[0] - gj2 / sum * (th - th_a);
                psi[1] = psi_a[1] + gj1 / sum * (th - th_a);
                dpsi[0] = if inside { -gj2 / sum * dth } else { 0.0 };
                dpsi[1] = if inside { gj1 / sum * dth } else { 0.0 };
            }
        };
        let (shape, energy) = integrate_shape(self.robot, cfg, &self.layout, max_step, &twist);
        let slope = self.slope(theta_l);
        let min_field = if l > 0.0 { self.jacobi_field_min(theta_l) } else { 1.0 };
        let residual =
            self.theta_at(theta_l, l).1.abs() + (self.input_for(theta_l) - (cfg.alpha[1] - cfg.alpha[0])).abs();
        let tip_angles = (0..2).map(|i| shape.tube_tip_angle(i)).collect();
        Equilibrium {
            model: ModelKind::BendingTorsion,
            method: Method::ClosedForm,
            base_twist_rate: vec![dpsi_a[0], dpsi_a[1]],
            tip_angles,
            energy,
            stability: Stability {
                stable: slope > 0.0 && min_field > 0.0,
                measure: slope,
                min_measure: slope.min(min_field),
            },
            convergence: Convergence { converged: residual < CLOSED_FORM_RESIDUAL, residual, iterations: 0 },
            dalpha_dtip: Vec::new(),
            dalpha_dbeta: Vec::new(),
            shape,
        }
    }

    /// The configuration this problem was built for.
    pub fn cfg(&self) -> &Configuration {
        self.cfg
    }

    /// Its layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The robot this problem was built for.
    pub fn robot(&self) -> &Robot {
        self.robot
    }
}
