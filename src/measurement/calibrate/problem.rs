//! The least-squares problem of a calibration for Levenberg–Marquardt: training residuals in mm
//! (and, weighted, the tip orientation errors in degrees) as functions of the free variables of
//! the parameters' admissible maps, with the rigid registration solved inside every evaluation
//! (variable projection: Kabsch).

use super::outcome::FitSpec;
use super::param::apply;
use super::predictor::Predictor;
use crate::measurement::errors::{summarize, RowError};
use crate::measurement::input_model::InputModel;
use crate::measurement::registration::{kabsch, Rigid};
use crate::measurement::MeasurementError;
use crate::units::{to_mm, wrap_deg};
use cannula_core::Robot;
use levenberg_marquardt::LeastSquaresProblem;
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use std::cell::RefCell;

/// The least-squares problem of a calibration: training residuals in mm for scaled parameters.
pub(super) struct Calibration<'p, 'a> {
    pred: &'p Predictor<'a>,
    spec: &'p FitSpec,
    robot: &'p Robot,
    input: &'p InputModel,
    nominal: &'p [f64],
    x: DVector<f64>,
    evaluations: RefCell<usize>,
    /// Why the last failed evaluation failed, and at which values (reported if the solution's
    /// does).
    failure: RefCell<Option<String>>,
}

impl<'p, 'a> Calibration<'p, 'a> {
    /// The problem of fitting `spec.params` (starting at `nominal`) to the training rows; the
    /// free variables start at 0 (each parameter at its nominal value).
    pub(super) fn new(
        pred: &'p Predictor<'a>,
        spec: &'p FitSpec,
        (robot, input): (&'p Robot, &'p InputModel),
        nominal: &'p [f64],
    ) -> Self {
        let x = DVector::zeros(nominal.len());
        Calibration { pred, spec, robot, input, nominal, x, evaluations: RefCell::new(0), failure: RefCell::new(None) }
    }

    /// The free variables (one per parameter) at the last `set_params`.
    pub(super) fn x(&self) -> &DVector<f64> {
        &self.x
    }

    /// Residual evaluations so far (the Jacobian's included).
    pub(super) fn evaluations(&self) -> usize {
        *self.evaluations.borrow()
    }

    /// An error saying that `what` failed at the solution, with the last failure's reason.
    pub(super) fn failed(&self, what: &str) -> MeasurementError {
        let why = self.failure.borrow().as_ref().map(|w| format!(": {w}")).unwrap_or_default();
        MeasurementError::Fit { reason: format!("{what} failed at the solution{why}") }
    }

    fn residuals_at(&self, x: &DVector<f64>) -> Option<DVector<f64>> {
        *self.evaluations.borrow_mut() += 1;
        let values: Vec<f64> =
            self.spec.params.iter().zip(x.iter()).zip(self.nominal).map(|((p, u), v0)| p.value(*u, *v0).0).collect();
        let keep = |e: MeasurementError| {
            let at: Vec<String> = self
                .spec
                .params
                .iter()
                .zip(&values)
                .map(|(p, v)| format!("{} = {v:.4e}", p.name(self.robot)))
                .collect();
            let why = match e {
                MeasurementError::Fit { reason } => reason,
                other => other.to_string(),
            };
            *self.failure.borrow_mut() = Some(format!("{why} (at {})", at.join(", ")));
        };
        let (robot, input) = apply(&self.spec.params, &values, self.robot, self.input).map_err(keep).ok()?;
        let p = self.pred.predict(&robot, &input, &self.spec.train).map_err(keep).ok()?;
        let meas: Vec<_> = self.spec.train.iter().map(|&r| self.pred.markers()[r].tip).collect();
        let reg = if self.spec.register {
            kabsch(&p.iter().map(|q| q.tip).collect::<Vec<_>>(), &meas)
        } else {
            Rigid::identity()
        };
        let mut r: Vec<f64> = Vec::with_capacity(5 * p.len());
        for (q, m) in p.iter().zip(&meas) {
            let d = (reg.apply(&q.tip) - m).map(to_mm);
            r.extend([d.x, d.y, d.z]);
        }
        let w = self.spec.orientation_weight;
        if w > 0.0 {
            let rows: Vec<RowError> =
                p.iter().zip(&self.spec.train).map(|(q, &k)| q.error(&self.pred.markers()[k], &reg)).collect();
            let mount = summarize(&rows, None).roll_mount_deg;
            for e in &rows {
                if let Some(t) = e.tangent_deg {
                    r.push(w * t);
                }
                if let (Some(roll), Some(mu)) = (e.roll_deg, mount) {
                    r.push(w * wrap_deg(roll - mu));
                }
            }
        }
        let r = DVector::from_vec(r);
        Some(r)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Calibration<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x = x.clone();
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.residuals_at(&self.x)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        // Central differences in the free variables.
        let h = 1e-5;
        let r0 = self.residuals_at(&self.x)?;
        let mut j = DMatrix::zeros(r0.len(), self.x.len());
        for c in 0..self.x.len() {
            let (mut xp, mut xm) = (self.x.clone(), self.x.clone());
            xp[c] += h;
            xm[c] -= h;
            let d = (self.residuals_at(&xp)? - self.residuals_at(&xm)?) / (2.0 * h);
            j.set_column(c, &d);
        }
        Some(j)
    }
}

/// Levenberg–Marquardt's termination in words.
pub(super) fn termination_text(t: &levenberg_marquardt::TerminationReason) -> String {
    use levenberg_marquardt::TerminationReason::*;
    match t {
        Converged { ftol: true, xtol: true } => {
            "converged (relative reduction of the residual and of the step below tolerance)".into()
        }
        Converged { ftol: true, .. } => "converged (relative reduction of the residual below tolerance)".into(),
        Converged { .. } => "converged (relative change of the parameters below tolerance)".into(),
        ResidualsZero => "converged (residuals are zero)".into(),
        Orthogonal => "converged (residuals orthogonal to the Jacobian's columns)".into(),
        LostPatience => "stopped: evaluation budget used up before convergence".into(),
        NoImprovementPossible(why) => format!("stopped: no further improvement possible ({why})"),
        Numerical(why) => format!("stopped: numerical problem ({why})"),
        User(why) => format!("stopped: a residual evaluation failed ({why})"),
        NoParameters => "nothing to fit".into(),
        NoResiduals => "no residuals".into(),
        WrongDimensions(why) => format!("wrong dimensions ({why})"),
    }
}
