//! The tip Jacobian and the tip compliance of a loaded equilibrium, from the variational
//! equations of the converged pass (no finite differences).
//!
//! With x = (w, ψ_tip) the unknowns, r(x, q) the plate residuals and q = (α, β, F, M) the
//! inputs, the implicit function theorem at r = 0 gives dx/dq = −(∂r/∂x)⁻¹ ∂r/∂q and
//! d(pose)/dq = ∂pose/∂q + ∂pose/∂x · dx/dq. The pose is the tip position \[m\] and a small
//! rotation of the tip frame \[rad\], both in the plate (world) frame.

use super::loads::Loads;
use super::shooting::LoadedShot;
use super::solver::LoadedStart;
use crate::robot::Configuration;
use nalgebra::{DMatrix, DVector, Matrix6};

/// What the sensitivities of a loaded solve carry: each is a set of tangent columns every pass of
/// the equilibrium integrates beside the state, so a solve pays for what it returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sensitivities {
    /// The tip Jacobian ∂pose/∂(α, β) and the compliance ∂pose/∂(F, M) (9 + 2n columns).
    #[default]
    Full,
    /// The tip Jacobian ∂pose/∂(α, β) only (3 + 2n columns): what a resolved-rate step or a list
    /// at fixed loads reads. No compliance; the predictor ignores a change of the tip load.
    Kinematic,
}

/// Derivatives of the tip pose at one loaded equilibrium. Rows of the pose: tip position x, y, z
/// \[m\], then the small rotation about x, y, z \[rad\] (world frame) of the distal tube's material
/// frame (the Bishop frame turned by the tube's tip angle; with several tubes ending at the
/// distal tip, by their GJ-weighted mean), the frame a tool at the tip turns with.
#[derive(Debug, Clone, PartialEq)]
pub struct TipSensitivity {
    /// ∂pose/∂α, 6 × n [m/rad, rad/rad].
    pub alpha: DMatrix<f64>,
    /// ∂pose/∂β, 6 × n [m/m, rad/m]. Where two section ends of different tubes coincide the
    /// derivative is the one for moving tube j alone.
    pub beta: DMatrix<f64>,
    /// Compliance ∂pose/∂(F, M): columns F_x, F_y, F_z [per N], M_x, M_y, M_z [per N·m], world
    /// frame, at the distal tip. Symmetric at zero load; dead loads make it unsymmetric under
    /// load (the load stiffness of a follower-free moment is not symmetric). `None` where the
    /// solve was asked for [`Sensitivities::Kinematic`].
    pub compliance: Option<Matrix6<f64>>,
    /// ∂(w, ψ_tip)/∂(α, β, F, M), (3 + n) × (2n + 6), or ∂(w, ψ_tip)/∂(α, β), (3 + n) × 2n
    /// without the compliance: the predictor of warm starts.
    pub unknowns: DMatrix<f64>,
    /// ∂residual/∂(w, ψ_tip) at this equilibrium, (3 + n)²: the matrix of the chord steps a
    /// predicted warm start begins with.
    pub newton: DMatrix<f64>,
}

impl TipSensitivity {
    /// From a pass with sensitivity tangents at a converged solution.
    pub(super) fn new(shot: &LoadedShot, n: usize) -> TipSensitivity {
        let (Some(dres), Some(pose)) = (&shot.residual_inputs, &shot.pose_tangents) else {
            unreachable!("the equilibrium pass carries the sensitivity tangents")
        };
        let k = 3 + n;
        // The inputs after α: β (n), then F and M (6) where the pass carries them.
        let rest = dres.ncols();
        // ∂r/∂q in the column order α, β, F, M (∂r/∂α = −I on the α rows).
        let mut dr = DMatrix::zeros(k, n + rest);
        for i in 0..n {
            dr[(3 + i, i)] = -1.0;
        }
        dr.view_mut((0, n), (k, rest)).copy_from(dres);
        let mut dpose = DMatrix::zeros(6, n + rest);
        dpose.view_mut((0, n), (6, rest)).copy_from(&pose.view((0, k), (6, rest)));
        let unknowns = match shot.jacobian.clone().try_inverse() {
            Some(inv) => -inv * dr,
            None => DMatrix::from_element(k, n + rest, f64::NAN),
        };
        let total = dpose + pose.view((0, 0), (6, k)) * &unknowns;
        TipSensitivity {
            alpha: total.columns(0, n).into_owned(),
            beta: total.columns(n, n).into_owned(),
            compliance: (rest == n + 6).then(|| Matrix6::from_fn(|i, j| total[(i, 2 * n + j)])),
            unknowns,
            newton: shot.jacobian.clone(),
        }
    }

    /// First-order prediction of the unknowns at another configuration and tip load (the
    /// distributed loads enter at zero order, and the tip load too without the compliance), with
    /// this equilibrium's Newton matrix for the solve's chord steps; the start itself where the
    /// sensitivity is not finite (at a fold).
    pub fn predict(
        &self,
        start: &LoadedStart,
        (from_cfg, from_loads): (&Configuration, &Loads),
        (to_cfg, to_loads): (&Configuration, &Loads),
    ) -> LoadedStart {
        let n = from_cfg.alpha.len();
        let mut dq = DVector::zeros(self.unknowns.ncols());
        for i in 0..n {
            dq[i] = to_cfg.alpha[i] - from_cfg.alpha[i];
            dq[n + i] = to_cfg.beta[i] - from_cfg.beta[i];
        }
        if dq.len() == 2 * n + 6 {
            for j in 0..3 {
                dq[2 * n + j] = to_loads.tip_force[j] - from_loads.tip_force[j];
                dq[2 * n + 3 + j] = to_loads.tip_moment[j] - from_loads.tip_moment[j];
            }
        }
        let dx = &self.unknowns * dq;
        if dx.iter().all(|v| v.is_finite()) {
            LoadedStart { chord: Some(self.newton.clone()), ..start.moved(dx.as_slice()) }
        } else {
            start.clone()
        }
    }

    /// [`Self::predict`] for a change of the loads only.
    pub fn predict_loads(&self, start: &LoadedStart, from: &Loads, to: &Loads) -> LoadedStart {
        let n = start.tip_angles.len();
        let cfg = Configuration { alpha: vec![0.0; n], beta: vec![0.0; n] };
        self.predict(start, (&cfg, from), (&cfg, to))
    }

    /// The 3 × 3 position block of the compliance [m/N] (where the solve computed it).
    pub fn position_compliance(&self) -> Option<nalgebra::Matrix3<f64>> {
        self.compliance.map(|c| c.fixed_view::<3, 3>(0, 0).into_owned())
    }
}
