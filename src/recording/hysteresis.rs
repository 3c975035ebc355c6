//! The hysteresis loop of an up-and-back rotation sweep: the tip's azimuth about the z axis
//! (degrees, unwrapped) against the swept α, the up branch red (wide) under the down branch blue
//! (narrow), so both show where they coincide, each snap a grey vertical jump at the fold's α.
//! Only rotations: the azimuth is what a rotation moves (a β or load sweep of a planar robot
//! would draw a flat line). Drawn in a 2D view with its own numbered axes (Rerun's plots take
//! their x axis from the time panel), and a cursor on the current step.

use super::chart::Chart;
use super::paths;
use super::style::{DOWN, UP};
use super::RecResult;
use crate::scene::{Actuation, Scene, StepResult};
use crate::units::{to_deg, Unit};
use cannula_core::models::loaded::LoadedInput;
use cannula_core::sweep::Snap;
use cannula_core::ModelKind;
use rerun::RecordingStream;

/// The loop being collected.
#[derive(Debug, Clone)]
pub struct Loop {
    unit: Unit,
    /// Step of the turnaround (last step of the up branch).
    turn: usize,
    /// (input in `unit`, azimuth \[deg\]) per step.
    points: Vec<(f64, f64)>,
    /// Snaps: (step, the fold's input in `unit`, azimuth before and after \[deg\]).
    snaps: Vec<(usize, f64, f64, f64)>,
    /// The input's range in `unit`.
    x_range: (f64, f64),
    /// The step timeline.
    timeline: String,
    /// The panel's aspect (width / height).
    aspect: f64,
    /// The swept input's name.
    name: String,
}

impl Loop {
    /// Whether a scene's recording has the loop (an up-and-back rotation sweep).
    pub fn shown(scene: &Scene) -> bool {
        Loop::for_sweep(scene, "").is_some()
    }

    /// A loop for a rotation sweep through `values` \[rad\] that turns around (up and back).
    pub fn for_sweep(scene: &Scene, timeline: &str) -> Option<Loop> {
        let Actuation::Sweep { values, unit, input: LoadedInput::Alpha(_), name, .. } = &scene.actuation else {
            return None;
        };
        if scene.markers.is_some() {
            return None;
        }
        let unit = *unit;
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
            aspect: 1.6,
            name: name.clone(),
        })
    }

    /// Takes one step (the bending-and-torsion model's tip, else the first model's) and the
    /// snap on the way to it, if any.
    pub fn step(&mut self, st: &StepResult, snap: Option<&Snap>) {
        let sol = st.models.iter().find(|s| s.model == ModelKind::BendingTorsion).unwrap_or(&st.models[0]);
        let near = |az: f64, prev: Option<f64>| match prev {
            Some(p) => az + 360.0 * ((p - az) / 360.0).round(),
            None => az,
        };
        let azimuth = |p: nalgebra::Vector3<f64>| to_deg(p.y.atan2(p.x));
        let prev = self.points.last().map(|p| p.1);
        if let Some(s) = snap {
            let before = near(azimuth(s.before.shape.tip_position()), prev);
            let after = near(azimuth(s.after.shape.tip_position()), Some(before));
            self.snaps.push((st.index, self.unit.from_si(s.at), before, after));
        }
        let prev = self.snaps.last().filter(|s| s.0 == st.index).map(|s| s.3).or(prev);
        let az = near(azimuth(sol.selected().shape.tip_position()), prev);
        self.points.push((self.unit.from_si(st.input_value.unwrap_or(0.0)), az));
    }

    /// The chart of the loop (its ranges known once every step is in).
    fn chart(&self) -> Chart {
        let ys = self.points.iter().map(|p| p.1).chain(self.snaps.iter().flat_map(|s| [s.2, s.3]));
        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
        let y = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            (lo - 1.0, lo + 1.0)
        } else {
            (-1.0, 1.0)
        };
        Chart::new(self.x_range, y, None).fitted(self.aspect, 1)
    }

    /// The view's bounds.
    pub fn view_bounds(&self) -> [f64; 4] {
        self.chart().bounds()
    }

    /// Shapes the chart for a panel of `aspect` (width / height).
    pub fn with_aspect(mut self, aspect: f64) -> Loop {
        self.aspect = aspect;
        self
    }

    /// Draws the axes, both branches, the jumps and the cursor.
    pub fn finish(&self, rec: &RecordingStream) -> RecResult<()> {
        if self.points.is_empty() {
            return Ok(());
        }
        let chart = self.chart();
        let map = |(x, y): (f64, f64)| chart.map(x, y);
        let grey = rerun::Color::from_rgb(90, 90, 90);
        chart.axes(rec, paths::HYSTERESIS, &format!("{} [{}]", self.name, self.unit.key()), "tip azimuth [deg]")?;
        chart.legend(
            rec,
            &format!("{}/legend", paths::HYSTERESIS),
            &[(UP, "up".to_string()), (DOWN, "down".to_string()), ([90, 90, 90], "snap".to_string())],
        )?;
        // Branches, split at the snaps: each ends at its fold and the jump is vertical there
        // (a run cut short with --until-step may not have reached the turn).
        let n = self.points.len();
        for (name, range, color, width) in
            [("up", 0..n.min(self.turn + 1), UP, 3.5), ("down", n.min(self.turn)..n, DOWN, 1.5)]
        {
            let mut strips: Vec<Vec<[f32; 2]>> = vec![Vec::new()];
            let mut jumps = (Vec::new(), Vec::new());
            for k in range {
                if let Some(&(_, at, before, after)) = self.snaps.iter().find(|s| s.0 == k && k > 0) {
                    let (a, b) = (map((at, before)), map((at, after)));
                    if let Some(s) = strips.last_mut() {
                        s.push(a);
                    }
                    jumps.0.push(a);
                    jumps.1.push([b[0] - a[0], b[1] - a[1]]);
                    strips.push(vec![b]);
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
                    .with_radii([rerun::Radius::new_ui_points(width)])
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
