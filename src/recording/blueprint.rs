//! The viewer layout, written as a blueprint store by hand (the Rust view builders cannot set
//! view properties in 0.36.3): fixed view ids, the 3D camera framed on the robot, plot legends
//! placed off the data, the time panel on the step timeline.
//!
//! Left: the 3D view over the colour key, the events and the step text. Middle: the profiles
//! φ(s), θ(s), ψ_i(s), |u|(s) in plots with numbered axes, two per row (and the hysteresis loop
//! for up-and-back rotation sweeps). Right: tip x, y, z, the inputs, snap energies and tip
//! errors, one unit per plot, every x axis over the whole run. The views are fixed by the scene,
//! so `--until-step` recordings of one sweep have the same layout.

use super::paths;
use super::RecResult;
use crate::scene::Plan;
use rerun::external::re_log_types::BlueprintActivationCommand;
use rerun::external::re_sdk_types::blueprint::{archetypes as bpa, components as bpc};
use rerun::external::uuid::Uuid;
use rerun::log::LogMsg;
use rerun::RecordingStream;

/// What the layout depends on.
#[derive(Debug, Clone)]
pub struct Layout<'a> {
    /// The run's plan (timeline, markers).
    pub plan: &'a Plan,
    /// The profile plots: (entity key, title, view bounds).
    pub profiles: Vec<(&'static str, &'static str, [f64; 4])>,
    /// The range of each tip coordinate over the run \[mm\] (x, y, z), once known.
    pub tip_ranges: Option<[(f64, f64); 3]>,
    /// Most entries of the colour key.
    pub key_entries: usize,
    /// The hysteresis view's bounds (up-and-back rotation sweeps).
    pub hysteresis: Option<[f64; 4]>,
    /// The input plots, as (entity parent, title).
    pub inputs: Vec<(String, String)>,
    /// More plots below the inputs: (entity parent, title, the y range if fixed).
    pub extra: Vec<(String, String, Option<[f64; 2]>)>,
    /// The snap-energy plot (sweeps with a potential), with the largest energy released \[J\] once
    /// a snap released any.
    pub snap_energy: Option<Option<f64>>,
    /// The x axis of every plot: (timeline, what it shows, the range shown).
    pub x_axis: (String, String, (i64, i64)),
    /// The camera: (eye position, look target) \[m\].
    pub camera: ([f32; 3], [f32; 3]),
}

/// The README's window (1600 × 900 px): the panel aspects the 2D charts are shaped for.
const WINDOW: (f64, f64) = (1600.0, 840.0);
/// Column shares of the root: left (3D and text), middle (profiles), right (plots).
const COLUMNS: [f32; 3] = [1.5, 1.3, 0.9];
/// Row shares of the middle column: each row of two profiles, then the hysteresis loop.
const PROFILE_ROW: f32 = 1.0;
/// The hysteresis loop's share.
const HYSTERESIS_ROW: f32 = 1.25;
/// A view's title bar [px].
const TITLE: f64 = 24.0;

fn middle_rows(profiles: usize, hysteresis: bool) -> (usize, f64) {
    let rows = profiles.div_ceil(2).max(1);
    let total = rows as f64 * PROFILE_ROW as f64 + if hysteresis { HYSTERESIS_ROW as f64 } else { 0.0 };
    (rows, total)
}

fn middle_width() -> f64 {
    WINDOW.0 * COLUMNS[1] as f64 / COLUMNS.iter().sum::<f32>() as f64
}

/// The aspect (width / height) of each profile's panel: rows of two, an odd last one alone
/// across the column.
pub fn profile_aspects(profiles: usize, hysteresis: bool) -> Vec<f64> {
    let (_, total) = middle_rows(profiles, hysteresis);
    let h = WINDOW.1 * PROFILE_ROW as f64 / total - TITLE;
    (0..profiles)
        .map(|i| {
            let alone = i + 1 == profiles && profiles % 2 == 1;
            let w = if alone { middle_width() } else { middle_width() / 2.0 };
            w / h
        })
        .collect()
}

/// The aspect of the hysteresis panel.
pub fn hysteresis_aspect(profiles: usize) -> f64 {
    let (_, total) = middle_rows(profiles, true);
    middle_width() / (WINDOW.1 * HYSTERESIS_ROW as f64 / total - TITLE)
}

/// A fixed id (the same file gives the same blueprint).
pub fn id(n: u128) -> Uuid {
    Uuid::from_u128(0x0ca0_0a1a_0000_4000_8000_0000_0000_0000 | n)
}

/// The fixed id of the 3D view.
pub const VIEW_3D: u128 = 1;

/// The fixed id of the root container.
pub const ROOT: u128 = 2;

/// The first fixed id of the extra plots ([`Layout::extra`]; below the ids the writer counts
/// from).
pub const EXTRA: u128 = 10;

/// A camera that frames the box [lo, hi] \[m\] from a raised oblique direction (from +x, a little
/// from +y), so that bending in the y–z plane and out of it both show.
pub fn camera(lo: [f64; 3], hi: [f64; 3]) -> ([f32; 3], [f32; 3]) {
    let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
    let r = (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt().max(0.02) * 0.5;
    let d: [f64; 3] = [1.0, 0.55, 0.45];
    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    // The view's vertical field is about 50°, its width larger: 1.9 r frames a compact box; a
    // tall one (a long straight cannula) needs its half height over tan(25°), with a margin.
    let dist = (1.9 * r).max(2.4 * 0.5 * (hi[2] - lo[2]));
    let eye = [c[0] + dist * d[0] / n, c[1] + dist * d[1] / n, c[2] + dist * d[2] / n];
    (eye.map(|v| v as f32), c.map(|v| v as f32))
}

/// Writes views and containers into a blueprint store.
pub struct Writer<'a> {
    bp: &'a RecordingStream,
    next: u128,
}

impl Writer<'_> {
    /// A view of `class` showing `origin`.
    pub fn view(&mut self, class: &str, name: &str, origin: &str) -> RecResult<String> {
        self.next += 1;
        let path = format!("view/{}", id(self.next));
        self.view_with_id(path.clone(), class, name, origin)?;
        Ok(path)
    }

    /// A view with a given entity path.
    pub fn view_with_id(&self, path: String, class: &str, name: &str, origin: &str) -> RecResult<String> {
        self.bp.log(
            format!("{path}/ViewContents"),
            &bpa::ViewContents::new([bpc::QueryExpression("$origin/**".into())]),
        )?;
        self.bp.log(
            path.as_str(),
            &bpa::ViewBlueprint::new(bpc::ViewClass(class.into())).with_display_name(name).with_space_origin(origin),
        )?;
        Ok(path)
    }

    /// A container of `items`.
    pub fn container(&mut self, kind: bpc::ContainerKind, items: &[String], shares: &[f32]) -> RecResult<String> {
        self.next += 1;
        self.container_with(self.next, kind, items, shares)
    }

    /// A container with a fixed id.
    pub fn container_with(
        &self,
        n: u128,
        kind: bpc::ContainerKind,
        items: &[String],
        shares: &[f32],
    ) -> RecResult<String> {
        let path = format!("container/{}", id(n));
        let mut c = bpa::ContainerBlueprint::new(kind)
            .with_contents(items.iter().map(|p| bpc::IncludedContent(p.as_str().into())));
        if !shares.is_empty() {
            c = match kind {
                bpc::ContainerKind::Horizontal => c.with_col_shares(shares.to_vec()),
                _ => c.with_row_shares(shares.to_vec()),
            };
        }
        if kind == bpc::ContainerKind::Grid {
            c = c.with_grid_columns(2u32);
        }
        self.bp.log(path.as_str(), &c)?;
        Ok(path)
    }

    /// A time-series view without a legend over its data (the colour key names the colours),
    /// its x axis fixed to `x` [timeline units].
    fn plot(&mut self, name: &str, origin: &str, x: (i64, i64)) -> RecResult<String> {
        self.next += 1;
        self.plot_with_id(self.next, name, origin, x)
    }

    /// [`Writer::plot`] with a fixed id.
    fn plot_with_id(&mut self, n: u128, name: &str, origin: &str, x: (i64, i64)) -> RecResult<String> {
        let v = self.view_with_id(format!("view/{}", id(n)), "TimeSeries", name, origin)?;
        self.bp.log(format!("{v}/PlotLegend"), &bpa::PlotLegend::new().with_visible(false))?;
        let range = rerun::datatypes::TimeRange {
            start: rerun::datatypes::TimeRangeBoundary::Absolute(rerun::datatypes::TimeInt(x.0)),
            end: rerun::datatypes::TimeRangeBoundary::Absolute(rerun::datatypes::TimeInt(x.1)),
        };
        self.bp.log(format!("{v}/TimeAxis"), &bpa::TimeAxis::new().with_view_range(bpc::TimeRange(range)))?;
        Ok(v)
    }

    /// Fixes what a 2D view shows: [x0, x1, y0, y1].
    pub fn bounds(&self, view: &str, b: [f64; 4]) -> RecResult<()> {
        self.bp.log(
            format!("{view}/VisualBounds2D"),
            &bpa::VisualBounds2D::new(bpc::VisualBounds2D(rerun::datatypes::Range2D {
                x_range: [b[0], b[1]].into(),
                y_range: [b[2], b[3]].into(),
            })),
        )
    }
}

/// A range around [lo, hi] with a margin of 8 % of the span (at least `min_pad`), so no point
/// sits on a plot's edge and the viewer has room for its ticks.
pub fn padded(lo: f64, hi: f64, min_pad: f64) -> [f64; 2] {
    let pad = (0.08 * (hi - lo)).max(min_pad);
    [lo - pad, hi + pad]
}

/// Sends the layout to `rec` (its blueprint store has a fixed id).
pub fn send(rec: &RecordingStream, l: &Layout) -> RecResult<()> {
    let (timeline, x_title, x_range) = (&l.x_axis.0, &l.x_axis.1, l.x_axis.2);
    store(rec, timeline, |w| {
        let bp = w.bp;
        // 3D view with the camera.
        let v3d = w.view_with_id(format!("view/{}", id(VIEW_3D)), "3D", "3D: backbones (m, Z up)", paths::WORLD)?;
        eye(w, &v3d, l.camera)?;
        let key = w.view("2D", "key", paths::KEY)?;
        w.bounds(&key, [-12.0, 12.0, -1.0, 2.0 * l.key_entries.max(1) as f64])?;
        let events = w.view("TextLog", "events", paths::EVENTS)?;
        use rerun::external::re_sdk_types::blueprint::datatypes::{TextLogColumn, TextLogColumnKind};
        let column = |kind, visible: bool| bpc::TextLogColumn(TextLogColumn { visible: visible.into(), kind });
        bp.log(
            format!("{events}/TextLogColumns"),
            &bpa::TextLogColumns::new().with_text_log_columns([
                column(TextLogColumnKind::EntityPath, false),
                column(TextLogColumnKind::LogLevel, false),
                column(TextLogColumnKind::Body, true),
            ]),
        )?;
        let info = w.view("TextDocument", "this step", paths::INFO)?;
        let summary = w.view("TextDocument", "summary", paths::SUMMARY)?;
        let texts = w.container(bpc::ContainerKind::Tabs, &[info, summary], &[])?;
        let bottom = w.container(bpc::ContainerKind::Horizontal, &[key, events, texts], &[1.3, 2.1, 1.1])?;
        let left = w.container(bpc::ContainerKind::Vertical, &[v3d, bottom], &[2.4, 1.2])?;
        // Profiles: rows of two.
        let mut rows = Vec::new();
        for pair in l.profiles.chunks(2) {
            let mut cells = Vec::new();
            for (key, title, bounds) in pair {
                let v = w.view("2D", title, &paths::profile_view(key))?;
                w.bounds(&v, *bounds)?;
                cells.push(v);
            }
            rows.push(w.container(bpc::ContainerKind::Horizontal, &cells, &[])?);
        }
        let mut shares = vec![PROFILE_ROW; rows.len()];
        if let Some(bounds) = l.hysteresis {
            let h = w.view("2D", "hysteresis: tip azimuth vs α", paths::HYSTERESIS)?;
            w.bounds(&h, bounds)?;
            rows.push(h);
            shares.push(HYSTERESIS_ROW);
        }
        let middle = w.container(bpc::ContainerKind::Vertical, &rows, &shares)?;
        // Step plots.
        let mut right = Vec::new();
        for (k, axis) in ['x', 'y', 'z'].into_iter().enumerate() {
            let v = w.plot(&format!("tip {axis} [mm] vs {x_title}"), &paths::tip_plot_view(axis), x_range)?;
            if let Some((lo, hi)) = l.tip_ranges.map(|r| r[k]) {
                bp.log(format!("{v}/ScalarAxis"), &bpa::ScalarAxis::new().with_range(padded(lo, hi, 0.5)))?;
            }
            right.push(v);
        }
        for (origin, title) in &l.inputs {
            right.push(w.plot(&format!("{title} vs {x_title}"), origin, x_range)?);
        }
        // Fixed ids: the first layout (sent before any step) has no input plots, and a view's
        // properties stay in the blueprint store under its id when the layout is sent again.
        for (k, (origin, title, y)) in l.extra.iter().enumerate() {
            let v = w.plot_with_id(EXTRA + k as u128, &format!("{title} vs {x_title}"), origin, x_range)?;
            if let Some(y) = y {
                bp.log(format!("{v}/ScalarAxis"), &bpa::ScalarAxis::new().with_range(*y))?;
            }
            right.push(v);
        }
        if let Some(top) = l.snap_energy {
            let v = w.plot(&format!("snap energy released [J] vs {x_title}"), paths::SNAP_ENERGY, x_range)?;
            let top = top.unwrap_or(1.0);
            bp.log(format!("{v}/ScalarAxis"), &bpa::ScalarAxis::new().with_range(padded(0.0, top, 0.0)))?;
            right.push(v);
        }
        if l.plan.has_markers {
            right.push(w.plot(&format!("tip error vs measured [mm] vs {x_title}"), "plots/tip_error_mm", x_range)?);
        }
        // The tip plots get the most height (their ticks need room).
        let shares: Vec<f32> = (0..right.len()).map(|i| if i < 3 { 1.25 } else { 0.8 }).collect();
        let right = w.container(bpc::ContainerKind::Vertical, &right, &shares)?;
        w.container_with(ROOT, bpc::ContainerKind::Horizontal, &[left, middle, right], &COLUMNS)?;
        Ok(ROOT)
    })
}

/// Points the 3D view `view`'s camera: (eye position, look target) \[m\], Z up.
pub fn eye(w: &Writer, view: &str, camera: ([f32; 3], [f32; 3])) -> RecResult<()> {
    w.bp.log(
        format!("{view}/EyeControls3D"),
        &bpa::EyeControls3D::new().with_position(camera.0).with_look_target(camera.1).with_eye_up([0.0, 0.0, 1.0]),
    )
}

/// Builds a blueprint with `build` (which returns the id of the root container it wrote), with
/// the time panel on `timeline` and the side panels collapsed, and sends it to `rec`.
pub fn store(
    rec: &RecordingStream,
    timeline: &str,
    build: impl FnOnce(&mut Writer) -> RecResult<u128>,
) -> RecResult<()> {
    let (bp, storage) = rerun::RecordingStreamBuilder::new(super::APP_ID)
        .recording_id(format!("{}-blueprint", super::APP_ID))
        .blueprint()
        .memory()?;
    bp.set_time_sequence("blueprint", 0);
    let mut w = Writer { bp: &bp, next: 100 };
    let root = build(&mut w)?;
    let root = rerun::datatypes::Uuid::from(id(root).into_bytes());
    bp.log("viewport", &bpa::ViewportBlueprint::new().with_root_container(bpc::RootContainer(root)))?;
    bp.log(
        "time_panel",
        &bpa::TimePanelBlueprint::new()
            .with_state(bpc::PanelState::Collapsed)
            .with_timeline(timeline)
            .with_play_state(bpc::PlayState::Following),
    )?;
    bp.log("blueprint_panel", &bpa::PanelBlueprint::new().with_state(bpc::PanelState::Collapsed))?;
    bp.log("selection_panel", &bpa::PanelBlueprint::new().with_state(bpc::PanelState::Collapsed))?;
    // A memory sink: flushing cannot fail for lack of a writer.
    let _ = bp.flush_blocking();
    let msgs: Vec<LogMsg> = storage.take();
    let Some(info) = bp.store_info() else { return Ok(()) };
    let blueprint_id = info.store_id.clone();
    rec.send_blueprint(msgs, BlueprintActivationCommand { blueprint_id, make_active: true, make_default: true });
    Ok(())
}
