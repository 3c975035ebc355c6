//! The hysteresis loop of an up-and-back sweep: the tip's azimuth about the z axis (degrees,
//! unwrapped) against the swept input, the up branch red and the down branch blue, each snap a
//! grey jump. Drawn in a 2D view with its own numbered axes (Rerun's plots take their x axis from
//! the time panel, which here is the step timeline), and a cursor on the current step.

use super::chart::Chart;
use super::paths;
use super::style::{DOWN, UP};
use super::RecResult;
use crate::scene::StepResult;
use crate::units::{to_deg, Unit};
use cannula_core::ModelKind;
use rerun::RecordingStream;

/// The loop being collected.
#[derive(Debug, Clone)]
pub struct Loop {
    unit: Unit,
    /// Step of the turnaround (last step of the up branch).
    turn: usize,
    /// (input in `unit`, azimuth [deg]) per step.
    points: Vec<(f64, f64)>,
    /// Steps at which the robot snapped.
    snaps: Vec<usize>,
    /// The input's range in `unit`.
    x_range: (f64, f64),
    /// The step timeline.
    timeline: String,
}

impl Loop {
    /// A loop for a sweep through `values` [SI] that turns around (an up-and-back sweep).
    pub fn for_sweep(values: &[f64], unit: Option<&str>, timeline: &str) -> Option<Loop> {
        let unit = unit.and_then(Unit::from_key).unwrap_or(Unit::Rad);
        let (mut lo, mut hi, mut turn) = (f64::INFINITY, f64::NEG_INFINITY, 0);
        for (k, &v) in values.iter().enumerate() {
            lo = lo.min(v);
            if v > hi {
                hi = v;
                turn = k;
            }
        }
        let back = turn > 0 && turn + 1 < values.len();
        back.then(|| Loop {
            unit,
            turn,
            points: Vec::new(),
            snaps: Vec::new(),
            x_range: (unit.from_si(lo), unit.from_si(hi)),
            timeline: timeline.to_string(),
        })
    }

    /// Takes one step (the bending-and-torsion model's tip, else the first model's).
    pub fn step(&mut self, st: &StepResult) {
        let sol = st.models.iter().find(|s| s.model == ModelKind::BendingTorsion).unwrap_or(&st.models[0]);
        let tip = sol.selected().shape.tip_position();
        let mut az = to_deg(tip.y.atan2(tip.x));
        if let Some(&(_, prev)) = self.points.last() {
            az += 360.0 * ((prev - az) / 360.0).round();
        }
        self.points.push((self.unit.from_si(st.input_value.unwrap_or(0.0)), az));
        if st.snap.is_some() {
            self.snaps.push(st.index);
        }
    }

    /// The chart of the loop (its ranges known once every step is in).
    fn chart(&self) -> Chart {
        let lo = self.points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = self.points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let y = if lo.is_finite() && hi > lo { (lo, hi) } else { (lo - 1.0, lo + 1.0) };
        Chart::new(self.x_range, y, None)
    }

    /// The view's bounds.
    pub fn view_bounds(&self) -> [f64; 4] {
        self.chart().bounds()
    }

    /// Draws the axes, both branches, the jumps and the cursor.
    pub fn finish(&self, rec: &RecordingStream) -> RecResult<()> {
        if self.points.is_empty() {
            return Ok(());
        }
        let chart = self.chart();
        let map = |(x, y): (f64, f64)| chart.map(x, y);
        let grey = rerun::Color::from_rgb(90, 90, 90);
        chart.axes(rec, paths::HYSTERESIS, &format!("swept input [{}]", self.unit.key()), "tip azimuth [deg]")?;
        chart.legend(
            rec,
            &format!("{}/legend", paths::HYSTERESIS),
            &[(UP, "up".to_string()), (DOWN, "down".to_string()), ([90, 90, 90], "snap".to_string())],
        )?;
        // Branches, split at the snaps; the jumps between them.
        for (name, range, color) in [("up", 0..self.turn + 1, UP), ("down", self.turn..self.points.len(), DOWN)] {
            let mut strips: Vec<Vec<[f32; 2]>> = vec![Vec::new()];
            let mut jumps = (Vec::new(), Vec::new());
            for k in range {
                if self.snaps.contains(&k) && k > 0 {
                    let (a, b) = (map(self.points[k - 1]), map(self.points[k]));
                    jumps.0.push(a);
                    jumps.1.push([b[0] - a[0], b[1] - a[1]]);
                    strips.push(Vec::new());
                }
                if let Some(s) = strips.last_mut() {
                    s.push(map(self.points[k]));
                }
            }
            strips.retain(|s| s.len() > 1);
            rec.log_static(
                format!("{}/{name}", paths::HYSTERESIS),
                &rerun::LineStrips2D::new(strips)
                    .with_colors([color])
                    .with_radii([rerun::Radius::new_ui_points(2.0)])
                    .with_labels([format!("{name} branch")])
                    .with_show_labels(false),
            )?;
            rec.log_static(
                format!("{}/{name}_snaps", paths::HYSTERESIS),
                &rerun::Arrows2D::from_vectors(jumps.1)
                    .with_origins(jumps.0)
                    .with_colors([grey])
                    .with_radii([rerun::Radius::new_ui_points(1.0)]),
            )?;
        }
        // The current step, on the step timeline.
        let steps: Vec<i64> = (0..self.points.len() as i64).collect();
        let cursor: Vec<[f32; 2]> = self.points.iter().map(|&p| map(p)).collect();
        rec.log_static(
            format!("{}/current", paths::HYSTERESIS),
            &rerun::Points2D::update_fields()
                .with_colors([rerun::Color::from_rgb(250, 250, 250)])
                .with_radii([rerun::Radius::new_ui_points(6.0)]),
        )?;
        rec.send_columns(
            format!("{}/current", paths::HYSTERESIS),
            [rerun::TimeColumn::new_sequence(
                rerun::TimelineName::try_new(&self.timeline)
                    .unwrap_or_else(|_| rerun::TimelineName::from_static_str("config")),
                steps,
            )],
            rerun::Points2D::new(cursor).columns_of_unit_batches()?,
        )
    }
}
