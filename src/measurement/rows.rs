//! Which measured rows a run uses, and in which frame: the row selections of a marker source
//! (`markers.registration_rows`, `train_rows`, `test_rows`, or a command's `--train`/`--test`)
//! checked against the rows read, and the rows brought into the model frame by the scene's fixed
//! registration. The CLI reads files; this layer decides.

use super::markers::{Marker, RowSelection};
use super::registration::Rigid;
use super::MeasurementError;

fn rows_error(key: String, reason: String) -> MeasurementError {
    MeasurementError::Rows { key, reason }
}

/// The rows of a marker source in the model frame: every named selection (`(key, selection)`,
/// e.g. `("markers.train_rows", …)`) must lie within the rows read; a fixed registration (which
/// maps the model frame onto the measurement frame) is undone on every row.
pub fn in_model_frame(
    rows: Vec<Marker>,
    selections: &[(&str, Option<&RowSelection>)],
    registration: Option<&Rigid>,
) -> Result<Vec<Marker>, MeasurementError> {
    for (key, sel) in selections {
        if let Some(sel) = sel {
            sel.within(rows.len(), "the selected marker rows").map_err(|r| rows_error(key.to_string(), r))?;
        }
    }
    Ok(match registration {
        Some(reg) => rows.iter().map(|r| r.in_model_frame(reg)).collect(),
        None => rows,
    })
}

/// A row selection: the command's flag (`--<flag> a..b` or `i,j,k`) if given, else the scene's
/// `markers.<flag>_rows`; checked against `len` rows.
pub fn choose(
    flag: &str,
    given: Option<&str>,
    scene: Option<&RowSelection>,
    len: usize,
) -> Result<Option<RowSelection>, MeasurementError> {
    let sel = match given {
        Some(t) => Some(RowSelection::parse(t).map_err(|r| rows_error(format!("--{flag} {t:?}"), r))?),
        None => scene.cloned(),
    };
    if let Some(s) = &sel {
        s.within(len, "the selected marker rows")
            .map_err(|r| rows_error(format!("--{flag} / markers.{flag}_rows"), r))?;
    }
    Ok(sel)
}

/// The registration a calibrated scene carries: a fitted registration (model frame → the frame
/// the scene's fixed registration leads to) composed after the fixed one, else the fixed one.
pub fn calibrated_registration(fitted: Option<&Rigid>, fixed: Option<&Rigid>) -> Option<Rigid> {
    match fitted {
        Some(f) => Some(f.then(&fixed.copied().unwrap_or_else(Rigid::identity))),
        None => fixed.copied(),
    }
}
