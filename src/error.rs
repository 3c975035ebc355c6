//! Errors of the application's layers, composed: the scene format, measured data and
//! calibration, and the solver core. The binary adds file names with `anyhow` context.

use thiserror::Error;

/// Anything the application library can refuse or fail at.
#[derive(Debug, Error)]
pub enum Error {
    /// The scene file is malformed or a value in it is out of range.
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    /// A marker file or a calibration request is malformed, or calibration failed.
    #[error(transparent)]
    Measurement(#[from] crate::measurement::MeasurementError),
    /// The solver core refused an input or could not continue a branch.
    #[error(transparent)]
    Solve(#[from] cannula_core::Error),
    /// Logging into a recording failed.
    #[error("recording: {0}")]
    Record(#[from] rerun::RecordingStreamError),
    /// The consumer of the steps stopped the run (e.g. the output stopped taking data), with
    /// its own error as the source.
    #[error(transparent)]
    Sink(Box<dyn std::error::Error + Send + Sync + 'static>),
}

/// Result type of the application library.
pub type Result<T> = std::result::Result<T, Error>;
