//! Typed errors of the library. The binary wraps them with `anyhow` context (file names).

use thiserror::Error;

/// Everything the library can refuse or fail at.
#[derive(Debug, Error)]
pub enum Error {
    /// A tube or configuration parameter is out of its valid range.
    #[error("{field}: {reason}")]
    Invalid {
        /// Dotted path of the offending field, e.g. `tubes[1].inner_diameter_mm`.
        field: String,
        /// Why the value is rejected.
        reason: String,
    },
    /// A model cannot be applied to this robot (e.g. the closed form needs exactly two tubes).
    #[error("model {model} not applicable: {reason}")]
    NotApplicable {
        /// Model name.
        model: &'static str,
        /// Reason.
        reason: String,
    },
    /// A scene file could not be parsed.
    #[error("{reason}")]
    Scene {
        /// What is wrong, naming the field where known.
        reason: String,
    },
    /// A marker/CSV file is malformed.
    #[error("{file}: {reason}")]
    Data {
        /// File name.
        file: String,
        /// What is wrong (row, column).
        reason: String,
    },
    /// I/O failure.
    #[error("{path}: {source}")]
    Io {
        /// Path involved.
        path: String,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Invalid { field: field.into(), reason: reason.into() }
    }
}

/// Library result type.
pub type Result<T> = std::result::Result<T, Error>;
