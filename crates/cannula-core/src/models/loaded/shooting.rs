//! One integration of the loaded model from the distal tip to the plate, with its variational
//! equations.
//!
//! State (world frame): R = B(s) (9, column-major), p (3), internal force n (3) and moment m
//! (3) carried by the cross section (exerted by the distal part on the proximal part), ψ_i,
//! ψ_i', and the stored energy. In the Bishop frame B (u_z = 0) the equations are
//!
//! - R' = R û, p' = R e_z, n' = −f(s), m' = −p' × n (no distributed moment);
//! - ū = (Σ EI)⁻¹ (Rᵀ m)_xy + Σ w_i z_i (bending balance: the section's bending moment is
//!   Σ EI_i (ū − z_i));
//! - q_i' = (EI_i/GJ_i)(ū_x z_iy − ū_y z_ix), ψ_i' = q_i + u*_iz (each tube's torsion, q_i its
//!   torsional strain; `section.rs`).
//!
//! The z component of Rᵀ m equals Σ GJ_i q_i on every solution (it is conserved by the
//! equations), so it is not imposed twice. Tip conditions: n(ℓ) = F, m(ℓ) = M, q_i(tip_i) = 0
//! at free tips (GJ_i q_i = share of M's axial part at the distal tip). Unknowns: the tip
//! frame R(ℓ) (perturbed as R(ℓ) exp(ŵ), w ∈ ℝ³) and the tip angles ψ_i(tip_i). Residuals at
//! the plate: R(0) = I (as vee(skew R(0))) and α_i = ψ_i(0) + β_i ψ_i'(0).
//!
//! Tangent columns ride along: the Newton directions (w, ψ_tip), and for sensitivities the tip
//! force F, the tip moment M and each β_j (a β_j shift moves tube j's section ends, which enters
//! as the jump δy = f_above − f_below of the right-hand side at each moved end, and slides its
//! precurvature where it varies, the forcing −∂f/∂σ_j inside the section). With the shape,
//! the pass also records the nodes and the conjugate-point test det D(s), D = ∂(rotation of
//! B(s), ψ(s))/∂(w, ψ_tip), D(ℓ) = I.

use super::loads::Loads;
use crate::conjugate::min_behind_the_plate;
use crate::math::runge_kutta::{steps_for, Butcher6, Classical4, Explicit, System, Tableau};
use crate::models::bending_torsion::Problem;
use crate::models::bending_torsion::{Integrator, ShootingSolver};
use crate::section::{torque_ratios, transmission_energy, Local, Section, Shift};
use crate::shape::{Offsets, Shape};
use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};

const R: usize = 0;
const P: usize = 9;
const NF: usize = 12;
const M: usize = 15;
const PSI: usize = 18;

/// Largest tube count whose full sensitivity pass fits the state.
const N_MAX: usize = crate::robot::MAX_TUBES;
/// Largest state: backbone (19 + 2n) + (9 + 2n) tangent columns of 18 + 2n entries.
pub const LOADED_STATE_MAX: usize = 19 + 2 * N_MAX + (9 + 2 * N_MAX) * (18 + 2 * N_MAX);

/// Which tangent columns a pass carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tangents {
    /// The Newton directions (w, ψ_tip): 3 + n.
    Newton,
    /// Newton directions, then F (3), M (3), β (n): 9 + 2n.
    Sensitivity,
}

/// Offsets for n tubes.
#[derive(Debug, Clone, Copy)]
struct At {
    n: usize,
    /// ψ' offset.
    dpsi: usize,
    /// Energy offset (= the tangent column length).
    energy: usize,
    /// First tangent column.
    first: usize,
}

impl At {
    const fn new(n: usize) -> At {
        At { n, dpsi: PSI + n, energy: PSI + 2 * n, first: PSI + 2 * n + 1 }
    }
    /// Offset of tangent column `k`.
    const fn col(&self, k: usize) -> usize {
        self.first + k * self.energy
    }
    const fn dim(&self, cols: usize) -> usize {
        self.first + cols * self.energy
    }
}

#[inline(always)]
fn v3(y: &[f64], o: usize) -> Vector3<f64> {
    Vector3::new(y[o], y[o + 1], y[o + 2])
}

#[inline(always)]
fn put(dy: &mut [f64], o: usize, v: Vector3<f64>) {
    dy[o..o + 3].copy_from_slice(v.as_slice());
}

/// vee(skew(Aᵀ B)) for frames given by columns: the small rotation of B relative to A in A's
/// axes, w = ((a2·b1 − a1·b2), (a0·b2 − a2·b0), (a1·b0 − a0·b1))/2.
#[inline(always)]
fn relative_rotation(a: [Vector3<f64>; 3], b: [Vector3<f64>; 3]) -> Vector3<f64> {
    0.5 * Vector3::new(
        a[2].dot(&b[1]) - a[1].dot(&b[2]),
        a[0].dot(&b[2]) - a[2].dot(&b[0]),
        a[1].dot(&b[0]) - a[0].dot(&b[1]),
    )
}

/// One section of the loaded model.
#[derive(Debug, Clone)]
pub(super) struct LoadedSection {
    pub(super) section: Section,
    /// 1/Σ EI over the tubes present [1/(N·m²)].
    inv_ei: f64,
    /// Σ of the distributed loads of the tubes present [N/m].
    force: Vector3<f64>,
}

impl LoadedSection {
    pub(super) fn all(prob: &Problem, loads: &Loads) -> Vec<LoadedSection> {
        prob.sections
            .iter()
            .map(|sec| {
                let n = prob.robot.len();
                let total: f64 = (0..n).filter(|&i| sec.present[i]).map(|i| sec.ei[i]).sum();
                let force = (0..n).filter(|&i| sec.present[i]).map(|i| loads.distributed[i]).sum();
                LoadedSection { section: sec.clone(), inv_ei: 1.0 / total, force }
            })
            .collect()
    }

    /// The backbone right-hand side at arc length `s` into `dy[..energy]` (and the energy
    /// density if `with_energy`); returns z_i, ū and u*_iz.
    #[inline(always)]
    fn rates<const N: usize>(&self, s: f64, y: &[f64], dy: &mut [f64], with_energy: bool) -> Local<N> {
        self.rates_with(self.section.local::<N>(s, &y[PSI..PSI + N]), y, dy, with_energy)
    }

    /// [`LoadedSection::rates`] from the section's z_i, ū and u*_iz at the point.
    #[inline(always)]
    fn rates_with<const N: usize>(&self, mut l: Local<N>, y: &[f64], dy: &mut [f64], with_energy: bool) -> Local<N> {
        let at = At::new(N);
        let sec = &self.section;
        let c = [v3(y, R), v3(y, R + 3), v3(y, R + 6)];
        let (nf, m) = (v3(y, NF), v3(y, M));
        l.u += Vector2::new(c[0].dot(&m), c[1].dot(&m)) * self.inv_ei;
        let u = l.u;
        put(dy, R, -u.y * c[2]);
        put(dy, R + 3, u.x * c[2]);
        put(dy, R + 6, u.y * c[0] - u.x * c[1]);
        put(dy, P, c[2]);
        put(dy, NF, -self.force);
        put(dy, M, -c[2].cross(&nf));
        for i in 0..N {
            dy[PSI + i] = y[at.dpsi + i] + l.twist[i];
        }
        dy[at.dpsi..at.dpsi + N].copy_from_slice(&sec.twist_acceleration(&l));
        if with_energy {
            dy[at.energy] = sec.energy_density(&l, &y[at.dpsi..at.dpsi + N]);
        }
        l
    }

    /// The linearised right-hand side for tangent column at offset `o`; `slide = Some((shift, j))`
    /// adds the forcing of tube j's precurvature sliding with β_j (its β column).
    #[inline(always)]
    fn tangent_rates<const N: usize>(
        &self,
        y: &[f64],
        l: &Local<N>,
        o: usize,
        dy: &mut [f64],
        slide: Option<(&Shift<N>, usize)>,
    ) {
        let at = At::new(N);
        let sec = &self.section;
        let c = [v3(y, R), v3(y, R + 3), v3(y, R + 6)];
        let (nf, m) = (v3(y, NF), v3(y, M));
        let dc = [v3(y, o + R), v3(y, o + R + 3), v3(y, o + R + 6)];
        let (dn, dm) = (v3(y, o + NF), v3(y, o + M));
        let u = l.u;
        let mut du = Vector2::new(dc[0].dot(&m) + c[0].dot(&dm), dc[1].dot(&m) + c[1].dot(&dm)) * self.inv_ei;
        for i in 0..N {
            du += sec.weight[i] * y[o + PSI + i] * Vector2::new(-l.z[i].y, l.z[i].x);
        }
        if let Some((shift, j)) = slide {
            du += sec.weight[j] * shift.dz[j];
        }
        put(dy, o + R, -du.y * c[2] - u.y * dc[2]);
        put(dy, o + R + 3, du.x * c[2] + u.x * dc[2]);
        put(dy, o + R + 6, du.y * c[0] + u.y * dc[0] - du.x * c[1] - u.x * dc[1]);
        put(dy, o + P, dc[2]);
        put(dy, o + NF, Vector3::zeros());
        put(dy, o + M, -dc[2].cross(&nf) - c[2].cross(&dn));
        for i in 0..N {
            dy[o + PSI + i] = y[o + at.dpsi + i];
            let z = l.z[i];
            dy[o + at.dpsi + i] = sec.ratio[i] * (du.x * z.y - du.y * z.x + y[o + PSI + i] * u.dot(&z));
        }
        if let Some((shift, j)) = slide {
            let d = shift.dz[j];
            dy[o + PSI + j] += shift.dtwist[j];
            dy[o + at.dpsi + j] += sec.ratio[j] * (u.x * d.y - u.y * d.x);
        }
    }
}

/// A node recorded tip → base: arc length, the backbone state followed by ū (2), the segment
/// owning the node.
type Recorded = (f64, Vec<f64>, usize);

struct Pass<'a, const N: usize, const SHAPE: bool> {
    section: &'a LoadedSection,
    cols: usize,
    segment: usize,
    steps: usize,
    nodes: &'a mut Vec<Recorded>,
    min_det: &'a mut f64,
}

impl<const N: usize, const SHAPE: bool> System<LOADED_STATE_MAX> for Pass<'_, N, SHAPE> {
    #[inline(always)]
    fn rhs(&mut self, s: f64, y: &[f64; LOADED_STATE_MAX], dy: &mut [f64; LOADED_STATE_MAX]) {
        let at = At::new(N);
        // β columns (with the sensitivities) past the Newton, F and M columns.
        let first_beta = 9 + N;
        let psi = &y[PSI..PSI + N];
        let (local, shift) = match self.cols > first_beta {
            true => self.section.section.local_and_shift::<N>(s, psi),
            false => (self.section.section.local::<N>(s, psi), Shift::none()),
        };
        let l = self.section.rates_with::<N>(local, y, dy, true);
        for k in 0..self.cols {
            let slide = (shift.any && k >= first_beta && self.section.section.varying[k - first_beta].is_some())
                .then_some((&shift, k.wrapping_sub(first_beta)));
            self.section.tangent_rates::<N>(y, &l, at.col(k), dy, slide);
        }
    }

    fn node(&mut self, j: usize, s: f64, y: &[f64; LOADED_STATE_MAX]) {
        if SHAPE {
            let at = At::new(N);
            let owner = if j + 1 == self.steps { self.segment.saturating_sub(1) } else { self.segment };
            let mut scratch = [0.0; 64];
            let l = self.section.rates::<N>(s, y, &mut scratch, false);
            *self.min_det = self.min_det.min(conjugate_det(y, at, None));
            self.nodes.push((s, recorded_state(y, at, l.u), owner));
        }
    }
}

/// The backbone part of state `y` followed by ū: what a shape node needs.
fn recorded_state(y: &[f64], at: At, u: Vector2<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(at.first + 2);
    v.extend_from_slice(&y[..at.first]);
    v.extend([u.x, u.y]);
    v
}

/// det D(s) at state `y`; with `plate = Some(t)`, the ψ rows continue linearly behind the plate
/// to arc length t ≤ 0 (each tube's row stopping at its actuator β_i).
fn conjugate_det(y: &[f64], at: At, plate: Option<(f64, (&crate::Robot, &[f64]))>) -> f64 {
    let n = at.n;
    let c = [v3(y, R), v3(y, R + 3), v3(y, R + 6)];
    DMatrix::from_fn(3 + n, 3 + n, |row, k| {
        let o = at.col(k);
        if row < 3 {
            relative_rotation(c, [v3(y, o + R), v3(y, o + R + 3), v3(y, o + R + 6)])[row]
        } else {
            let i = row - 3;
            let t = plate.map(|(t, (robot, beta))| robot.tubes()[i].plate_lever(beta[i], t)).unwrap_or(0.0);
            y[o + PSI + i] + t * y[o + at.dpsi + i]
        }
    })
    .determinant()
}

/// What one pass returns.
#[derive(Debug, Clone)]
pub struct LoadedShot {
    /// Residuals at the plate: vee(skew R(0)) (3) \[rad\], α̂_i − α_i (n) \[rad\].
    pub residual: Vec<f64>,
    /// ∂residual/∂(w, ψ_tip), (3 + n)².
    pub jacobian: DMatrix<f64>,
    /// With [`Tangents::Sensitivity`]: ∂residual/∂(F, M, β), (3 + n) × (6 + n).
    pub residual_loads: Option<DMatrix<f64>>,
    /// With [`Tangents::Sensitivity`]: ∂(tip position \[m\], tip rotation \[rad\])/∂(w, ψ_tip, F,
    /// M, β) in the plate frame, 6 × (9 + 2n) (rotation as a world-frame small angle).
    pub pose_tangents: Option<DMatrix<f64>>,
    /// Tip frame relative to the plate frame.
    pub tip_frame: Matrix3<f64>,
    /// ψ_i'(0) [rad/m].
    pub dpsi0: Vec<f64>,
    /// Force and moment the plate exerts on the robot, plate frame \[N\], [N·m] (= n(0), m(0)).
    pub base_wrench: (Vector3<f64>, Vector3<f64>),
    /// Stored elastic energy \[J\], transmissions included.
    pub energy: f64,
    /// Smallest det D(s) on the way to the actuators (only with the shape).
    pub min_det: f64,
    /// The shape, re-based so that R(0) = I, p(0) = 0 (only with the shape).
    pub shape: Option<Shape>,
}

/// Integrates from the tip for tip frame `tip_frame` (world) and tip angles `tips` \[rad\], with
/// `solver`'s step and integrator (RK6 or RK4, as the unloaded model).
pub(super) fn shoot(
    prob: &Problem,
    secs: &[LoadedSection],
    loads: &Loads,
    solver: &ShootingSolver,
    (tip_frame, tips): (&Matrix3<f64>, &[f64]),
    tangents: Tangents,
    with_shape: bool,
) -> LoadedShot {
    match solver.integrator {
        Integrator::Rk4 => {
            shoot_with::<4, Classical4>(prob, secs, loads, solver.max_step, (tip_frame, tips), tangents, with_shape)
        }
        Integrator::Rk6 => {
            shoot_with::<7, Butcher6>(prob, secs, loads, solver.max_step, (tip_frame, tips), tangents, with_shape)
        }
    }
}

fn shoot_with<const S: usize, T: Tableau<S>>(
    prob: &Problem,
    secs: &[LoadedSection],
    loads: &Loads,
    max_step: f64,
    (tip_frame, tips): (&Matrix3<f64>, &[f64]),
    tangents: Tangents,
    with_shape: bool,
) -> LoadedShot {
    crate::with_tube_count!(prob.robot.len(), N => if with_shape {
        shoot_n::<N, true, S, T>(prob, secs, loads, max_step, (tip_frame, tips), tangents)
    } else {
        shoot_n::<N, false, S, T>(prob, secs, loads, max_step, (tip_frame, tips), tangents)
    })
}

fn shoot_n<const N: usize, const SHAPE: bool, const S: usize, T: Tableau<S>>(
    prob: &Problem,
    secs: &[LoadedSection],
    loads: &Loads,
    max_step: f64,
    (tip_frame, tips): (&Matrix3<f64>, &[f64]),
    tangents: Tangents,
) -> LoadedShot {
    let at = At::new(N);
    let newton = 3 + N;
    let cols = match tangents {
        Tangents::Newton => newton,
        Tangents::Sensitivity => 9 + 2 * N,
    };
    let layout = &prob.layout;
    let length = layout.length();
    let mut y = Box::new([0.0; LOADED_STATE_MAX]);
    y[R..R + 9].copy_from_slice(tip_frame.as_slice());
    put(&mut y[..], NF, loads.tip_force);
    put(&mut y[..], M, loads.tip_moment);
    y[PSI..PSI + N].copy_from_slice(&tips[..N]);
    // Free tips: ψ_i' = 0, except the tubes ending at the distal tip, which share the tip
    // moment's axial part in proportion to GJ_i.
    let axial = tip_frame.column(2).dot(&loads.tip_moment);
    let share = distal_shares(prob);
    let gj: Vec<f64> = prob.robot.tubes().iter().map(|t| t.stiffness_at(t.length()).1).collect();
    let distal: Vec<usize> = (0..N).filter(|&i| share[i] > 0.0).collect();
    for &i in &distal {
        y[at.dpsi + i] = axial * share[i] / gj[i];
    }
    let frame_col = |k: usize| -> [Vector3<f64>; 3] {
        let e = Vector3::ith(k, 1.0);
        let d = tip_frame * e.cross_matrix();
        [d.column(0).into(), d.column(1).into(), d.column(2).into()]
    };
    for k in 0..3 {
        let d = frame_col(k);
        for (q, v) in d.iter().enumerate() {
            put(&mut y[..], at.col(k) + R + 3 * q, *v);
        }
        // The axial tip moment's share moves with the tip tangent.
        let daxial = d[2].dot(&loads.tip_moment);
        for &i in &distal {
            y[at.col(k) + at.dpsi + i] = daxial * share[i] / gj[i];
        }
    }
    for i in 0..N {
        y[at.col(3 + i) + PSI + i] = 1.0;
    }
    if tangents == Tangents::Sensitivity {
        for j in 0..3 {
            y[at.col(newton + j) + NF + j] = 1.0;
            y[at.col(newton + 3 + j) + M + j] = 1.0;
            let e = tip_frame.column(2)[j];
            for &i in &distal {
                y[at.col(newton + 3 + j) + at.dpsi + i] = e * share[i] / gj[i];
            }
        }
    }
    let mut nodes: Vec<Recorded> = Vec::new();
    let mut min_det = f64::INFINITY;
    if SHAPE {
        let mut scratch = [0.0; 64];
        let l = secs[secs.len() - 1].rates::<N>(length, &y[..], &mut scratch, false);
        nodes.push((length, recorded_state(&y[..], at, l.u), layout.segments.len() - 1));
        min_det = conjugate_det(&y[..], at, None);
    }
    let mut rk = Explicit::<LOADED_STATE_MAX, S, T>::default();
    let dim = at.dim(cols);
    for (k, seg) in layout.segments.iter().enumerate().rev() {
        // A stiffness step: the torque GJ q carries over, in the state and every tangent column.
        let ratios = (k + 1 < secs.len()).then(|| torque_ratios::<N>(&secs[k + 1].section, &secs[k].section)).flatten();
        let before = ratios.map(|_| y[..dim].to_vec());
        if let Some(r) = ratios {
            for o in std::iter::once(0).chain((0..cols).map(|c| at.col(c))) {
                for i in 0..N {
                    y[o + at.dpsi + i] *= r[i];
                }
            }
        }
        if tangents == Tangents::Sensitivity {
            let plus = before.as_deref().map(|b| (b, ratios.unwrap_or([1.0; N])));
            beta_jumps::<N>(prob, secs, k, (&mut y[..], plus), at, newton + 6);
        }
        let steps = steps_for(seg.s0, seg.s1, max_step);
        let mut sys =
            Pass::<N, SHAPE> { section: &secs[k], cols, segment: k, steps, nodes: &mut nodes, min_det: &mut min_det };
        rk.integrate(&mut y, dim, (seg.s1, seg.s0), steps, &mut sys);
    }
    finish::<N, SHAPE>(prob, &y[..], at, cols, tip_frame, nodes, min_det)
}

/// Each tube's share GJ_i / Σ GJ of the tubes ending at the distal tip (0 for the others): how
/// the tip moment's axial part divides, and how their twists make the tip's roll.
pub(super) fn distal_shares(prob: &Problem) -> Vec<f64> {
    let length = prob.layout.length();
    let gj = |i: usize| {
        let t = &prob.robot.tubes()[i];
        t.stiffness_at(t.length()).1
    };
    let distal: Vec<usize> = (0..prob.robot.len()).filter(|&i| (prob.layout.tips[i] - length).abs() < 1e-9).collect();
    let total: f64 = distal.iter().map(|&i| gj(i)).sum();
    (0..prob.robot.len()).map(|i| if distal.contains(&i) { gj(i) / total } else { 0.0 }).collect()
}

/// The state above a stiffness step and the torque ratios that carried it below.
type CarriedOver<'a, const N: usize> = (&'a [f64], [f64; N]);

/// At the upper end of segment `k`, in state `y` just below it: each β_j direction (tangent
/// column `first_beta + j`) gains J f_above(y⁺) − f_below(y) for every section end of tube j
/// there (its tip, curve start or stiffness step); J scales q by the torque ratios where a
/// stiffness step carried the state over (`plus` = (y⁺, ratios)), else J = I and y⁺ = y.
fn beta_jumps<const N: usize>(
    prob: &Problem,
    secs: &[LoadedSection],
    k: usize,
    (y, plus): (&mut [f64], Option<CarriedOver<N>>),
    at: At,
    first_beta: usize,
) {
    let s1 = prob.layout.segments[k].s1;
    let mut below = [0.0; 64];
    secs[k].rates::<N>(s1, y, &mut below, false);
    let mut above = [0.0; 64];
    if k + 1 < secs.len() {
        let (y_plus, ratio) = plus.unwrap_or((&*y, [1.0; N]));
        secs[k + 1].rates::<N>(s1, y_plus, &mut above, false);
        for i in 0..N {
            above[at.dpsi + i] *= ratio[i];
        }
    }
    for j in 0..N {
        let (beta, steps) = (prob.cfg.beta[j], &prob.robot.tubes()[j].stiffness_steps);
        let ends =
            [prob.layout.tips[j], prob.layout.curve_starts[j]].into_iter().chain(steps.iter().map(|s| beta + s.from));
        let moved = ends.filter(|&e| (e - s1).abs() < 1e-9).count();
        if moved > 0 {
            let o = at.col(first_beta + j);
            for q in 0..at.energy {
                y[o + q] += moved as f64 * (above[q] - below[q]);
            }
        }
    }
}

fn finish<const N: usize, const SHAPE: bool>(
    prob: &Problem,
    y: &[f64],
    at: At,
    cols: usize,
    tip_frame: &Matrix3<f64>,
    nodes: Vec<Recorded>,
    mut min_det: f64,
) -> LoadedShot {
    let newton = 3 + N;
    let cfg = prob.cfg;
    let c = [v3(y, R), v3(y, R + 3), v3(y, R + 6)];
    let identity = [Vector3::x(), Vector3::y(), Vector3::z()];
    let r0 = Matrix3::from_column_slice(&y[R..R + 9]);
    let p0 = v3(y, P);
    let mut residual = relative_rotation(identity, c).as_slice().to_vec();
    let lever = &prob.levers;
    residual.extend((0..N).map(|i| y[PSI + i] + lever[i] * y[at.dpsi + i] - cfg.alpha[i]));
    let column = |k: usize| -> Vec<f64> {
        let o = at.col(k);
        let dc = [v3(y, o + R), v3(y, o + R + 3), v3(y, o + R + 6)];
        let mut r = relative_rotation(identity, dc).as_slice().to_vec();
        r.extend((0..N).map(|i| y[o + PSI + i] + lever[i] * y[o + at.dpsi + i]));
        r
    };
    let cols_res: Vec<Vec<f64>> = (0..cols).map(column).collect();
    let jacobian = DMatrix::from_fn(newton, newton, |i, k| cols_res[k][i]);
    let tip_rel = r0.transpose() * tip_frame;
    let (residual_loads, pose_tangents) = if cols > newton {
        let mut dres = DMatrix::from_fn(newton, 6 + N, |i, k| cols_res[newton + k][i]);
        for j in 0..N {
            // α̂_j = ψ_j(0) + β_j ψ_j'(0): the explicit part of ∂/∂β_j.
            dres[(3 + j, 6 + j)] += y[at.dpsi + j];
        }
        let distal_share = distal_shares(prob);
        let pose = DMatrix::from_fn(6, cols, |row, k| {
            let o = at.col(k);
            let dr0 = Matrix3::from_column_slice(&y[o + R..o + R + 9]);
            let dp0 = v3(y, o + P);
            if row < 3 {
                (-(dr0.transpose() * p0 + r0.transpose() * dp0))[row]
            } else {
                let dtip = if k < 3 { tip_frame * Vector3::ith(k, 1.0).cross_matrix() } else { Matrix3::zeros() };
                let d = dr0.transpose() * tip_frame + r0.transpose() * dtip;
                let w = d * tip_rel.transpose();
                let bishop = 0.5 * Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]);
                // The distal tube's material frame turns by its own twist about the tangent too.
                let roll = if (3..3 + N).contains(&k) { distal_share[k - 3] } else { 0.0 };
                (bishop + roll * tip_rel.column(2))[row - 3]
            }
        });
        (Some(dres), Some(pose))
    } else {
        (None, None)
    };
    let dpsi0: Vec<f64> = y[at.dpsi..at.dpsi + N].to_vec();
    let energy = -y[at.energy] + transmission_energy(prob.robot, cfg, &dpsi0);
    let base_wrench = (r0.transpose() * v3(y, NF), r0.transpose() * v3(y, M));
    let shape = SHAPE.then(|| {
        let plate = (prob.robot, &cfg.beta[..]);
        min_det = min_det.min(min_behind_the_plate(&cfg.beta, |t| conjugate_det(y, at, Some((t, plate)))));
        assemble(prob, &nodes, &r0, &p0, at)
    });
    LoadedShot {
        residual,
        jacobian,
        residual_loads,
        pose_tangents,
        tip_frame: tip_rel,
        dpsi0,
        base_wrench,
        energy,
        min_det,
        shape,
    }
}

/// The shape from nodes recorded tip → base, in the plate frame (each recorded state carries
/// ū after the backbone's entries).
fn assemble(prob: &Problem, nodes: &[Recorded], r0: &Matrix3<f64>, p0: &Vector3<f64>, at: At) -> Shape {
    let offsets = Offsets { r: R, p: P, psi: PSI, dpsi: at.dpsi };
    let u = at.first;
    Shape::from_recorded(&prob.layout, at.n, nodes, (offsets, r0.transpose(), *p0), |_, y, _| {
        Vector2::new(y[u], y[u + 1])
    })
}
