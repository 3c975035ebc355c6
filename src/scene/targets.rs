//! `[targets]`: tip targets for `cannula reach`, in the file's units (mm, deg), in the plate
//! frame: a list of positions, a CSV file the scene names (the format of `reach --targets`), or
//! a polyline walked at a speed and sampled at a control rate (a path); optionally a tip
//! direction with its weight, the smallest stability margin, and whether to follow them as a
//! path. Work is bounded by `limits.max_configurations` (targets of a list, a file or a walk).

use super::error::SceneError;
use super::file::TargetsFile;
use super::FileReader;
use crate::units::{number, MM};
use cannula_core::reach::Target;
use nalgebra::Vector3;

type Result<T> = std::result::Result<T, SceneError>;

/// The scene's targets.
#[derive(Debug, Clone, PartialEq)]
pub struct Targets {
    /// The targets (SI; the direction normalised by the solver).
    pub targets: Vec<Target>,
    /// Follow them in order on one stable branch (`path = true`; a polyline's default).
    pub path: bool,
    /// The time of each target along a polyline walked at `speed_mm_per_s` \[s\].
    pub times: Option<Vec<f64>>,
    /// The smallest stability margin asked for (`margin`), if given.
    pub margin: Option<f64>,
}

/// Default control rate of a polyline walk \[Hz\].
pub const DEFAULT_RATE_HZ: f64 = 100.0;

/// One target row: the position \[m\] and the direction, if given.
pub type Row = (Vector3<f64>, Option<Vector3<f64>>);

/// A finite number of `key`, or an error naming it.
fn finite(key: &str, v: f64, reason: &str) -> Result<f64> {
    if !v.is_finite() {
        return Err(SceneError::field(key, Some(number(v)), reason));
    }
    Ok(v)
}

/// Three finite numbers of `key` (a point in `unit`, scaled by `scale` to SI).
fn point(key: &str, p: &[f64], scale: f64) -> Result<Vector3<f64>> {
    if p.len() != 3 {
        return Err(SceneError::field(key, None, format!("has {} numbers, expected three: [x, y, z]", p.len())));
    }
    for (k, &v) in p.iter().enumerate() {
        finite(&format!("{key}[{k}]"), v, "must be finite")?;
    }
    Ok(Vector3::new(p[0], p[1], p[2]) * scale)
}

/// A list of points of `key` [mm → m], at most `max` of them.
fn points(key: &str, list: &[Vec<f64>], max: usize) -> Result<Vec<Vector3<f64>>> {
    if list.is_empty() {
        return Err(SceneError::field(key, None, "lists no point"));
    }
    if list.len() > max {
        return Err(SceneError::field(
            key,
            None,
            format!(
                "lists {} points, more than limits.max_configurations = {max}; raise the limit in [limits]",
                list.len()
            ),
        ));
    }
    list.iter().enumerate().map(|(k, p)| point(&format!("{key}[{k}]"), p, MM)).collect()
}

/// A walked polyline: the sample points \[m\] and their times \[s\].
pub type Walk = (Vec<Vector3<f64>>, Vec<f64>);

/// The samples of a polyline walked at `speed` and sampled every `1/rate` s: the points at
/// arc length k·speed/rate along it and its last vertex, with their times \[s\]. More than `max`
/// (the count is known before anything is allocated): `Err((length [m], count))`.
pub fn walk(vertices: &[Vector3<f64>], speed: f64, rate: f64, max: usize) -> std::result::Result<Walk, (f64, f64)> {
    let length: f64 = vertices.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let spacing = speed / rate;
    let count = (length / spacing).floor() + 2.0;
    if !count.is_finite() || count > max as f64 || vertices.is_empty() {
        return Err((length, count));
    }
    let (mut out, mut times) = (Vec::with_capacity(count as usize), Vec::with_capacity(count as usize));
    let (mut k, mut start) = (0usize, 0.0);
    for w in vertices.windows(2) {
        let l = (w[1] - w[0]).norm();
        while k as f64 * spacing < start + l {
            let d = k as f64 * spacing;
            out.push(w[0] + (w[1] - w[0]) * ((d - start) / l));
            times.push(d / speed);
            k += 1;
        }
        start += l;
    }
    let last = vertices[vertices.len() - 1];
    if out.last().is_none_or(|p| (p - last).norm() > 1e-12) {
        out.push(last);
        times.push(length / speed);
    }
    Ok((out, times))
}

/// The `[targets]` section; `read` reads the CSV file it names.
pub(crate) fn targets(t: &TargetsFile, max: usize, read: &FileReader) -> Result<Targets> {
    let given = [t.positions_mm.is_some(), t.file.is_some(), t.polyline_mm.is_some()];
    if given.iter().filter(|&&g| g).count() != 1 {
        return Err(SceneError::field("targets", None, "give exactly one of positions_mm, file or polyline_mm"));
    }
    let direction = t.direction.as_deref().map(|d| point("targets.direction", d, 1.0)).transpose()?;
    if direction.is_some_and(|d| d.norm() < 1e-12) {
        return Err(SceneError::field("targets.direction", None, "must not be zero"));
    }
    let weight_mm_per_deg = t.weight_mm_per_deg.unwrap_or(1.0);
    if !(weight_mm_per_deg.is_finite() && weight_mm_per_deg >= 0.0) {
        return Err(SceneError::field(
            "targets.weight_mm_per_deg",
            Some(number(weight_mm_per_deg)),
            "must be finite and ≥ 0",
        ));
    }
    let weight = weight_mm_per_deg * MM / 1f64.to_radians();
    if let Some(m) = t.margin {
        if !(m.is_finite() && (0.0..1.0).contains(&m)) {
            return Err(SceneError::field("targets.margin", Some(number(m)), "must lie in [0, 1)"));
        }
    }
    if t.polyline_mm.is_none() && (t.speed_mm_per_s.is_some() || t.rate_hz.is_some()) {
        return Err(SceneError::field("targets", None, "speed_mm_per_s and rate_hz belong to a polyline_mm"));
    }
    let (rows, times): (Vec<Row>, Option<Vec<f64>>) = match (&t.positions_mm, &t.file, &t.polyline_mm) {
        (Some(list), ..) => (points("targets.positions_mm", list, max)?.into_iter().map(|p| (p, None)).collect(), None),
        (_, Some(f), _) => {
            let text = read(f).map_err(|why| SceneError::field("targets.file", Some(f.clone()), why))?;
            let rows = csv(&text, max).map_err(|why| SceneError::field("targets.file", Some(f.clone()), why))?;
            (rows, None)
        }
        (_, _, Some(list)) => {
            let vertices = points("targets.polyline_mm", list, max)?;
            if vertices.len() < 2 {
                return Err(SceneError::field("targets.polyline_mm", None, "needs at least two points"));
            }
            let speed = t.speed_mm_per_s.ok_or_else(|| {
                SceneError::field("targets.speed_mm_per_s", None, "missing: the speed the polyline is walked at")
            })?;
            if !(speed.is_finite() && speed > 0.0) {
                return Err(SceneError::field("targets.speed_mm_per_s", Some(number(speed)), "must be positive"));
            }
            let rate = t.rate_hz.unwrap_or(DEFAULT_RATE_HZ);
            if !(rate.is_finite() && rate > 0.0) {
                return Err(SceneError::field("targets.rate_hz", Some(number(rate)), "must be positive"));
            }
            let (samples, times) = walk(&vertices, speed * MM, rate, max).map_err(|(length, count)| {
                SceneError::field(
                    "targets.polyline_mm",
                    None,
                    format!(
                        "{} mm long, walked at speed_mm_per_s = {} and sampled at rate_hz = {}, gives {:.3e} targets, more than limits.max_configurations = {max}; lower the rate, raise the speed or the limit in [limits]",
                        number(length / MM),
                        number(speed),
                        number(rate),
                        count
                    ),
                )
            })?;
            (samples.into_iter().map(|p| (p, None)).collect(), Some(times))
        }
        _ => unreachable!("exactly one is given"),
    };
    let path = t.path.unwrap_or(t.polyline_mm.is_some());
    let targets =
        rows.into_iter().map(|(position, d)| Target { position, direction: d.or(direction), weight }).collect();
    Ok(Targets { targets, path, times, margin: t.margin })
}

/// The rows of a target CSV: a header naming `x_mm,y_mm,z_mm` (and optionally
/// `dir_x,dir_y,dir_z`), one target per row, at most `max` rows; `#` comments and blank lines
/// skipped. Errors name the row (1-based, the header is row 1), the column and the value.
pub fn csv(text: &str, max: usize) -> std::result::Result<Vec<Row>, String> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines.next().ok_or("no header (x_mm,y_mm,z_mm[,dir_x,dir_y,dir_z])")?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let column = |name: &str| names.iter().position(|n| *n == name);
    let pos = ["x_mm", "y_mm", "z_mm"].map(column);
    let dir = ["dir_x", "dir_y", "dir_z"].map(column);
    if pos.iter().any(Option::is_none) {
        return Err(format!("the header {header:?} must name x_mm, y_mm and z_mm"));
    }
    let with_dir = dir.iter().filter(|c| c.is_some()).count();
    if with_dir != 0 && with_dir != 3 {
        return Err(format!("the header {header:?} names some of dir_x, dir_y, dir_z: give all three or none"));
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let row = i + 1;
        if rows.len() == max {
            return Err(format!("more than {max} targets"));
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let cell = |c: Option<usize>, name: &str, unit: &str| -> std::result::Result<f64, String> {
            let c = c.expect("checked with the header");
            let text = cells.get(c).ok_or_else(|| format!("row {row}: no {name} (column {})", c + 1))?;
            let v: f64 = text.parse().map_err(|_| format!("row {row}: {name} = {text:?} is not a number [{unit}]"))?;
            if !v.is_finite() {
                return Err(format!("row {row}: {name} = {v} {unit}: must be finite"));
            }
            Ok(v)
        };
        let p =
            Vector3::new(cell(pos[0], "x_mm", "mm")?, cell(pos[1], "y_mm", "mm")?, cell(pos[2], "z_mm", "mm")?) * MM;
        let d = if with_dir == 3 {
            let d = Vector3::new(cell(dir[0], "dir_x", "1")?, cell(dir[1], "dir_y", "1")?, cell(dir[2], "dir_z", "1")?);
            if d.norm() < 1e-12 {
                return Err(format!("row {row}: the direction (dir_x, dir_y, dir_z) = (0, 0, 0) must not be zero"));
            }
            Some(d)
        } else {
            None
        };
        rows.push((p, d));
    }
    if rows.is_empty() {
        return Err("no targets below the header".into());
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_walk_samples_the_polyline_at_equal_arc_lengths_and_ends_on_its_last_vertex() {
        let v = [Vector3::zeros(), Vector3::new(0.01, 0.0, 0.0), Vector3::new(0.01, 0.005, 0.0)];
        // 15 mm at 10 mm/s, 4 Hz: 2.5 mm apart, 7 samples (0 … 15 mm), times 0 … 1.5 s.
        let (p, t) = walk(&v, 0.01, 4.0, 100).unwrap();
        assert_eq!(p.len(), 7);
        for k in 1..p.len() {
            let d = (p[k] - p[k - 1]).norm();
            assert!((d - 0.0025).abs() < 1e-15, "{k}: {d}");
            assert!((t[k] - t[k - 1] - 0.25).abs() < 1e-12);
        }
        assert!((p[4] - v[1]).norm() < 1e-15 && (p[6] - v[2]).norm() < 1e-15);
        // Not on the grid: the last vertex is added at its own time.
        let (p, t) = walk(&v[..2], 0.003, 1.0, 100).unwrap();
        assert_eq!(p.len(), 5);
        assert!((t[4] - 10.0 / 3.0).abs() < 1e-12 && (p[4] - v[1]).norm() == 0.0);
        assert!(walk(&v, 0.01, 1e9, 1000).is_err());
    }
}
