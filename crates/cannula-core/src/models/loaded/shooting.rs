//! The loaded model's passes: the rod pass with loads (`rod`) from a tip frame and tip angles,
//! read as the plate residuals, their Jacobian and the sensitivities of the residuals and the
//! tip pose.
//!
//! State (world frame): R = B(s), p, the internal force n and moment m carried by the cross
//! section (exerted by the distal part on the proximal part), ψ_i, q_i and the stored energy;
//! the equations are in `rod`. The z component of Rᵀ m equals Σ GJ_i q_i on every solution (it
//! is conserved by the equations), so it is not imposed twice. Tip conditions: n(ℓ) = F,
//! m(ℓ) = M, q_i(tip_i) = 0 at free tips (GJ_i q_i = share of M's axial part at the distal tip).
//! Unknowns: the tip frame R(ℓ) (perturbed as R(ℓ) exp(ŵ), w ∈ ℝ³) and the tip angles
//! ψ_i(tip_i). Residuals at the plate: R(0) = I (as vee(skew R(0))) and α_i = ψ_i(0) + λ_i q_i(0).
//! The tangent columns: the Newton directions (w, ψ_tip), and for sensitivities each β_j, then
//! (for the compliance) the tip force F and the tip moment M. With the shape, the pass also records the nodes and the
//! conjugate-point test det D(s), D = ∂(rotation of B(s), ψ(s))/∂(w, ψ_tip), D(ℓ) = I.

use super::loads::Loads;
use super::sensitivity::Sensitivities;
use crate::math::runge_kutta::{Butcher6, Classical4, DormandPrince8, Tableau};
use crate::models::bending_torsion::Problem;
use crate::models::bending_torsion::{Integrator, ShootingSolver};
use crate::rod::{self, distal_shares, pass_len, Computes, End, Options, SectionLoad, TipConditions};
use crate::shape::Shape;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// What a pass computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// The Newton directions (w, ψ_tip): 3 + n columns, no shape.
    Newton,
    /// The equilibrium's pass: shape, conjugate-point test and the Newton columns, then the β
    /// columns (3 + 2n) and with [`Sensitivities::Full`] those of F and M (9 + 2n).
    Equilibrium(Sensitivities),
}

/// What one pass returns.
#[derive(Debug, Clone)]
pub struct LoadedShot {
    /// Residuals at the plate: vee(skew R(0)) (3) \[rad\], α̂_i − α_i (n) \[rad\].
    pub residual: Vec<f64>,
    /// ∂residual/∂(w, ψ_tip), (3 + n)².
    pub jacobian: DMatrix<f64>,
    /// With [`Pass::Equilibrium`]: ∂residual/∂(β, F, M), (3 + n) × n, or (3 + n) × (n + 6) with
    /// the compliance.
    pub residual_inputs: Option<DMatrix<f64>>,
    /// With [`Pass::Equilibrium`]: ∂(tip position \[m\], tip rotation \[rad\])/∂(w, ψ_tip, β, F,
    /// M) in the plate frame, 6 × (3 + 2n) or 6 × (9 + 2n) with the compliance (rotation as a
    /// world-frame small angle).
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
/// `solver`'s step and integrator (RK6, RK4 or RK8, as the unloaded model); `secs`: each section's
/// [`SectionLoad`] under `loads`.
pub(super) fn shoot(
    prob: &Problem,
    secs: &[SectionLoad],
    loads: &Loads,
    solver: &ShootingSolver,
    (tip_frame, tips): (&Matrix3<f64>, &[f64]),
    pass: Pass,
) -> LoadedShot {
    let conditions = TipConditions { frame: *tip_frame, angles: tips, loads: Some((loads, secs)) };
    match solver.integrator {
        Integrator::Rk4 => shoot_with::<4, Classical4>(prob, solver.max_step, &conditions, pass),
        Integrator::Rk6 => shoot_with::<7, Butcher6>(prob, solver.max_step, &conditions, pass),
        Integrator::Rk8 => shoot_with::<12, DormandPrince8>(prob, solver.max_step, &conditions, pass),
    }
}

/// The rod options of each loaded pass: the residual alone (a chord step's), Newton's columns,
/// and the equilibrium's with the tip Jacobian or with the compliance too.
type ChordPass = rod::Residual<true, true>;
type NewtonPass = Options<true, true, false, false, false, false>;
type KinematicPass = Options<true, true, true, true, true, false>;
type FullPass = Options<true, true, true, true, true, true>;

/// The residual alone at tip frame `tip_frame` and tip angles `tips` (the state without tangent
/// columns: a chord step's pass), as [`LoadedShot::residual`].
pub(super) fn residual(
    prob: &Problem,
    secs: &[SectionLoad],
    loads: &Loads,
    solver: &ShootingSolver,
    (tip_frame, tips): (&Matrix3<f64>, &[f64]),
) -> Vec<f64> {
    let conditions = TipConditions { frame: *tip_frame, angles: tips, loads: Some((loads, secs)) };
    fn with<const S: usize, T: Tableau<S>>(prob: &Problem, max_step: f64, c: &TipConditions) -> Vec<f64> {
        crate::with_tube_count!(prob.robot.len(), N => residual_of(prob, &rod::integrate::<N, { pass_len::<ChordPass>(N) }, S, T, ChordPass>(prob, max_step, c)))
    }
    match solver.integrator {
        Integrator::Rk4 => with::<4, Classical4>(prob, solver.max_step, &conditions),
        Integrator::Rk6 => with::<7, Butcher6>(prob, solver.max_step, &conditions),
        Integrator::Rk8 => with::<12, DormandPrince8>(prob, solver.max_step, &conditions),
    }
}

/// The residuals at the plate: vee(skew R(0)) and α̂_i − α_i \[rad\].
fn residual_of<const D: usize>(prob: &Problem, end: &End<D>) -> Vec<f64> {
    let mut residual = end.plate_rotation(None).as_slice().to_vec();
    residual.extend(end.alpha(prob).iter().zip(&prob.cfg.alpha).map(|(a, want)| a - want));
    residual
}

fn shoot_with<const S: usize, T: Tableau<S>>(
    prob: &Problem,
    max_step: f64,
    conditions: &TipConditions,
    pass: Pass,
) -> LoadedShot {
    use Sensitivities::{Full, Kinematic};
    crate::with_tube_count!(prob.robot.len(), N => match pass {
        Pass::Newton => shot::<N, { pass_len::<NewtonPass>(N) }, S, T, NewtonPass>(prob, max_step, conditions),
        Pass::Equilibrium(Kinematic) => shot::<N, { pass_len::<KinematicPass>(N) }, S, T, KinematicPass>(prob, max_step, conditions),
        Pass::Equilibrium(Full) => shot::<N, { pass_len::<FullPass>(N) }, S, T, FullPass>(prob, max_step, conditions),
    })
}

fn shot<const N: usize, const D: usize, const S: usize, T: Tableau<S>, C: Computes>(
    prob: &Problem,
    max_step: f64,
    conditions: &TipConditions,
) -> LoadedShot {
    let end = rod::integrate::<N, D, S, T, C>(prob, max_step, conditions);
    let secs = conditions.loads.map(|(_, s)| s).unwrap_or_default();
    finish(prob, &end, &conditions.frame, C::RECORD.then_some(secs))
}

/// The residuals, Jacobians and tangents of a pass; the shape if `shape` holds the section loads.
fn finish<const D: usize>(
    prob: &Problem,
    end: &End<D>,
    tip_frame: &Matrix3<f64>,
    shape: Option<&[SectionLoad]>,
) -> LoadedShot {
    let n = prob.robot.len();
    let newton = 3 + n;
    let (r0, p0) = end.plate();
    let residual = residual_of(prob, end);
    let column = |k: usize| -> Vec<f64> {
        let mut r = end.plate_rotation(Some(k)).as_slice().to_vec();
        r.extend(end.dalpha(prob, k));
        r
    };
    let cols = end.at.cols;
    let cols_res: Vec<Vec<f64>> = (0..cols).map(column).collect();
    let jacobian = DMatrix::from_fn(newton, newton, |i, k| cols_res[k][i]);
    let tip_rel = r0.transpose() * tip_frame;
    let dpsi0 = end.dpsi0();
    let (residual_inputs, pose_tangents) = if cols > newton {
        let mut dres = DMatrix::from_fn(newton, cols - newton, |i, k| cols_res[newton + k][i]);
        for j in 0..n {
            // α̂_j = ψ_j(0) + λ_j q_j(0): the explicit part of ∂/∂β_j (dλ_j/dβ_j = 1).
            dres[(3 + j, j)] += dpsi0[j];
        }
        let distal_share = distal_shares(prob);
        let pose = DMatrix::from_fn(6, cols, |row, k| {
            let (dr0, dp0) = end.frame_column(k);
            if row < 3 {
                (-(dr0.transpose() * p0 + r0.transpose() * dp0))[row]
            } else {
                let dtip = if k < 3 { tip_frame * Vector3::ith(k, 1.0).cross_matrix() } else { Matrix3::zeros() };
                let d = dr0.transpose() * tip_frame + r0.transpose() * dtip;
                let w = d * tip_rel.transpose();
                let bishop = 0.5 * Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]);
                // The distal tube's material frame turns by its own twist about the tangent too.
                let roll = if (3..3 + n).contains(&k) { distal_share[k - 3] } else { 0.0 };
                (bishop + roll * tip_rel.column(2))[row - 3]
            }
        });
        (Some(dres), Some(pose))
    } else {
        (None, None)
    };
    let (n0, m0) = end.base_wrench();
    LoadedShot {
        residual,
        jacobian,
        residual_inputs,
        pose_tangents,
        tip_frame: tip_rel,
        energy: end.energy(prob),
        dpsi0,
        base_wrench: (r0.transpose() * n0, r0.transpose() * m0),
        min_det: end.min_det,
        shape: shape.map(|secs| end.shape(prob, secs)),
    }
}
