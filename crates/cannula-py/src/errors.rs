//! Errors as Python exceptions, in the command line's wording: bad values and scenes are
//! `ValueError`, files that cannot be read or written `OSError`, wrong types `TypeError`.

use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::PyErr;

/// An error of the command-line front end (its full chain, as the CLI prints it): `OSError`
/// where a file could not be read or written, else `ValueError`.
pub fn from_cli(e: anyhow::Error) -> PyErr {
    let text = format!("{e:#}");
    let io = e.chain().any(|c| c.downcast_ref::<std::io::Error>().is_some())
        || text.contains("cannot read")
        || text.contains("cannot write")
        || text.contains("does not exist")
        || text.contains("no such scene file");
    if io {
        PyOSError::new_err(text)
    } else {
        PyValueError::new_err(text)
    }
}

/// An error of the solver core (it names the field, the value and the reason).
pub fn from_core(e: cannula_core::Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A `ValueError` naming the argument and its value.
pub fn value(arg: &str, value: impl std::fmt::Display, reason: &str) -> PyErr {
    PyValueError::new_err(format!("{arg} = {value}: {reason}"))
}

/// A `TypeError` naming the argument.
pub fn type_error(arg: &str, reason: impl std::fmt::Display) -> PyErr {
    PyTypeError::new_err(format!("{arg}: {reason}"))
}
