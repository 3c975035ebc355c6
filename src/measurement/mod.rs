//! Measured markers and what is compared with them: the marker CSV format ([`markers`]), the
//! direction-dependent input model ([`input_model`]), tip and tangent errors ([`errors`]) with
//! their statistics ([`stats`]), rigid registration ([`registration`]), the rows a run uses and their frame ([`rows`]) and
//! calibration ([`fit`]).

mod error;
pub mod errors;
pub mod fit;
pub mod input_model;
pub mod markers;
pub mod registration;
pub mod rows;
pub mod stats;

pub use error::MeasurementError;
