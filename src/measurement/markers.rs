//! Measured markers (CSV): per row the actuator inputs and the measured tip position, optionally
//! the measured tip tangent. A [`ColumnMap`] in the scene names the columns, so files such as the
//! Dupont-lab EM data load as they are. A column name may start with `-` to negate it.
//!
//! Native default columns: `alpha_deg_<tube name>`, `beta_mm_<tube name>`, `tip_x_mm`,
//! `tip_y_mm`, `tip_z_mm` (optional `tangent_x`, `tangent_y`, `tangent_z`).

use super::error::MeasurementError;
use crate::units::{from_mm, to_mm, DEG};
use cannula_core::tolerance::LENGTH_EPS;
use cannula_core::{Configuration, Robot};

type Result<T> = std::result::Result<T, MeasurementError>;
use nalgebra::Vector3;
use serde::Deserialize;

/// Which CSV columns hold what. Every list has one entry per tube (outermost first) or per axis.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColumnMap {
    /// Rotation columns in degrees.
    pub alpha_deg: Option<Vec<String>>,
    /// Rotation columns in radians.
    pub alpha_rad: Option<Vec<String>>,
    /// Translation columns in millimetres (β_i, ≤ 0).
    pub beta_mm: Option<Vec<String>>,
    /// Measured tip position columns in millimetres (x, y, z).
    pub tip_mm: Option<Vec<String>>,
    /// Measured tip tangent columns (unit vector; `-col` negates).
    pub tangent: Option<Vec<String>>,
    /// A measured axis fixed to the distal tube, across the tangent (unit vector; `-col`
    /// negates), e.g. an EM sensor's y axis: gives the tip's roll.
    pub roll_axis: Option<Vec<String>>,
    /// Time column \[s\] (used for direction of motion).
    pub time_s: Option<String>,
    /// Measured points along the backbone (besides the tip).
    pub points: Option<Vec<PointColumns>>,
}

/// Columns of one measured backbone point: its arc length, constant (`s_mm`) or per row
/// (`s_column`, in mm), and its position (`xyz_mm`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointColumns {
    /// Arc length of the point for every row \[mm\].
    pub s_mm: Option<f64>,
    /// Column with the point's arc length \[mm\].
    pub s_column: Option<String>,
    /// Position columns \[mm\] (x, y, z).
    pub xyz_mm: Vec<String>,
}

/// A measured point at a known arc length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredPoint {
    /// Arc length from the plate \[m\].
    pub s: f64,
    /// Measured position \[m\].
    pub position: Vector3<f64>,
}

/// One measured row.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// 0-based data row in the file.
    pub row: usize,
    /// Time \[s\] if the file has one.
    pub time: Option<f64>,
    /// Actuator inputs (SI).
    pub config: Configuration,
    /// Measured tip \[m\].
    pub tip: Vector3<f64>,
    /// Measured unit tip tangent, if given.
    pub tangent: Option<Vector3<f64>>,
    /// Measured unit axis fixed to the distal tube (its roll), if given.
    pub roll_axis: Option<Vector3<f64>>,
    /// Measured points at known arc lengths.
    pub points: Vec<MeasuredPoint>,
}

impl Marker {
    /// This row expressed in the model (robot) frame, for a registration `reg` that maps the
    /// model frame onto the measurement frame: positions through reg⁻¹, the tangent rotated.
    pub fn in_model_frame(&self, reg: &super::registration::Rigid) -> Marker {
        let inv = reg.inverse();
        Marker {
            tip: inv.apply(&self.tip),
            tangent: self.tangent.map(|t| inv.rotation * t),
            roll_axis: self.roll_axis.map(|t| inv.rotation * t),
            points: self.points.iter().map(|p| MeasuredPoint { s: p.s, position: inv.apply(&p.position) }).collect(),
            ..self.clone()
        }
    }
}

/// Parses rows `rows` (all if `None`; syntax `a..b` or `i,j,k`) of a marker CSV; more than
/// `max_rows` selected rows, or a selection beyond the file's rows, is an error.
pub fn parse(
    text: &str,
    file: &str,
    map: &ColumnMap,
    robot: &Robot,
    rows: Option<&str>,
    max_rows: usize,
) -> Result<Vec<Marker>> {
    let err = |reason: String| MeasurementError::Data { file: file.to_string(), reason };
    let names: Vec<String> = robot.tubes().iter().map(|t| t.name.clone()).collect();
    let default = |prefix: &str| names.iter().map(|n| format!("{prefix}{n}")).collect::<Vec<_>>();
    let (alpha_cols, alpha_scale) = match (&map.alpha_rad, &map.alpha_deg) {
        (Some(c), _) => (c.clone(), 1.0),
        (None, Some(c)) => (c.clone(), DEG),
        (None, None) => (default("alpha_deg_"), DEG),
    };
    let beta_cols = map.beta_mm.clone().unwrap_or_else(|| default("beta_mm_"));
    let tip_cols = map.tip_mm.clone().unwrap_or_else(|| vec!["tip_x_mm".into(), "tip_y_mm".into(), "tip_z_mm".into()]);
    for (what, cols, want) in
        [("alpha", &alpha_cols, names.len()), ("beta_mm", &beta_cols, names.len()), ("tip_mm", &tip_cols, 3)]
    {
        if cols.len() != want {
            return Err(err(format!("column map {what} has {} entries, need {want}", cols.len())));
        }
    }
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
    let header: Vec<String> =
        rdr.headers().map_err(|e| err(format!("header: {e}")))?.iter().map(|s| s.to_string()).collect();
    let col = |name: &str| -> Result<(usize, f64)> {
        let (neg, bare) = match name.strip_prefix('-') {
            Some(b) => (-1.0, b),
            None => (1.0, name),
        };
        header
            .iter()
            .position(|h| h == bare)
            .map(|i| (i, neg))
            .ok_or_else(|| err(format!("no column {bare:?} (columns: {})", header.join(", "))))
    };
    let idx = |cols: &[String]| cols.iter().map(|c| col(c)).collect::<Result<Vec<_>>>();
    let (ia, ib, it) = (idx(&alpha_cols)?, idx(&beta_cols)?, idx(&tip_cols)?);
    let triple = |key: &str, c: &Option<Vec<String>>| -> Result<Option<Vec<(usize, f64)>>> {
        match c {
            Some(c) if c.len() == 3 => Ok(Some(idx(c)?)),
            Some(c) => Err(err(format!("column map {key} has {} entries, need 3", c.len()))),
            None => Ok(None),
        }
    };
    let itan = triple("tangent", &map.tangent)?;
    let iroll = triple("roll_axis", &map.roll_axis)?;
    let itime = map.time_s.as_deref().map(col).transpose()?;
    let mut ipoints = Vec::new();
    for (k, p) in map.points.iter().flatten().enumerate() {
        if p.xyz_mm.len() != 3 {
            return Err(err(format!("column map points[{k}].xyz_mm has {} entries, need 3", p.xyz_mm.len())));
        }
        let s = match (&p.s_mm, &p.s_column) {
            (Some(s), None) if s.is_finite() && *s >= 0.0 => Ok(*s),
            (None, Some(c)) => Err(col(c)?),
            _ => return Err(err(format!("column map points[{k}]: give one of s_mm (≥ 0) or s_column"))),
        };
        ipoints.push((s, idx(&p.xyz_mm)?));
    }
    let wanted = rows.map(RowSelection::parse).transpose().map_err(|r| err(format!("rows: {r}")))?;
    let mut out = Vec::new();
    let mut data_rows = 0;
    for (r, rec) in rdr.records().enumerate() {
        data_rows = r + 1;
        if wanted.as_ref().is_some_and(|w| !w.contains(r)) {
            continue;
        }
        if out.len() == max_rows {
            return Err(err(format!(
                "more than {max_rows} rows selected (the limit limits.max_configurations; select fewer with markers.rows or raise it)"
            )));
        }
        let rec = rec.map_err(|e| err(format!("row {r}: {e}")))?;
        let get = |(i, s): (usize, f64)| -> Result<f64> {
            let v: f64 =
                rec.get(i).ok_or_else(|| err(format!("row {r}: missing column {}", header[i])))?.parse().map_err(
                    |_| err(format!("row {r}, column {}: not a number: {:?}", header[i], rec.get(i).unwrap_or(""))),
                )?;
            if !v.is_finite() {
                return Err(err(format!("row {r}, column {}: not finite", header[i])));
            }
            Ok(s * v)
        };
        let alpha = ia.iter().map(|&c| get(c).map(|v| v * alpha_scale)).collect::<Result<Vec<_>>>()?;
        let beta = ib.iter().map(|&c| get(c).map(from_mm)).collect::<Result<Vec<_>>>()?;
        let config = Configuration { alpha, beta };
        config.validate(robot).map_err(|e| err(format!("row {r}: {e}")))?;
        let tip = Vector3::new(get(it[0])?, get(it[1])?, get(it[2])?) * from_mm(1.0);
        let unit = |what: &str, cols: &Option<Vec<(usize, f64)>>| -> Result<Option<Vector3<f64>>> {
            let Some(c) = cols else { return Ok(None) };
            let v = Vector3::new(get(c[0])?, get(c[1])?, get(c[2])?);
            if v.norm() == 0.0 || !v.norm().is_finite() {
                let names: Vec<&str> = c.iter().map(|&(i, _)| header[i].as_str()).collect();
                return Err(err(format!("row {r}, columns {}: the {what} is zero", names.join(", "))));
            }
            Ok(Some(v.normalize()))
        };
        let tangent = unit("tangent", &itan)?;
        let roll_axis = unit("roll axis", &iroll)?;
        let time = itime.map(get).transpose()?;
        let mut points = Vec::new();
        for (s, c) in &ipoints {
            let s = match s {
                Ok(v) => *v,
                Err(sc) => get(*sc)?,
            };
            let s = from_mm(s);
            let length = config.layout(robot).length();
            if s > length + LENGTH_EPS {
                return Err(err(format!(
                    "row {r}: point at s = {} mm is beyond the tip (robot length {} mm)",
                    to_mm(s),
                    to_mm(length)
                )));
            }
            points.push(MeasuredPoint { s, position: Vector3::new(get(c[0])?, get(c[1])?, get(c[2])?) * from_mm(1.0) });
        }
        out.push(Marker { row: r, time, config, tip, tangent, roll_axis, points });
    }
    if let Some(w) = &wanted {
        w.within(data_rows, "the file").map_err(|r| err(format!("markers.rows {r}")))?;
    }
    if out.is_empty() {
        return Err(err("no rows selected".into()));
    }
    Ok(out)
}

/// A row selection: `a..b` (half-open) or a comma-separated list of 0-based rows.
#[derive(Debug, Clone, PartialEq)]
pub enum RowSelection {
    /// Rows a ≤ r < b.
    Range(usize, usize),
    /// Explicit rows.
    List(Vec<usize>),
}

impl RowSelection {
    /// Parses `a..b` or `i,j,k`.
    pub fn parse(spec: &str) -> std::result::Result<RowSelection, String> {
        if let Some((a, b)) = spec.split_once("..") {
            let a: usize = a.trim().parse().map_err(|_| format!("bad start in {spec:?}"))?;
            let b: usize = b.trim().parse().map_err(|_| format!("bad end in {spec:?}"))?;
            if b <= a {
                return Err(format!("{spec:?} selects no row (a..b needs a < b)"));
            }
            return Ok(RowSelection::Range(a, b));
        }
        spec.split(',')
            .map(|x| x.trim().parse().map_err(|_| format!("bad row {x:?} in {spec:?}")))
            .collect::<std::result::Result<_, _>>()
            .map(RowSelection::List)
    }

    /// The largest row this selection names.
    pub fn last(&self) -> Option<usize> {
        match self {
            RowSelection::Range(_, b) => b.checked_sub(1),
            RowSelection::List(l) => l.iter().max().copied(),
        }
    }

    /// An error naming the first row at or beyond `len` (rows of `what`), if any.
    pub fn within(&self, len: usize, what: &str) -> std::result::Result<(), String> {
        match self.last() {
            Some(l) if l >= len => Err(format!("selects row {l}, but {what} has {len} rows (0..{len})")),
            _ => Ok(()),
        }
    }

    /// The selected rows among `0..len`, ascending.
    pub fn indices(&self, len: usize) -> Vec<usize> {
        (0..len).filter(|&i| self.contains(i)).collect()
    }

    /// The selection of exactly `rows`, written as the scene syntax parses it (`a..b` when
    /// contiguous, else `i,j,k`).
    pub fn text_of(rows: &[usize]) -> String {
        match (rows.first(), rows.last()) {
            (Some(&a), Some(&b)) if b + 1 - a == rows.len() && rows.windows(2).all(|w| w[1] == w[0] + 1) => {
                format!("{a}..{}", b + 1)
            }
            _ => rows.iter().map(|r| r.to_string()).collect::<Vec<_>>().join(","),
        }
    }

    /// Whether row `i` is selected.
    pub fn contains(&self, i: usize) -> bool {
        match self {
            RowSelection::Range(a, b) => i >= *a && i < *b,
            RowSelection::List(l) => l.contains(&i),
        }
    }
}
