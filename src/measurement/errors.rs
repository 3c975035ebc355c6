//! Model-versus-measurement errors: tip position (mm and % of length) and tip tangent (deg).

use super::markers::Marker;
use super::registration::Rigid;
use super::stats::{stats, Stats};
use crate::units::{to_deg, to_mm};
use cannula_core::Equilibrium;
use nalgebra::Vector3;

/// What a model predicted for one marker row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Tip position [m].
    pub tip: Vector3<f64>,
    /// Unit tip tangent.
    pub tangent: Vector3<f64>,
    /// Robot length (arc length to the tip) [m].
    pub length: f64,
}

/// Error statistics of a set of rows.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ErrorStats {
    /// Rows compared.
    pub rows: usize,
    /// Tip position error [mm].
    pub tip_mm: Stats,
    /// Tip error in % of the row's robot length.
    pub tip_percent_length: Stats,
    /// Tangent error [deg] (rows with a measured tangent).
    pub tangent_deg: Option<Stats>,
}

/// The errors of one row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowError {
    /// |R p + t − measured tip| [mm].
    pub tip_mm: f64,
    /// The same in % of the robot length.
    pub percent_length: f64,
    /// Angle between the registered model tangent and the measured one [deg], if measured.
    pub tangent_deg: Option<f64>,
}

impl Prediction {
    /// Tip position, tangent and length of an equilibrium.
    pub fn of(e: &Equilibrium) -> Prediction {
        Prediction {
            tip: e.shape.tip_position(),
            tangent: e.shape.tip_frame().column(2).into_owned(),
            length: e.shape.length(),
        }
    }

    /// This prediction's errors against marker `m` after registration `reg` (the one error
    /// computation of the project).
    pub fn error(&self, m: &Marker, reg: &Rigid) -> RowError {
        let e = (reg.apply(&self.tip) - m.tip).norm();
        RowError {
            tip_mm: to_mm(e),
            percent_length: e / self.length * 100.0,
            tangent_deg: m.tangent.map(|t| to_deg((reg.rotation * self.tangent).dot(&t).clamp(-1.0, 1.0).acos())),
        }
    }
}

/// Statistics of row errors.
pub fn summarize(rows: &[RowError]) -> ErrorStats {
    let tip: Vec<f64> = rows.iter().map(|r| r.tip_mm).collect();
    let pct: Vec<f64> = rows.iter().map(|r| r.percent_length).collect();
    let tan: Vec<f64> = rows.iter().filter_map(|r| r.tangent_deg).collect();
    ErrorStats {
        rows: rows.len(),
        tip_mm: stats(&tip),
        tip_percent_length: stats(&pct),
        tangent_deg: (!tan.is_empty()).then(|| stats(&tan)),
    }
}

/// Tip and tangent errors of `pred` against `markers` after registration `reg`.
pub fn errors(pred: &[Prediction], markers: &[&Marker], reg: &Rigid) -> ErrorStats {
    summarize(&pred.iter().zip(markers).map(|(p, m)| p.error(m, reg)).collect::<Vec<_>>())
}
