//! Which measured rows a run uses, and in which frame: the row selections of a marker source
//! (`markers.registration_rows`, `train_rows`, `test_rows`, or a command's `--train`/`--test`)
//! checked against the rows read, and the rows brought into the model frame by the scene's fixed
//! registration; the training/test split of a calibration or a registration. The CLI reads files;
//! this layer decides.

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

/// The training/test split of the data set's README (section 8) scaled to `n` rows: every
/// ~10th row (round(linspace(0, n−1, n/10))) for training, the row 5 samples later for testing.
pub fn default_split(n: usize) -> (Vec<usize>, Vec<usize>) {
    let k = (n / 10).max(3);
    let train: Vec<usize> = (0..k).map(|j| ((n - 1) as f64 * j as f64 / (k - 1) as f64).round() as usize).collect();
    let test: Vec<usize> = train.iter().map(|t| t + 5).filter(|t| *t < n && !train.contains(t)).collect();
    (train, test)
}

/// The training and test rows among `n` marker rows: as selected (each defaulting to the rows
/// the other leaves), or the default split when neither is given. Overlap is an error.
pub fn split(
    n: usize,
    train: Option<&RowSelection>,
    test: Option<&RowSelection>,
) -> Result<(Vec<usize>, Vec<usize>), MeasurementError> {
    let (train, test) = match (train, test) {
        (None, None) => default_split(n),
        (Some(a), None) => (a.indices(n), (0..n).filter(|&i| !a.contains(i)).collect()),
        (None, Some(b)) => ((0..n).filter(|&i| !b.contains(i)).collect(), b.indices(n)),
        (Some(a), Some(b)) => (a.indices(n), b.indices(n)),
    };
    if let Some(r) = train.iter().find(|r| test.contains(r)) {
        return Err(MeasurementError::Fit { reason: format!("training and test rows overlap (row {r} is in both)") });
    }
    if train.len() < 3 {
        return Err(MeasurementError::Fit { reason: format!("{} training rows: need at least 3", train.len()) });
    }
    Ok((train, test))
}
