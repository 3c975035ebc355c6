//! Errors of measured data and calibration.

use thiserror::Error;

/// A marker file, a calibration request or a calibration that cannot be used.
#[derive(Debug, Error)]
pub enum MeasurementError {
    /// A marker (CSV) file is malformed.
    #[error("{file}: {reason}")]
    Data {
        /// File name.
        file: String,
        /// What is wrong (row, column).
        reason: String,
    },
    /// A `cannula fit` parameter is malformed or does not fit the robot.
    #[error("fit parameter {param:?}: {reason}")]
    Parameter {
        /// The parameter as given.
        param: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A row selection does not fit the rows read (`key`: the scene key or flag, as written).
    #[error("{key} {reason}")]
    Rows {
        /// The key or flag, e.g. `markers.train_rows` or `--train "0..900"`.
        key: String,
        /// Why it is rejected.
        reason: String,
    },
    /// The calibration could not be carried out.
    #[error("fit: {reason}")]
    Fit {
        /// What happened.
        reason: String,
    },
    /// The solver refused a configuration produced by the calibration.
    #[error(transparent)]
    Solve(#[from] cannula_core::Error),
}
