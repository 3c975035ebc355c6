//! A target CSV for `cannula reach --targets FILE` (the format of [`crate::scene::targets::csv`]:
//! a header naming `x_mm,y_mm,z_mm`, optionally `dir_x,dir_y,dir_z`, one target per row, in the
//! plate frame). Errors name the file, the row (1-based, the header is row 1), the column and
//! the value.

use super::files::read_text;
use crate::scene::targets::{csv, Row};
use anyhow::{anyhow, Result};
use std::path::Path;

/// Most targets a file may hold.
pub const MAX_TARGETS: usize = 100_000;

/// The targets of `path` (at most `max_mib` MiB and [`MAX_TARGETS`] rows).
pub fn read(path: &Path, max_mib: u64) -> Result<Vec<Row>> {
    let text = read_text(path, "target file", max_mib)?;
    csv(&text, MAX_TARGETS).map_err(|why| anyhow!("{}: {why}", path.display()))
}
