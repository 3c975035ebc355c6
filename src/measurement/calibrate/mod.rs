//! Calibration (`cannula fit`): least-squares fit of chosen robot and input parameters to the
//! measured tips of a training subset (Levenberg–Marquardt, MINPACK-derived), with a report on
//! a disjoint test subset, parameter uncertainty from the Jacobian, and optional rigid
//! registration fitted inside the loop (variable projection: Kabsch at every evaluation).
//!
//! One pipeline: the [`param`]eters and their admissible maps, the [`predictor`] of the marker
//! rows, the least-squares problem (`problem`), the uncertainty at the solution (`uncertainty`:
//! standard errors and identifiability warnings, with [`MAX_CORRELATION`]); the errors before
//! and after are [`crate::measurement::subsets`], as in the run report.

mod outcome;
pub mod param;
pub mod predictor;
mod problem;
mod uncertainty;

pub use outcome::{FitOutcome, FitSpec};
pub use param::{apply, Param};
pub use predictor::Predictor;
pub use uncertainty::MAX_CORRELATION;

use crate::measurement::errors::Prediction;
use crate::measurement::input_model::InputModel;
use crate::measurement::markers::Marker;
use crate::measurement::subsets::{subset_errors, SubsetErrors};
use crate::measurement::MeasurementError;
use cannula_core::Robot;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use problem::{termination_text, Calibration};
use uncertainty::uncertainty;

type Result<T> = std::result::Result<T, MeasurementError>;

/// Evaluates a parameter set on both subsets.
pub fn evaluate(pred: &Predictor, robot: &Robot, input: &InputModel, spec: &FitSpec) -> Result<SubsetErrors> {
    let markers = pred.markers();
    let pick = |rows: &[usize]| -> Result<(Vec<Prediction>, Vec<&Marker>)> {
        Ok((pred.predict(robot, input, rows)?, rows.iter().map(|&r| &markers[r]).collect()))
    };
    let (train, test) = (pick(&spec.train)?, pick(&spec.test)?);
    Ok(subset_errors((&train.0, &train.1), (&test.0, &test.1)))
}

/// Refuses a fit with more unknowns (parameters, the registration's 6, the roll mount's 1) than
/// residuals (3 per training row, and with an orientation weight one per measured tangent and
/// roll): its parameters would not be determined by the data.
fn underdetermined(robot: &Robot, markers: &[Marker], spec: &FitSpec) -> Result<()> {
    let rows = spec.train.iter().filter_map(|&r| markers.get(r));
    let (mut tangents, mut rolls) = (0, 0);
    for m in rows {
        tangents += usize::from(m.tangent.is_some());
        rolls += usize::from(m.roll_axis.is_some());
    }
    let weighted = spec.orientation_weight > 0.0;
    let residuals = 3 * spec.train.len() + if weighted { tangents + rolls } else { 0 };
    let registration = if spec.register { 6 } else { 0 };
    let mount = usize::from(weighted && rolls > 0);
    let unknowns = spec.params.len() + registration + mount;
    if unknowns > residuals {
        let mut parts = vec![format!("{} parameters ({})", spec.params.len(), {
            let names: Vec<String> = spec.params.iter().map(|p| p.name(robot)).collect();
            names.join(", ")
        })];
        if registration > 0 {
            parts.push("6 of the registration (--register)".into());
        }
        if mount > 0 {
            parts.push("1 roll mount".into());
        }
        let mut res = format!("{} training rows × 3 tip coordinates", spec.train.len());
        if weighted {
            res.push_str(&format!(" + {tangents} tangents + {rolls} rolls"));
        }
        return Err(MeasurementError::Fit {
            reason: format!(
                "underdetermined: {unknowns} unknowns ({}) but only {residuals} residuals ({res}); add training rows \
                 (--train) or fit fewer parameters",
                parts.join(" + ")
            ),
        });
    }
    Ok(())
}

/// Fits `spec.params` to the training rows and reports both subsets before and after.
pub fn fit(robot: &Robot, input: &InputModel, markers: &[Marker], spec: &FitSpec) -> Result<FitOutcome> {
    if spec.params.is_empty() {
        return Err(MeasurementError::Fit { reason: "no parameter to fit".into() });
    }
    let w = spec.orientation_weight;
    if !(w.is_finite() && w >= 0.0) {
        return Err(MeasurementError::Fit {
            reason: format!(
                "orientation weight (--orientation-weight) {w}: must be a finite number ≥ 0 [mm per degree]"
            ),
        });
    }
    for (k, p) in spec.params.iter().enumerate() {
        if spec.params[..k].contains(p) {
            return Err(MeasurementError::Parameter {
                param: p.name(robot),
                reason: "is given twice (each parameter is fitted once)".into(),
            });
        }
    }
    if spec.train.iter().any(|r| spec.test.contains(r)) {
        return Err(MeasurementError::Fit { reason: "training and test rows overlap".into() });
    }
    underdetermined(robot, markers, spec)?;
    let pred = Predictor::new(markers, spec.solver);
    let nominal: Vec<f64> = spec.params.iter().map(|p| p.get(robot, input)).collect();
    for (p, v) in spec.params.iter().zip(&nominal) {
        if let Some(reason) = p.inadmissible(*v) {
            return Err(MeasurementError::Parameter { param: p.name(robot), reason });
        }
        if let Param::CurvedLength(i) = *p {
            if robot.tubes()[i].straight_length <= 0.0 {
                return Err(MeasurementError::Parameter {
                    param: p.name(robot),
                    reason: "the tube is curved over its whole length: at a fixed total length its curve has nowhere to move".into(),
                });
            }
        }
    }
    if spec.params.contains(&Param::Latency) && markers.iter().any(|m| m.time.is_none()) {
        return Err(MeasurementError::Parameter {
            param: Param::Latency.name(robot),
            reason: "needs the rows' times: map a time column ([markers.columns] time_s)".into(),
        });
    }
    if spec.params.contains(&Param::Poisson) && spec.params.contains(&Param::EffectiveRatio) {
        return Err(MeasurementError::Parameter {
            param: "nu, ratio".into(),
            reason: "both set EI/GJ of every tube: fit one of them".into(),
        });
    }
    let before = evaluate(&pred, robot, input, spec)?;
    let problem = Calibration::new(&pred, spec, (robot, input), &nominal);
    let (problem, report) = LevenbergMarquardt::new().with_patience(30).minimize(problem);
    let mapped: Vec<(f64, f64)> =
        spec.params.iter().zip(problem.x().iter()).zip(&nominal).map(|((p, u), v0)| p.value(*u, *v0)).collect();
    let fitted: Vec<f64> = mapped.iter().map(|m| m.0).collect();
    let r = problem.residuals().ok_or_else(|| problem.failed("residuals"))?;
    let j = problem.jacobian().ok_or_else(|| problem.failed("the Jacobian"))?;
    let names: Vec<String> = spec.params.iter().map(|p| p.name(robot)).collect();
    let registration = if spec.register { 6 } else { 0 };
    let u = uncertainty(&spec.params, &names, (&mapped, &nominal), (&r, &j), registration);
    let (robot_fit, input_fit) = apply(&spec.params, &fitted, robot, input)?;
    let after = evaluate(&pred, &robot_fit, &input_fit, spec)?;
    let evaluations = problem.evaluations();
    drop(problem);
    Ok(FitOutcome {
        names,
        warnings: u.warnings,
        nominal,
        fitted,
        std_error: u.std_error,
        robot: robot_fit,
        input: input_fit,
        before,
        after,
        termination: termination_text(&report.termination),
        evaluations,
    })
}
