//! The unloaded shooting solver's passes (`model.md`, "integrate from the tips"): given every
//! tube's angle at its own tip (torsional strain q_i = ψ_i' − u*_iz = 0 there: no torque at a
//! free end), the rod pass without loads (`rod`) integrates the torsion equations towards the
//! plate on a grid with a node at every section boundary (Butcher's RK6 by default, RK4 or
//! Dormand–Prince RK8 on request), and the actuator angles α_i = ψ_i(0) + λ_i q_i(0) are read off the straight
//! transmissions.
//!
//! The variational equations ∂(ψ, q)/∂ψ_tip ride along, so the Jacobian ∂α/∂ψ_tip is exact for
//! the discretisation. The passes ([`Pass`]): Newton's (twist and its columns only); the tip
//! pass, which adds the frame R' = R û, p' = R e_z from R(ℓ) = I (re-based so that R(0) = I,
//! p(0) = 0: the equations are left-invariant), the conjugate-point test (det ∂ψ/∂ψ_tip > 0 all
//! the way to the actuators) and, unless it is [`Pass::Tip`], ∂α/∂β at fixed tip angles (the
//! β columns of the rod pass); and the shape pass, which also records every node. A tip solve
//! splits its last two passes: the Newton step into the root's neighbourhood carries the
//! columns and the test without the frame ([`Pass::Stability`], [`Pass::StabilityLinearised`]),
//! and the step to the root carries the frame without the columns ([`Pass::Pose`]).

use crate::math::runge_kutta::{Butcher6, Classical4, DormandPrince8, Tableau};
use crate::problem::Problem;
use crate::rod::{self, pass_len, Computes, Options, Residual, TipConditions};
use crate::shape::Shape;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// The integrator of the shooting solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta.
    Rk4,
    /// Butcher's sixth-order, seven-stage Runge–Kutta (the default).
    #[default]
    Rk6,
    /// Dormand and Prince's eighth-order, twelve-stage Runge–Kutta: fewer right-hand sides
    /// than RK6 for tip accuracies of about 1e-11 m and finer.
    Rk8,
}

impl Integrator {
    /// Its name in reports: "RK4", "RK6" or "RK8".
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Rk4 => "RK4",
            Integrator::Rk6 => "RK6",
            Integrator::Rk8 => "RK8",
        }
    }

    /// Order of accuracy.
    pub fn order(self) -> i32 {
        match self {
            Integrator::Rk4 => Classical4::ORDER,
            Integrator::Rk6 => Butcher6::ORDER,
            Integrator::Rk8 => DormandPrince8::ORDER,
        }
    }

    /// Work of one step: its right-hand sides plus the nonzero coefficients of its tableau (each
    /// an update of the whole state) — RK4 11, RK6 31, RK8 70. On the rod pass it tracks the
    /// instructions per step within about 10 % (RK8 / RK6: 2.26 here, 2.5 measured).
    pub fn step_work(self) -> usize {
        match self {
            Integrator::Rk4 => Classical4::WORK,
            Integrator::Rk6 => Butcher6::WORK,
            Integrator::Rk8 => DormandPrince8::WORK,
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
    /// Newton's columns and the conjugate-point test, no frame: the linearisation of
    /// [`Pass::Tip`] taken one Newton step before the root, whose tip comes from [`Pass::Pose`].
    Stability,
    /// [`Pass::Stability`] with ∂α/∂β: the linearisation of [`Pass::TipLinearised`] taken one
    /// Newton step before the root.
    StabilityLinearised,
    /// α(ψ_tip), the energy and the tip pose alone, no columns (no Jacobian: a chord step's
    /// pass).
    Pose,
}

impl Pass {
    /// The pass that carries this one's columns and test without the frame, and whether this
    /// one has a tip to split off that way ([`Pass::Tip`] and [`Pass::TipLinearised`]).
    pub(crate) fn without_frame(self) -> Option<Pass> {
        match self {
            Pass::Tip => Some(Pass::Stability),
            Pass::TipLinearised => Some(Pass::StabilityLinearised),
            _ => None,
        }
    }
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
    /// The pass that made it.
    pub(crate) pass: Pass,
    /// Actuator angles implied by the tip angles \[rad\].
    pub(crate) alpha: Vec<f64>,
    /// ∂α/∂ψ_tip (0 × 0 after [`Pass::Pose`]).
    pub(crate) jacobian: DMatrix<f64>,
    /// ψ_i'(0) [rad/m].
    pub(crate) dpsi0: Vec<f64>,
    /// Stored energy \[J\].
    pub(crate) energy: f64,
    /// Smallest det V(s) on the way to the actuators (passes with the conjugate-point test; NaN
    /// otherwise).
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

/// The rod options of each [`Pass`] (what it integrates beside the state).
type NewtonPass = Options<false, false, false, false, false, false>;
type TipPass = Options<false, true, true, false, false, false>;
type TipLinearisedPass = Options<false, true, true, false, true, false>;
type ShapePass = Options<false, true, true, true, true, false>;
type StabilityPass = Options<false, false, true, false, false, false>;
type StabilityLinearisedPass = Options<false, false, true, false, true, false>;
type PosePass = Residual<false, true>;

impl ShootingSolver {
    /// Integrates from the tips for given tip angles \[rad\]; see [`Pass`] for what is computed.
    pub fn shoot(&self, prob: &Problem, tips: &[f64], pass: Pass) -> Shot {
        match self.integrator {
            Integrator::Rk4 => self.shoot_with::<4, Classical4>(prob, tips, pass),
            Integrator::Rk6 => self.shoot_with::<7, Butcher6>(prob, tips, pass),
            Integrator::Rk8 => self.shoot_with::<12, DormandPrince8>(prob, tips, pass),
        }
    }

    fn shoot_with<const S: usize, T: Tableau<S>>(&self, prob: &Problem, tips: &[f64], pass: Pass) -> Shot {
        crate::with_tube_count!(prob.robot.len(), N => match pass {
            Pass::Newton => self.shot::<N, { pass_len::<NewtonPass>(N) }, S, T, NewtonPass>(prob, tips, pass),
            Pass::Tip => self.shot::<N, { pass_len::<TipPass>(N) }, S, T, TipPass>(prob, tips, pass),
            Pass::TipLinearised => self.shot::<N, { pass_len::<TipLinearisedPass>(N) }, S, T, TipLinearisedPass>(prob, tips, pass),
            Pass::Shape => self.shot::<N, { pass_len::<ShapePass>(N) }, S, T, ShapePass>(prob, tips, pass),
            Pass::Stability => self.shot::<N, { pass_len::<StabilityPass>(N) }, S, T, StabilityPass>(prob, tips, pass),
            Pass::StabilityLinearised => self.shot::<N, { pass_len::<StabilityLinearisedPass>(N) }, S, T, StabilityLinearisedPass>(prob, tips, pass),
            Pass::Pose => self.shot::<N, { pass_len::<PosePass>(N) }, S, T, PosePass>(prob, tips, pass),
        })
    }

    /// The rod pass without loads from the tip angles, re-based at the plate.
    fn shot<const N: usize, const D: usize, const S: usize, T: Tableau<S>, C: Computes>(
        &self,
        prob: &Problem,
        tips: &[f64],
        pass: Pass,
    ) -> Shot {
        let conditions = TipConditions { frame: Matrix3::identity(), angles: tips, loads: None };
        let end = rod::integrate::<N, D, S, T, C>(prob, self.max_step, &conditions);
        let tip = C::FRAME.then(|| {
            let (r0, p0) = end.plate();
            TipPose { position: -(r0.transpose() * p0), frame: r0.transpose() }
        });
        Shot {
            pass,
            alpha: end.alpha(prob),
            jacobian: if C::NEWTON { end.dalpha_dtip(prob) } else { DMatrix::zeros(0, 0) },
            dpsi0: end.dpsi0(),
            energy: end.energy(prob),
            min_det: end.min_det,
            tip,
            dalpha_dbeta: C::SENSITIVITY.then(|| end.dalpha_dbeta(prob)),
            shape: C::RECORD.then(|| end.shape(prob, &[])),
        }
    }
}
