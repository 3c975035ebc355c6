//! A tube's `curvature_table`: u* along its curve in the file's units (mm, 1/mm), inline arrays or
//! a CSV file the scene names (columns `s_mm`, `x_per_mm`, optional `y_per_mm`, `z_per_mm`),
//! validated into a core [`CurvatureTable`] with errors that name the key, the knot and the value.

use super::error::SceneError;
use super::file::{CurvatureTableFile, InterpolationFile};
use crate::units::{from_mm, from_per_mm, show, Unit};
use cannula_core::{CurvatureTable, Interpolation};
use nalgebra::Vector3;

type Result<T> = std::result::Result<T, SceneError>;

/// Reads a file the scene names (relative to the scene) into text, or says why not.
pub type FileReader<'a> = dyn Fn(&str) -> std::result::Result<String, String> + 'a;

/// The columns of a table: s, then x, y, z (y and z may be absent: zeros).
struct Columns {
    s: Vec<f64>,
    xyz: [Option<Vec<f64>>; 3],
}

/// The table of `t` (`key` is the table's key, e.g. `tubes[2] (inner).curvature_table`), at most
/// `max_knots` knots.
pub(crate) fn table(t: &CurvatureTableFile, key: &str, max_knots: usize, read: &FileReader) -> Result<CurvatureTable> {
    let inline = t.s_mm.is_some() || t.x_per_mm.is_some() || t.y_per_mm.is_some() || t.z_per_mm.is_some();
    let (cols, origin) = match (&t.file, inline) {
        (Some(_), true) => {
            return Err(SceneError::field(key, None, "give either file or the arrays s_mm, x_per_mm, …, not both"))
        }
        (Some(f), false) => {
            let text = read(f).map_err(|why| SceneError::field(format!("{key}.file"), Some(f.clone()), why))?;
            (csv_columns(&text, &format!("{key}.file ({f})"), max_knots)?, format!("{key}.file ({f}) row"))
        }
        (None, _) => {
            let s = t.s_mm.clone().ok_or_else(|| SceneError::field(format!("{key}.s_mm"), None, "missing"))?;
            let x = t.x_per_mm.clone().ok_or_else(|| SceneError::field(format!("{key}.x_per_mm"), None, "missing"))?;
            (Columns { s, xyz: [Some(x), t.y_per_mm.clone(), t.z_per_mm.clone()] }, format!("{key}.s_mm"))
        }
    };
    let n = cols.s.len();
    if n > max_knots {
        return Err(SceneError::field(
            key,
            Some(n.to_string()),
            format!("has more knots than limits.max_table_knots = {max_knots}; raise the limit in [limits]"),
        ));
    }
    for (c, name) in cols.xyz.iter().zip(["x_per_mm", "y_per_mm", "z_per_mm"]) {
        if let Some(c) = c {
            if c.len() != n {
                return Err(SceneError::field(
                    format!("{key}.{name}"),
                    Some(c.len().to_string()),
                    format!("needs one value per knot of s_mm ({n})"),
                ));
            }
        }
    }
    let value = |k: usize| {
        let v = |c: &Option<Vec<f64>>| c.as_ref().map_or(0.0, |c| from_per_mm(c[k]));
        Vector3::new(v(&cols.xyz[0]), v(&cols.xyz[1]), v(&cols.xyz[2]))
    };
    let interpolation = match t.interpolation {
        InterpolationFile::Linear => Interpolation::Linear,
        InterpolationFile::Cubic => Interpolation::Cubic,
    };
    CurvatureTable::new(cols.s.iter().map(|&s| from_mm(s)).collect(), (0..n).map(value).collect(), interpolation)
        .map_err(|e| {
            let k = e.knot.min(n.saturating_sub(1));
            let shown = cols.s.get(k).map(|&s| show(from_mm(s), Unit::Mm));
            let bad_value = cols.xyz.iter().flatten().any(|c| c.get(k).is_some_and(|v| !v.is_finite()));
            let reason = if bad_value { "has a value that is not a finite number".to_string() } else { e.reason };
            SceneError::field(format!("{origin}[{k}]"), shown, reason)
        })
}

/// The columns of a CSV table (header row with the column names; `#` starts a comment line).
fn csv_columns(text: &str, what: &str, max_knots: usize) -> Result<Columns> {
    let mut lines = text.lines().filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty());
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').map(str::trim).collect();
    let index = |name: &str| header.iter().position(|h| *h == name);
    let s_col = index("s_mm").ok_or_else(|| SceneError::field(what, None, "has no s_mm column in its header"))?;
    let x_col =
        index("x_per_mm").ok_or_else(|| SceneError::field(what, None, "has no x_per_mm column in its header"))?;
    let cols = [Some(x_col), index("y_per_mm"), index("z_per_mm")];
    let mut out = Columns { s: Vec::new(), xyz: cols.map(|c| c.map(|_| Vec::new())) };
    for (row, line) in lines.enumerate() {
        if row >= max_knots {
            return Err(SceneError::field(
                what,
                None,
                format!("has more rows than limits.max_table_knots = {max_knots}; raise the limit in [limits]"),
            ));
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let number = |c: usize, name: &str| -> Result<f64> {
            let f = fields.get(c).copied().unwrap_or("");
            f.parse::<f64>().map_err(|_| {
                SceneError::field(format!("{what} row {row} ({name})"), Some(f.to_string()), "is not a number")
            })
        };
        out.s.push(number(s_col, "s_mm")?);
        for (k, name) in ["x_per_mm", "y_per_mm", "z_per_mm"].iter().enumerate() {
            if let (Some(c), Some(v)) = (cols[k], out.xyz[k].as_mut()) {
                v.push(number(c, name)?);
            }
        }
    }
    Ok(out)
}
