//! A small plot drawn into a 2D view: a box shaped to its panel, with numbered axes, tick
//! labels, axis titles and a legend, and a mapping from data units into it. Used where Rerun's
//! plots cannot serve: their x axis is always the time panel's timeline, while the profiles
//! need x = s and the hysteresis loop x = the swept input, next to the step plots.

use super::RecResult;
use crate::units::number;
use rerun::RecordingStream;

/// Room around the plot box for tick labels and axis titles [view units]: left, right, top,
/// bottom (2D views have +y down; the legend, if any, sits in the bottom margin, off the data).
const MARGIN: [f64; 4] = [18.0, 6.0, 12.0, 18.0];
/// Extra bottom margin for a legend row.
const LEGEND_ROW: f64 = 8.0;
/// The box's shorter side [view units]; the longer follows the panel's aspect.
const SIDE: f64 = 60.0;

/// Axes and the mapping of one plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    x: (f64, f64),
    y: (f64, f64),
    xt: Vec<f64>,
    yt: Vec<f64>,
    /// Width and height of the plot box [view units].
    w: f64,
    h: f64,
    /// Legend rows below the box.
    legend_rows: usize,
}

/// Round tick values covering [lo, hi]: about five, at 1, 2 or 5 × 10^k (or `step` if given).
pub fn ticks(lo: f64, hi: f64, step: Option<f64>) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![if lo.is_finite() { lo } else { 0.0 }];
    }
    let step = step.unwrap_or_else(|| {
        let raw = (hi - lo) / 5.0;
        let mag = 10f64.powf(raw.log10().floor());
        [1.0, 2.0, 5.0, 10.0].iter().map(|f| f * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag)
    });
    let first = (lo / step).floor() * step;
    let n = ((hi - first) / step).ceil().clamp(1.0, 50.0) as usize;
    (0..=n).map(|k| first + k as f64 * step).collect()
}

impl Chart {
    /// A chart covering x in `x` and y in `y` (extended to round ticks; `y_step` forces the
    /// y tick spacing, e.g. 90° for angles).
    pub fn new(x: (f64, f64), y: (f64, f64), y_step: Option<f64>) -> Chart {
        let (xt, yt) = (ticks(x.0, x.1, None), ticks(y.0, y.1, y_step));
        let span = |t: &[f64], r: (f64, f64)| (t[0].min(r.0), t[t.len() - 1].max(r.1));
        Chart { x: span(&xt, x), y: span(&yt, y), xt, yt, w: 100.0, h: SIDE, legend_rows: 0 }
    }

    /// The same chart with its box shaped so that the view's bounds fill a panel of `aspect`
    /// (width / height), with room for `legend_rows` legend rows below it.
    pub fn fitted(mut self, aspect: f64, legend_rows: usize) -> Chart {
        let aspect = if aspect.is_finite() && aspect > 0.05 { aspect } else { 1.6 };
        self.legend_rows = legend_rows;
        let (mx, my) = (MARGIN[0] + MARGIN[1], MARGIN[2] + MARGIN[3] + LEGEND_ROW * legend_rows as f64);
        // (w + mx) / (h + my) = aspect, the shorter side SIDE.
        let w = aspect * (SIDE + my) - mx;
        if w >= SIDE {
            (self.w, self.h) = (w, SIDE);
        } else {
            (self.w, self.h) = (SIDE, (SIDE + mx) / aspect - my);
        }
        self
    }

    /// Data → view units.
    pub fn map(&self, x: f64, y: f64) -> [f32; 2] {
        let fx = (x - self.x.0) / (self.x.1 - self.x.0).max(1e-300);
        let fy = (y - self.y.0) / (self.y.1 - self.y.0).max(1e-300);
        [(fx * self.w) as f32, (self.h - fy * self.h) as f32]
    }

    /// View units → data (the inverse of [`Self::map`]).
    pub fn unmap(&self, p: [f32; 2]) -> (f64, f64) {
        let fx = p[0] as f64 / self.w;
        let fy = (self.h - p[1] as f64) / self.h;
        (self.x.0 + fx * (self.x.1 - self.x.0), self.y.0 + fy * (self.y.1 - self.y.0))
    }

    /// The view bounds [x0, x1, y0, y1]: the box with room for labels and titles.
    pub fn bounds(&self) -> [f64; 4] {
        let legend = LEGEND_ROW * self.legend_rows as f64;
        [-MARGIN[0], self.w + MARGIN[1], -MARGIN[2], self.h + MARGIN[3] + legend]
    }

    /// The data ranges the box spans: (x, y).
    pub fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        (self.x, self.y)
    }

    /// Polylines through (x, y), broken at NaN values and, with `wrap` (a period, e.g. 360°),
    /// where consecutive values jump by more than half of it (an angle wrapping around).
    pub fn strips(&self, xs: &[f64], ys: &[f64], wrap: Option<f64>) -> Vec<Vec<[f32; 2]>> {
        let mut out = vec![Vec::new()];
        let mut prev: Option<f64> = None;
        for (&x, &y) in xs.iter().zip(ys) {
            let jump = matches!((prev, wrap), (Some(p), Some(w)) if (y - p).abs() > 0.5 * w);
            if !y.is_finite() || jump {
                out.push(Vec::new());
            }
            if y.is_finite() {
                if let Some(s) = out.last_mut() {
                    s.push(self.map(x, y));
                }
            }
            prev = y.is_finite().then_some(y);
        }
        out.retain(|s| s.len() > 1);
        out
    }

    /// The axes, ticks, tick labels and titles, static under `base`.
    pub fn axes(&self, rec: &RecordingStream, base: &str, x_title: &str, y_title: &str) -> RecResult<()> {
        let grey = rerun::Color::from(super::style::AXES);
        let (w, h) = (self.w as f32, self.h as f32);
        let mut lines = vec![vec![[0.0, 0.0], [0.0, h], [w, h]]];
        let (mut pos, mut text) = (Vec::new(), Vec::new());
        for &x in &self.xt {
            let [px, _] = self.map(x, self.y.0);
            lines.push(vec![[px, h], [px, h + 1.5]]);
            pos.push([px, h + 4.0]);
            text.push(number(x));
        }
        for &y in &self.yt {
            let [_, py] = self.map(self.x.0, y);
            lines.push(vec![[0.0, py], [-1.5, py]]);
            pos.push([-8.0, py]);
            text.push(number(y));
        }
        rec.log_static(format!("{base}/axes"), &rerun::LineStrips2D::new(lines).with_colors([grey]))?;
        rec.log_static(
            format!("{base}/ticks"),
            &rerun::Points2D::new(pos).with_radii([0.01]).with_labels(text).with_show_labels(true).with_colors([grey]),
        )?;
        rec.log_static(
            format!("{base}/titles"),
            &rerun::Points2D::new([[(self.w / 2.0) as f32, (self.h + 11.0) as f32], [4.0, -8.0]])
                .with_radii([0.01])
                .with_labels([x_title, y_title])
                .with_show_labels(true)
                .with_colors([grey]),
        )
    }

    /// A legend below the box, off the data: labelled dots in one row (the chart must be
    /// [`Self::fitted`] with a legend row), static at `path`.
    pub fn legend(&self, rec: &RecordingStream, path: &str, entries: &[([u8; 3], String)]) -> RecResult<()> {
        let n = entries.len().max(1) as f64;
        let y = (self.h + MARGIN[3] + 1.0) as f32;
        let pos: Vec<[f32; 2]> = (0..entries.len()).map(|k| [(self.w * (k as f64 + 0.5) / n) as f32, y]).collect();
        rec.log_static(
            path,
            &rerun::Points2D::new(pos)
                .with_colors(entries.iter().map(|e| rerun::Color::from(e.0)))
                .with_radii([1.0])
                .with_labels(entries.iter().map(|e| e.1.clone()))
                .with_show_labels(true),
        )
    }
}
