//! Measured markers and what is compared with them: the marker CSV format ([`markers`]), the
//! direction-dependent input model ([`input_model`]), tip and tangent errors ([`errors`]) with
//! their statistics ([`stats`]), rigid registration ([`registration`]), the rows a run uses, their
//! frame and the training/test split ([`rows`]), the errors on both subsets ([`subsets`]) and
//! calibration ([`calibrate`]).

pub mod calibrate;
mod error;
pub mod errors;
pub mod input_model;
pub mod markers;
pub mod registration;
pub mod rows;
pub mod stats;
pub mod subsets;

pub use error::MeasurementError;
