//! Model-versus-measurement errors: tip position (mm and % of length), tip tangent (deg), and
//! with a measured roll axis the tip's roll and full orientation (deg).
//!
//! Roll: a sensor fixed to the distal tube at an unknown mounting angle measures an axis across
//! the tangent; the model's counterpart is the distal tube's material x axis. The roll of a row is
//! the angle from the (registered) model axis to the measured one about the measured tangent;
//! the mounting angle is their circular mean over the rows compared (one constant per set, as
//! the data set's README finds it) — or, for test rows, the one the training rows gave — and
//! the roll error is each row's deviation from it. The
//! orientation error is the rotation angle between the measured frame and the model's material
//! frame turned by the mounting angle.

use super::markers::Marker;
use super::registration::Rigid;
use super::stats::{stats, Stats};
use crate::units::{to_deg, to_mm, wrap_deg};
use cannula_core::models::bending_torsion::TipSolution;
use cannula_core::{Equilibrium, Layout};
use nalgebra::{Matrix3, Vector3};

/// What a model predicted for one marker row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Tip position \[m\].
    pub tip: Vector3<f64>,
    /// Unit tip tangent.
    pub tangent: Vector3<f64>,
    /// Robot length (arc length to the tip) \[m\].
    pub length: f64,
    /// The distal tube's material x axis at the tip (unit, across the tangent).
    pub roll_axis: Vector3<f64>,
}

/// Error statistics of a set of rows.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ErrorStats {
    /// Rows compared.
    pub rows: usize,
    /// Tip position error \[mm\].
    pub tip_mm: Stats,
    /// Tip error in % of the row's robot length.
    pub tip_percent_length: Stats,
    /// Tangent error \[deg\] (rows with a measured tangent).
    pub tangent_deg: Option<Stats>,
    /// Roll error about the tangent \[deg\] (rows with a measured tangent and roll axis).
    pub roll_deg: Option<Stats>,
    /// The sensor's mounting roll estimated on these rows (circular mean) \[deg\].
    pub roll_mount_deg: Option<f64>,
    /// Angle between the measured and the model tip frame (mount applied) \[deg\].
    pub orientation_deg: Option<Stats>,
}

/// The errors of one row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowError {
    /// |R p + t − measured tip| \[mm\].
    pub tip_mm: f64,
    /// The same in % of the robot length.
    pub percent_length: f64,
    /// Angle between the registered model tangent and the measured one \[deg\], if measured.
    pub tangent_deg: Option<f64>,
    /// Roll of the measured axis from the registered model axis about the measured tangent
    /// \[deg\], before the mounting angle is removed.
    pub roll_deg: Option<f64>,
    /// Measured frame and registered model frame (columns x, y, tangent), for the orientation.
    pub frames: Option<Frames>,
}

/// A measured and a model tip frame.
pub type Frames = (Matrix3<f64>, Matrix3<f64>);

/// The right-handed frame with tangent `t` and x axis `x` made orthogonal to it.
fn frame(x: &Vector3<f64>, t: &Vector3<f64>) -> Matrix3<f64> {
    let xo = (x - t * x.dot(t)).normalize();
    Matrix3::from_columns(&[xo, t.cross(&xo), *t])
}

impl Prediction {
    /// Tip position, tangent and length of an equilibrium.
    pub fn of(e: &Equilibrium) -> Prediction {
        let sh = &e.shape;
        Prediction::of_parts((sh.tip_position(), sh.tip_frame()), &sh.tube_tips, &e.tip_angles)
    }

    /// The same of a tip solution of a configuration laid out as `layout`.
    pub fn of_tip(e: &TipSolution, layout: &Layout) -> Prediction {
        Prediction::of_parts((e.tip.position, e.tip.frame), &layout.tips, &e.tip_angles)
    }

    /// From the tip position and Bishop frame, each tube's tip arc length and tip angle: the roll
    /// reference is the distal tube's material x axis.
    fn of_parts((tip, frame): (Vector3<f64>, Matrix3<f64>), tips: &[f64], tip_angles: &[f64]) -> Prediction {
        let distal = (0..tips.len()).max_by(|&a, &b| tips[a].total_cmp(&tips[b])).unwrap_or(0);
        let (sn, cs) = tip_angles.get(distal).copied().unwrap_or(0.0).sin_cos();
        Prediction {
            tip,
            tangent: frame.column(2).into_owned(),
            length: tips.iter().cloned().fold(0.0, f64::max),
            roll_axis: frame * Vector3::new(cs, sn, 0.0),
        }
    }

    /// This prediction's errors against marker `m` after registration `reg` (the one error
    /// computation of the project).
    pub fn error(&self, m: &Marker, reg: &Rigid) -> RowError {
        let e = (reg.apply(&self.tip) - m.tip).norm();
        let tangent = reg.rotation * self.tangent;
        let roll = m.tangent.zip(m.roll_axis).map(|(t, x)| {
            let a = (reg.rotation * self.roll_axis - t * (reg.rotation * self.roll_axis).dot(&t)).normalize();
            let b = (x - t * x.dot(&t)).normalize();
            (
                to_deg(t.dot(&a.cross(&b)).atan2(a.dot(&b))),
                (frame(&x, &t), frame(&(reg.rotation * self.roll_axis), &tangent)),
            )
        });
        RowError {
            tip_mm: to_mm(e),
            percent_length: e / self.length * 100.0,
            tangent_deg: m.tangent.map(|t| to_deg(tangent.dot(&t).clamp(-1.0, 1.0).acos())),
            roll_deg: roll.map(|r| r.0),
            frames: roll.map(|r| r.1),
        }
    }
}

/// Statistics of row errors; the sensor's mounting roll is `mount` \[deg\] if given (a test set
/// takes its training set's), else estimated on these rows.
pub fn summarize(rows: &[RowError], mount: Option<f64>) -> ErrorStats {
    let tip: Vec<f64> = rows.iter().map(|r| r.tip_mm).collect();
    let pct: Vec<f64> = rows.iter().map(|r| r.percent_length).collect();
    let tan: Vec<f64> = rows.iter().filter_map(|r| r.tangent_deg).collect();
    let rolls: Vec<(f64, Frames)> = rows.iter().filter_map(|r| r.roll_deg.zip(r.frames)).collect();
    let circular_mean = || {
        let (sn, cs) = rolls.iter().fold((0.0, 0.0), |(s, c), (r, _)| {
            let (a, b) = r.to_radians().sin_cos();
            (s + a, c + b)
        });
        to_deg(sn.atan2(cs))
    };
    let mount = if rolls.is_empty() { None } else { Some(mount.unwrap_or_else(circular_mean)) };
    let (roll_err, orient): (Vec<f64>, Vec<f64>) = match mount {
        Some(mu) => {
            let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), mu.to_radians()).into_inner();
            rolls
                .iter()
                .map(|(r, (meas, model))| {
                    let rel = meas * (model * turn).transpose();
                    (wrap_deg(r - mu).abs(), to_deg(((rel.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos()))
                })
                .unzip()
        }
        None => (Vec::new(), Vec::new()),
    };
    ErrorStats {
        rows: rows.len(),
        tip_mm: stats(&tip),
        tip_percent_length: stats(&pct),
        tangent_deg: (!tan.is_empty()).then(|| stats(&tan)),
        roll_deg: mount.map(|_| stats(&roll_err)),
        roll_mount_deg: mount,
        orientation_deg: mount.map(|_| stats(&orient)),
    }
}

/// Tip and orientation errors of `pred` against `markers` after registration `reg`, with the
/// sensor's mounting roll `mount` \[deg\] (None: estimated on these rows).
pub fn errors(pred: &[Prediction], markers: &[&Marker], reg: &Rigid, mount: Option<f64>) -> ErrorStats {
    summarize(&pred.iter().zip(markers).map(|(p, m)| p.error(m, reg)).collect::<Vec<_>>(), mount)
}
