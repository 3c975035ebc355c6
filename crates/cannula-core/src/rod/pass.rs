//! The driver of the rod pass: the tip conditions, the sections from the tip to the plate with
//! their boundaries, the conjugate-point test, and what the pass leaves at the plate.

use super::jumps::{add_beta_jumps, carry_torque, Boundary};
use super::rates::{columns, relative_rotation, v3, Piece, SectionLoad};
use super::slots::{within, Slots};
use crate::conjugate::min_behind_the_plate;
use crate::math::det::{det_in_place, MAX_ORDER};
use crate::math::rotation::{Exact, Nearby};
use crate::math::runge_kutta::{steps_for, Explicit, System, Tableau};
use crate::models::loaded::Loads;
use crate::problem::Problem;
use crate::robot::MAX_TUBES;
use crate::section::{torque_ratios, transmission_energy};
use crate::shape::{Offsets, Shape};
use nalgebra::{DMatrix, Matrix3, Vector3};
use std::marker::PhantomData;

/// What one rod pass computes, fixed at compile time.
pub(crate) trait Computes {
    /// External loads: n and m in the state, the tip frame among Newton's unknowns.
    const LOADED: bool;
    /// The frame R, p (always with loads).
    const FRAME: bool;
    /// The conjugate-point test along the backbone and behind the plate.
    const STABILITY: bool;
    /// Every node of the shape.
    const RECORD: bool;
    /// The β columns (after Newton's).
    const SENSITIVITY: bool;
    /// With loads and sensitivities: the tip force and tip moment columns after the β ones
    /// (the compliance).
    const COMPLIANCE: bool;
    /// Newton's columns; without them the pass carries the state alone (a chord step's
    /// residual).
    const NEWTON: bool = true;
}

/// The [`Computes`] of a residual alone: the state, no tangent columns, no shape; the frame
/// with loads or on request (`FRAME`: the tip pose of a pass that needs no columns).
pub(crate) struct Residual<const LOADED: bool, const FRAME: bool>;

impl<const L: bool, const F: bool> Computes for Residual<L, F> {
    const LOADED: bool = L;
    const FRAME: bool = L || F;
    const STABILITY: bool = false;
    const RECORD: bool = false;
    const SENSITIVITY: bool = false;
    const COMPLIANCE: bool = false;
    const NEWTON: bool = false;
}

/// The [`Computes`] of given flags.
pub(crate) struct Options<
    const LOADED: bool,
    const FRAME: bool,
    const STABILITY: bool,
    const RECORD: bool,
    const SENSITIVITY: bool,
    const COMPLIANCE: bool,
>;

impl<const L: bool, const F: bool, const ST: bool, const R: bool, const SE: bool, const CO: bool> Computes
    for Options<L, F, ST, R, SE, CO>
{
    const LOADED: bool = L;
    const FRAME: bool = F || L;
    const STABILITY: bool = ST;
    const RECORD: bool = R;
    const SENSITIVITY: bool = SE;
    const COMPLIANCE: bool = L && SE && CO;
}

/// The conditions at the distal tip.
pub(crate) struct TipConditions<'a> {
    /// R(ℓ), world frame: the identity without loads (the pass is re-based at the plate).
    pub(crate) frame: Matrix3<f64>,
    /// ψ_i(tip_i) \[rad\].
    pub(crate) angles: &'a [f64],
    /// With loads: the loads and each section's [`SectionLoad`].
    pub(crate) loads: Option<(&'a Loads, &'a [SectionLoad])>,
}

/// The columns: with loads 3 rotations of the tip frame, then the n tip angles (Newton's
/// directions); with sensitivities then the n β, and with the compliance the tip force and tip
/// moment (3 + 3, with loads). Each plan's columns are a prefix of the next one's. Returns (first
/// tip-angle column, first β column, columns carried).
const fn column_plan(n: usize, loaded: bool, sensitivity: bool, compliance: bool) -> (usize, usize, usize) {
    let rot = if loaded { 3 } else { 0 };
    let first_beta = rot + n;
    let cols = match (sensitivity, compliance && loaded) {
        (false, _) => first_beta,
        (true, false) => first_beta + n,
        (true, true) => first_beta + n + 6,
    };
    (rot, first_beta, cols)
}

/// The column plan of `C` (no columns without Newton's).
const fn plan_of<C: Computes>(n: usize) -> (usize, usize, usize) {
    if C::NEWTON {
        column_plan(n, C::LOADED, C::SENSITIVITY, C::COMPLIANCE)
    } else {
        (0, 0, 0)
    }
}

/// Entries of the rod state a pass of `C` carries for `n` tubes: 2n + 1, its columns of 2n
/// (2n + 18 with loads), the frame (12, or 18 with n and m). The integrator's arrays have this
/// size (`integrate`'s `D`), so a pass sets up and copies no more than its own state: for three
/// loaded tubes 25 entries for a chord step, 385 with the compliance's columns.
pub(crate) const fn pass_len<C: Computes>(n: usize) -> usize {
    Slots::new(n, C::LOADED, plan_of::<C>(n).2).dim(true)
}

/// The nodes recorded tip → base, in one flat buffer: per node its arc length, the segment
/// owning it (the stretch that ends at it in ascending s; segment 0 for s = 0) and the state
/// without its columns (laid out as `Slots::new(n, loaded, 0)`, `stride` values).
#[derive(Debug, Default)]
pub(crate) struct Recorded {
    stride: usize,
    s: Vec<f64>,
    owner: Vec<usize>,
    values: Vec<f64>,
}

impl Recorded {
    /// Room for `nodes` nodes of the state layout `at`.
    fn with_capacity(nodes: usize, at: Slots) -> Recorded {
        let stride = 2 * at.n + 1 + (at.dim(true) - at.r);
        Recorded {
            stride,
            s: Vec::with_capacity(nodes),
            owner: Vec::with_capacity(nodes),
            values: Vec::with_capacity(nodes * stride),
        }
    }

    /// Records the state `y` (laid out as `at`) at arc length `s`, owned by segment `owner`.
    fn push(&mut self, s: f64, y: &[f64], at: Slots, owner: usize) {
        self.s.push(s);
        self.owner.push(owner);
        self.values.extend_from_slice(&y[..2 * at.n + 1]);
        self.values.extend_from_slice(&y[at.r..at.dim(true)]);
    }

    /// Nodes recorded.
    pub(crate) fn len(&self) -> usize {
        self.s.len()
    }

    /// Node `k`: arc length, state, owning segment.
    pub(crate) fn get(&self, k: usize) -> (f64, &[f64], usize) {
        (self.s[k], &self.values[k * self.stride..(k + 1) * self.stride], self.owner[k])
    }
}

/// One section's stretch of the pass.
struct Stretch<'a, const N: usize, C> {
    piece: Piece<'a>,
    /// Some tube's precurvature varies along the section.
    varying: bool,
    segment: usize,
    steps: usize,
    nodes: &'a mut Recorded,
    /// The sines and cosines of ψ, bridged between nearby stages (ψ is continuous along the
    /// pass).
    angles: &'a mut Nearby<N>,
    min_det: &'a mut f64,
    computes: PhantomData<C>,
}

impl<const N: usize, const D: usize, C: Computes> System<D> for Stretch<'_, N, C> {
    #[inline(always)]
    fn rhs(&mut self, s: f64, y: &[f64; D], dy: &mut [f64; D]) {
        let (_, first_beta, cols) = plan_of::<C>(N);
        let at = Slots::new(N, C::LOADED, cols);
        let slide = C::SENSITIVITY && self.varying;
        let piece = &self.piece;
        let (l, shift) = piece.local::<N>(s, y, at, (slide, C::LOADED), self.angles);
        piece.rates::<N>(&l, y, dy, (at, C::FRAME, C::LOADED));
        let shared = piece.shared(&l);
        for k in 0..cols {
            let j = k.wrapping_sub(first_beta);
            let slides = slide && j < N && piece.section.varying[j].is_some();
            piece.tangent_rates::<N>((&l, &shared), y, dy, (at, at.col(k), C::LOADED), slides.then_some((&shift, j)));
        }
    }

    fn node(&mut self, j: usize, s: f64, y: &[f64; D]) {
        let (_, _, cols) = plan_of::<C>(N);
        let at = Slots::new(N, C::LOADED, cols);
        if C::STABILITY {
            *self.min_det = self.min_det.min(conjugate_det::<N>(y, at, None));
        }
        if C::RECORD {
            let owner = if j + 1 == self.steps { self.segment.saturating_sub(1) } else { self.segment };
            self.nodes.push(s, y, at, owner);
        }
    }
}

/// det D(s) at state `y`, D = ∂(rotation of B(s) with loads, ψ(s))/∂(Newton's unknowns), D = I
/// at the tip; with `plate = Some((t, prob))` the ψ rows continue linearly behind the plate to
/// arc length t ≤ 0, each tube's row stopping at its actuator.
fn conjugate_det<const N: usize>(y: &[f64], at: Slots, plate: Option<(f64, &Problem)>) -> f64 {
    let rot = if at.loaded { 3 } else { 0 };
    let k = rot + N;
    let mut lever = [0.0; N];
    if let Some((t, prob)) = plate {
        for (i, l) in lever.iter_mut().enumerate() {
            *l = prob.robot.tubes()[i].plate_lever(prob.cfg.beta[i], t);
        }
    }
    let fill = |m: &mut [f64]| {
        let c = if at.loaded { columns(y, at.r) } else { [Vector3::zeros(); 3] };
        for col in 0..k {
            let o = at.col(col);
            if at.loaded {
                let w = relative_rotation(c, columns(y, o + within::r(N)));
                for row in 0..3 {
                    m[row * k + col] = w[row];
                }
            }
            for i in 0..N {
                m[(rot + i) * k + col] = y[o + i] + lever[i] * y[o + N + i];
            }
        }
    };
    if at.loaded {
        let mut m = [0.0; MAX_ORDER * MAX_ORDER];
        fill(&mut m);
        det_in_place(k, &mut m)
    } else {
        let mut m = [0.0; MAX_TUBES * MAX_TUBES];
        fill(&mut m);
        det_in_place(k, &mut m)
    }
}

/// Each tube's share GJ_i / Σ GJ of the tubes ending at the distal tip (0 for the others): how
/// the tip moment's axial part divides, and how their twists make the tip's roll.
pub(crate) fn distal_shares(prob: &Problem) -> Vec<f64> {
    let length = prob.layout.length();
    let gj = tip_torsional_stiffness(prob);
    let distal: Vec<usize> = (0..prob.robot.len()).filter(|&i| (prob.layout.tips[i] - length).abs() < 1e-9).collect();
    let total: f64 = distal.iter().map(|&i| gj[i]).sum();
    (0..prob.robot.len()).map(|i| if distal.contains(&i) { gj[i] / total } else { 0.0 }).collect()
}

/// GJ of each tube at its own tip [N·m²].
fn tip_torsional_stiffness(prob: &Problem) -> Vec<f64> {
    prob.robot.tubes().iter().map(|t| t.stiffness_at(t.length()).1).collect()
}

/// The loads' part of the tip conditions: n(ℓ) = F, m(ℓ) = M, GJ_i q_i = the share of M's
/// axial part for the tubes ending at the distal tip; the columns of the tip frame's rotations
/// and, with the compliance, of F and M.
fn load_the_tip<const N: usize>(prob: &Problem, y: &mut [f64], at: Slots, frame: &Matrix3<f64>, loads: &Loads) {
    let (_, first_beta, full) = column_plan(N, true, true, true);
    y[at.nf()..at.nf() + 3].copy_from_slice(loads.tip_force.as_slice());
    y[at.m()..at.m() + 3].copy_from_slice(loads.tip_moment.as_slice());
    // q_i per unit axial tip moment: share_i / GJ_i (0 for the tubes not at the distal tip).
    let (share, gj) = (distal_shares(prob), tip_torsional_stiffness(prob));
    let per_moment: Vec<f64> = (0..N).map(|i| share[i] / gj[i]).collect();
    let distal: Vec<usize> = (0..N).filter(|&i| share[i] > 0.0).collect();
    let axial = frame.column(2).dot(&loads.tip_moment);
    for &i in &distal {
        y[N + i] = axial * per_moment[i];
    }
    for k in 0..at.cols.min(3) {
        let d = frame * Vector3::ith(k, 1.0).cross_matrix();
        let o = at.col(k);
        y[o + within::r(N)..o + within::r(N) + 9].copy_from_slice(d.as_slice());
        // The axial tip moment's share moves with the tip tangent.
        let daxial = d.column(2).dot(&loads.tip_moment);
        for &i in &distal {
            y[o + N + i] = daxial * per_moment[i];
        }
    }
    if at.cols == full {
        let (f, m) = (first_beta + N, first_beta + N + 3);
        for j in 0..3 {
            y[at.col(f + j) + within::nf(N) + j] = 1.0;
            y[at.col(m + j) + within::m(N) + j] = 1.0;
            for &i in &distal {
                y[at.col(m + j) + N + i] = frame.column(2)[j] * per_moment[i];
            }
        }
    }
}

/// What a pass leaves at the plate.
pub(crate) struct End<const D: usize> {
    /// The state at s = 0.
    pub(crate) y: [f64; D],
    pub(crate) at: Slots,
    /// First tip-angle column.
    pub(crate) first_tip: usize,
    /// First β column.
    pub(crate) first_beta: usize,
    /// Smallest det D(s) from the tip to the last actuator (NaN without the test).
    pub(crate) min_det: f64,
    /// The recorded nodes, tip → base.
    pub(crate) nodes: Recorded,
}

/// Integrates from the distal tip to the plate with steps of at most `max_step` \[m\].
pub(crate) fn integrate<const N: usize, const D: usize, const S: usize, T: Tableau<S>, C: Computes>(
    prob: &Problem,
    max_step: f64,
    tip: &TipConditions,
) -> End<D> {
    let (first_tip, first_beta, cols) = plan_of::<C>(N);
    let at = Slots::new(N, C::LOADED, cols);
    let mut y = [0.0; D];
    y[..N].copy_from_slice(&tip.angles[..N]);
    for i in 0..N.min(cols) {
        y[at.col(first_tip + i) + i] = 1.0;
    }
    if C::FRAME {
        y[at.r..at.r + 9].copy_from_slice(tip.frame.as_slice());
    }
    let (loads, section_loads) = match tip.loads {
        Some((l, s)) => (Some(l), s),
        None => (None, &[][..]),
    };
    if let (true, Some(l)) = (C::LOADED, loads) {
        load_the_tip::<N>(prob, &mut y[..], at, &tip.frame, l);
    }
    let piece =
        |k: usize| Piece { section: &prob.sections[k], load: section_loads.get(k).copied().unwrap_or_default() };
    let layout = &prob.layout;
    let last = layout.segments.len() - 1;
    let mut nodes = Recorded::default();
    let mut min_det = if C::STABILITY { conjugate_det::<N>(&y[..], at, None) } else { f64::NAN };
    if C::RECORD {
        nodes = Recorded::with_capacity(2 + (layout.length() / max_step) as usize + layout.segments.len(), at);
        nodes.push(layout.length(), &y[..], at, last);
    }
    let mut rk = Explicit::<D, S, T>::default();
    let mut angles = Nearby::<N>::new();
    let dim = at.dim(C::FRAME);
    for (k, seg) in layout.segments.iter().enumerate().rev() {
        let above = (k < last).then_some(k + 1);
        let ratios = above.and_then(|a| torque_ratios::<N>(&prob.sections[a], &prob.sections[k]));
        let before = ratios.map(|_| y);
        if let Some(r) = &ratios {
            carry_torque::<N, D>(&mut y, at, r);
        }
        if C::SENSITIVITY {
            let carried = before.as_ref().map(|b| (b, ratios.unwrap_or([1.0; N])));
            let boundary = Boundary { segments: (above, Some(k)), s: seg.s1, carried };
            add_beta_jumps::<N, D>(prob, (loads, section_loads), &boundary, &mut y, (at, first_beta));
        }
        let steps = steps_for(seg.s0, seg.s1, max_step);
        let mut sys = Stretch::<N, C> {
            piece: piece(k),
            varying: prob.sections[k].is_varying(),
            segment: k,
            steps,
            nodes: &mut nodes,
            angles: &mut angles,
            min_det: &mut min_det,
            computes: PhantomData,
        };
        rk.integrate(&mut y, dim, (seg.s1, seg.s0), steps, &mut sys);
    }
    if C::SENSITIVITY {
        let boundary = Boundary { segments: (Some(0), None), s: 0.0, carried: None };
        add_beta_jumps::<N, D>(prob, (loads, section_loads), &boundary, &mut y, (at, first_beta));
    }
    if C::STABILITY {
        // Behind the plate: each tube's Jacobi field continues linearly until its actuator.
        min_det =
            min_det.min(min_behind_the_plate(&prob.cfg.beta, |t| conjugate_det::<N>(&y[..], at, Some((t, prob)))));
    }
    End { y, at, first_tip, first_beta, min_det, nodes }
}

impl<const D: usize> End<D> {
    /// ψ_i(0) + λ_i q_i(0) in the state (`o` = 0) or in the column at offset `o`: the actuator
    /// angles or their derivative along the column (λ_i: [`Problem::levers`]).
    fn actuators(&self, prob: &Problem, o: usize) -> Vec<f64> {
        let n = self.at.n;
        (0..n).map(|i| self.y[o + i] + prob.levers[i] * self.y[o + n + i]).collect()
    }

    /// The actuator angles α_i the pass implies \[rad\].
    pub(crate) fn alpha(&self, prob: &Problem) -> Vec<f64> {
        self.actuators(prob, 0)
    }

    /// ∂α/∂(column k).
    pub(crate) fn dalpha(&self, prob: &Problem, k: usize) -> Vec<f64> {
        self.actuators(prob, self.at.col(k))
    }

    /// ∂α_i/∂(column k).
    fn dalpha_i(&self, prob: &Problem, i: usize, k: usize) -> f64 {
        let (n, o) = (self.at.n, self.at.col(k));
        self.y[o + i] + prob.levers[i] * self.y[o + n + i]
    }

    /// ∂α/∂ψ_tip.
    pub(crate) fn dalpha_dtip(&self, prob: &Problem) -> DMatrix<f64> {
        DMatrix::from_fn(self.at.n, self.at.n, |i, j| self.dalpha_i(prob, i, self.first_tip + j))
    }

    /// ∂α/∂β at fixed unknowns [rad/m]: the β columns and the explicit q_i(0) (dλ_i/dβ_i = 1: the
    /// plate slides along the transmission).
    pub(crate) fn dalpha_dbeta(&self, prob: &Problem) -> DMatrix<f64> {
        let n = self.at.n;
        DMatrix::from_fn(n, n, |i, j| {
            self.dalpha_i(prob, i, self.first_beta + j) + if i == j { self.y[n + i] } else { 0.0 }
        })
    }

    /// q_i(0) = ψ_i'(0) on the transmissions [rad/m].
    pub(crate) fn dpsi0(&self) -> Vec<f64> {
        self.y[self.at.n..2 * self.at.n].to_vec()
    }

    /// Stored elastic energy \[J\], transmissions included.
    pub(crate) fn energy(&self, prob: &Problem) -> f64 {
        -self.y[self.at.energy()] + transmission_energy(prob.robot, prob.cfg, &self.dpsi0())
    }

    /// R(0) and p(0) in the integration's frame.
    pub(crate) fn plate(&self) -> (Matrix3<f64>, Vector3<f64>) {
        (Matrix3::from_column_slice(&self.y[self.at.r..self.at.r + 9]), v3(&self.y[..], self.at.p()))
    }

    /// vee(skew R(0)) (`column` = None: the plate's rotation residual with loads \[rad\]) or its
    /// derivative along column k.
    pub(crate) fn plate_rotation(&self, column: Option<usize>) -> Vector3<f64> {
        let o = column.map(|k| self.at.col(k) + within::r(self.at.n)).unwrap_or(self.at.r);
        relative_rotation([Vector3::x(), Vector3::y(), Vector3::z()], columns(&self.y[..], o))
    }

    /// The frame and position parts of column k: ∂R(0), ∂p(0).
    pub(crate) fn frame_column(&self, k: usize) -> (Matrix3<f64>, Vector3<f64>) {
        let o = self.at.col(k);
        let n = self.at.n;
        (Matrix3::from_column_slice(&self.y[o + within::r(n)..o + within::r(n) + 9]), v3(&self.y[..], o + within::p(n)))
    }

    /// n(0), m(0): what the distal part exerts on the plate, integration frame (with loads).
    pub(crate) fn base_wrench(&self) -> (Vector3<f64>, Vector3<f64>) {
        (v3(&self.y[..], self.at.nf()), v3(&self.y[..], self.at.m()))
    }

    /// The shape from the recorded nodes, in the plate frame (R(0) = I, p(0) = 0); ū at each
    /// node from the section owning it.
    pub(crate) fn shape(&self, prob: &Problem, section_loads: &[SectionLoad]) -> Shape {
        let n = self.at.n;
        let rec = Slots::new(n, self.at.loaded, 0);
        let (r0, p0) = self.plate();
        let offsets = Offsets { r: rec.r, p: rec.p(), psi: Slots::PSI, dpsi: rec.q() };
        let loaded = self.at.loaded;
        let nodes = &self.nodes;
        Shape::from_recorded(
            &prob.layout,
            n,
            (nodes.len(), |k| nodes.get(k)),
            (offsets, r0.transpose(), p0),
            |s, y, seg| {
                let piece =
                    Piece { section: &prob.sections[seg], load: section_loads.get(seg).copied().unwrap_or_default() };
                crate::with_tube_count!(n, N => piece.local::<N>(s, y, rec, (false, loaded), &mut Exact).0.u)
            },
        )
    }
}
