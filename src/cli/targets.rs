//! A target CSV for `cannula reach --targets FILE`: a header naming `x_mm,y_mm,z_mm` (and
//! optionally `dir_x,dir_y,dir_z`, the tip direction), one target per row, in the plate frame.
//! Errors name the file, the row (1-based, the header is row 1), the column and the value.

use super::files::read_text;
use anyhow::{bail, Context, Result};
use nalgebra::Vector3;
use std::path::Path;

/// Most targets a file may hold.
pub const MAX_TARGETS: usize = 100_000;

/// One row: the position \[m\] and the direction, if the file has one.
pub type Row = (Vector3<f64>, Option<Vector3<f64>>);

/// The targets of `path` (at most `max_mib` MiB and [`MAX_TARGETS`] rows).
pub fn read(path: &Path, max_mib: u64) -> Result<Vec<Row>> {
    let text = read_text(path, "target file", max_mib)?;
    let shown = path.display();
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) =
        lines.next().with_context(|| format!("{shown}: no header (x_mm,y_mm,z_mm[,dir_x,dir_y,dir_z])"))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let column = |name: &str| names.iter().position(|n| *n == name);
    let pos = ["x_mm", "y_mm", "z_mm"].map(column);
    let dir = ["dir_x", "dir_y", "dir_z"].map(column);
    if pos.iter().any(Option::is_none) {
        bail!("{shown}: the header {header:?} must name x_mm, y_mm and z_mm");
    }
    let with_dir = dir.iter().filter(|c| c.is_some()).count();
    if with_dir != 0 && with_dir != 3 {
        bail!("{shown}: the header {header:?} names some of dir_x, dir_y, dir_z: give all three or none");
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let row = i + 1;
        if rows.len() == MAX_TARGETS {
            bail!("{shown}: more than {MAX_TARGETS} targets");
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let cell = |c: Option<usize>, name: &str, unit: &str| -> Result<f64> {
            let c = c.expect("checked with the header");
            let text = cells.get(c).with_context(|| format!("{shown}: row {row}: no {name} (column {})", c + 1))?;
            let v: f64 = text
                .parse()
                .with_context(|| format!("{shown}: row {row}: {name} = {text:?} is not a number [{unit}]"))?;
            if !v.is_finite() {
                bail!("{shown}: row {row}: {name} = {v} {unit}: must be finite");
            }
            Ok(v)
        };
        let p =
            Vector3::new(cell(pos[0], "x_mm", "mm")?, cell(pos[1], "y_mm", "mm")?, cell(pos[2], "z_mm", "mm")?) * 1e-3;
        let d = if with_dir == 3 {
            let d = Vector3::new(cell(dir[0], "dir_x", "1")?, cell(dir[1], "dir_y", "1")?, cell(dir[2], "dir_z", "1")?);
            if d.norm() < 1e-12 {
                bail!("{shown}: row {row}: the direction (dir_x, dir_y, dir_z) = (0, 0, 0) must not be zero");
            }
            Some(d)
        } else {
            None
        };
        rows.push((p, d));
    }
    if rows.is_empty() {
        bail!("{shown}: no targets below the header");
    }
    Ok(rows)
}
