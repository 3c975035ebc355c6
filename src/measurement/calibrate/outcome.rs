//! What a calibration is asked ([`FitSpec`]) and what it returns ([`FitOutcome`]): the data the
//! report formats, apart from the fitter.

use super::param::Param;
use crate::measurement::input_model::InputModel;
use crate::measurement::subsets::SubsetErrors;
use cannula_core::models::bending_torsion::ShootingSolver;
use cannula_core::Robot;

/// Which rows to train and test on, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct FitSpec {
    /// Parameters to fit.
    pub params: Vec<Param>,
    /// Training rows (indices into the marker list).
    pub train: Vec<usize>,
    /// Test rows, disjoint from `train`.
    pub test: Vec<usize>,
    /// Fit a rigid registration inside the loop.
    pub register: bool,
    /// RK4 step of the solver \[m\].
    pub solver: ShootingSolver,
    /// Weight of the tip orientation in the residual [mm per degree]: each training row with a
    /// measured tangent adds its tangent error, and with a roll axis its roll error (mounting
    /// roll removed), times this weight. 0: tip positions only.
    pub orientation_weight: f64,
}

impl FitSpec {
    /// The parameters of the comma-separated `list` (as `--params` takes it) fitted with the
    /// registration in the loop on `train`, judged on `test`, tip positions only.
    pub fn registered(
        list: &str,
        robot: &Robot,
        (train, test): (Vec<usize>, Vec<usize>),
        solver: ShootingSolver,
    ) -> Result<FitSpec, crate::measurement::MeasurementError> {
        let params = list.split(',').map(|p| Param::parse(p.trim(), robot)).collect::<Result<_, _>>()?;
        Ok(FitSpec { params, train, test, register: true, solver, orientation_weight: 0.0 })
    }
}

/// Outcome of a fit.
#[derive(Debug, Clone)]
pub struct FitOutcome {
    /// Parameter names.
    pub names: Vec<String>,
    /// Starting values.
    pub nominal: Vec<f64>,
    /// Fitted values.
    pub fitted: Vec<f64>,
    /// Standard errors from s²(JᵀJ)⁻¹ at the solution.
    pub std_error: Vec<f64>,
    /// Calibrated robot.
    pub robot: Robot,
    /// Calibrated input model.
    pub input: InputModel,
    /// Errors before.
    pub before: SubsetErrors,
    /// Errors after.
    pub after: SubsetErrors,
    /// LM termination reason.
    pub termination: String,
    /// Residual evaluations.
    pub evaluations: usize,
    /// Parameters the rows do not determine: a standard error above the value, or a pair
    /// correlated beyond [`super::MAX_CORRELATION`].
    pub warnings: Vec<String>,
}
