//! The scene builder: turns solved steps into Rerun archetypes on a [`rerun::RecordingStream`].
//! Knows nothing of files or the CLI: the caller creates the stream (file, viewer, memory) and
//! finishes it. Steps are logged as they are solved ([`Recorder`]); the layout is sent at the
//! start and again at the end, when the camera can frame every step ([`blueprint`]).
//!
//! What is drawn, one module each: the robot in 3D ([`robot`]: backbones, tips, other
//! equilibria, each tube's twist, snaps, markers), the profiles along s ([`profiles`]), the
//! plots on the step timeline ([`plots`]), the hysteresis loop ([`hysteresis`]), and the text,
//! events and colour key ([`text`]). Entity paths: [`paths`]; colours: [`style`]. Metres, Z up,
//! right-handed.

pub mod axis;
pub mod blueprint;
pub mod chart;
pub mod hysteresis;
pub mod loads;
pub mod paths;
pub mod plots;
pub mod profiles;
pub mod reach;
pub mod robot;
pub mod study;
pub mod style;
pub mod text;

use crate::scene::{Plan, Run, RunSummary, Scene, StepResult};
use rerun::RecordingStream;

/// Errors from logging.
pub type RecResult<T> = Result<T, rerun::RecordingStreamError>;

/// Application id of every recording (a blueprint must share it).
pub const APP_ID: &str = "cannula";

/// The chunk batcher of every recording: chunks are cut by size only, never by wall-clock time
/// (the default flushes every 200 ms), so the same scene gives the same chunks on every run.
pub fn batcher_config() -> rerun::log::ChunkBatcherConfig {
    rerun::log::ChunkBatcherConfig { flush_tick: std::time::Duration::MAX, ..rerun::log::ChunkBatcherConfig::DEFAULT }
}

fn f32v(v: &nalgebra::Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// The recording's step timeline: `step` for sweeps (its values are step indices, not the
/// input: that is the input timeline's, [`axis`]), else the plan's (`config`).
pub fn step_timeline(plan: &Plan) -> &str {
    if plan.input_unit.is_some() {
        "step"
    } else {
        &plan.timeline
    }
}

/// [`step_timeline`] as a timeline name (`config` if the name were not one).
pub fn step_timeline_name(plan: &Plan) -> rerun::TimelineName {
    rerun::TimelineName::try_new(step_timeline(plan)).unwrap_or_else(|_| rerun::TimelineName::from_static_str("config"))
}

/// The profile charts of a scene, shaped to the panels its layout gives them.
pub fn profile_charts(scene: &Scene) -> profiles::Charts {
    let hysteresis = hysteresis::Loop::shown(scene);
    profiles::charts(scene, &blueprint::profile_aspects(profiles::count(scene), hysteresis))
}

/// Logs a run step by step, as the steps are solved ([`crate::scene::run_streaming`]); what it
/// keeps grows by a few numbers per step (bounds, the hysteresis points, a summary row).
pub struct Recorder<'a> {
    rec: &'a RecordingStream,
    /// The whole scene (also when only its first steps are run: the layout is the scene's).
    scene: &'a Scene,
    plan: Plan,
    timeline: rerun::TimelineName,
    /// The input timeline, where the input is monotone.
    axis: Option<axis::InputAxis>,
    /// Steps of the whole scene.
    full_steps: usize,
    /// Box around every drawn backbone and the plate \[m\].
    bounds: ([f64; 3], [f64; 3]),
    /// The profile charts.
    charts: profiles::Charts,
    /// Range of each tip coordinate so far \[mm\].
    tips: Option<[(f64, f64); 3]>,
    inputs: plots::Inputs,
    hysteresis: Option<hysteresis::Loop>,
    snap_shown: bool,
    /// A snap has happened (the key names the snap markers from then on).
    snapped: bool,
    summary_rows: String,
    /// Arrow scales of the scene's loads (scenes with `[loads]`).
    load_scales: Option<loads::Scales>,
    /// The compliance ellipsoid's probe force \[N\], fixed at the first loaded step.
    probe: Option<f64>,
    /// More plots on the step timeline, below the inputs: (entity parent, title, y range).
    extra_plots: Vec<(String, String, Option<[f64; 2]>)>,
}

impl<'a> Recorder<'a> {
    /// Logs what does not depend on the steps (coordinates, plate, styles, key) and a first
    /// layout with the camera on the robot's reach. `scene` is the whole scene, also when the
    /// run covers only its first steps (`plan` is the run's): the layout stays the scene's.
    pub fn begin(rec: &'a RecordingStream, scene: &'a Scene, plan: &Plan) -> RecResult<Recorder<'a>> {
        Self::begin_with(rec, scene, plan, Vec::new())
    }

    /// [`Recorder::begin`] with more plots on the step timeline (whose series the caller logs):
    /// (entity parent, title with its unit, the y range if fixed).
    pub fn begin_with(
        rec: &'a RecordingStream,
        scene: &'a Scene,
        plan: &Plan,
        extra_plots: Vec<(String, String, Option<[f64; 2]>)>,
    ) -> RecResult<Recorder<'a>> {
        robot::begin(rec)?;
        plots::begin(rec, scene, plan)?;
        let timeline = step_timeline_name(plan);
        let n = profiles::count(scene);
        let hysteresis = hysteresis::Loop::for_sweep(scene, step_timeline(plan))
            .map(|h| h.with_aspect(blueprint::hysteresis_aspect(n)));
        let charts = profile_charts(scene);
        profiles::begin(rec, &charts)?;
        text::key(rec, scene, false)?;
        let full_steps = match scene.markers {
            Some(_) => plan.steps,
            None => scene.actuation.configurations().len(),
        };
        // Until the steps are known: a box that holds any shape of the robot.
        let reach = scene.robot.tubes().iter().map(|t| t.length()).fold(0.0, f64::max);
        let axis = axis::InputAxis::of(scene);
        let inputs = plots::Inputs::new(scene, axis.is_some());
        let r = Recorder {
            rec,
            scene,
            plan: plan.clone(),
            timeline,
            axis,
            full_steps,
            bounds: ([-0.3 * reach, -0.3 * reach, 0.0], [0.3 * reach, 0.3 * reach, reach]),
            tips: None,
            charts,
            inputs,
            load_scales: loads::Scales::of(scene),
            probe: None,
            hysteresis,
            snap_shown: false,
            snapped: false,
            summary_rows: String::new(),
            extra_plots,
        };
        r.send_layout(None)?;
        Ok(r)
    }

    /// Logs one step; `summary` holds the snaps and branch changes up to this step.
    pub fn step(&mut self, step: &StepResult, summary: &RunSummary) -> RecResult<()> {
        let rec = self.rec;
        if step.index == 0 {
            self.bounds = ([-0.005, -0.005, 0.0], [0.005, 0.005, 0.0]);
        }
        rec.set_time_sequence(self.timeline, step.index as i64);
        if let Some(a) = &self.axis {
            if let (Some(&v), Ok(name)) = (a.values.get(step.index), rerun::TimelineName::try_new(&a.timeline)) {
                rec.set_time_sequence(name, v);
            }
        }
        for sol in &step.models {
            robot::equilibria(rec, self.scene, sol)?;
            for p in &sol.selected().shape.position {
                for i in 0..3 {
                    self.bounds.0[i] = self.bounds.0[i].min(p[i]);
                    self.bounds.1[i] = self.bounds.1[i].max(p[i]);
                }
            }
            profiles::step(rec, self.scene, &self.charts, sol)?;
            let t = sol.selected().shape.tip_position().map(crate::units::to_mm);
            let r = self.tips.get_or_insert([(t.x, t.x), (t.y, t.y), (t.z, t.z)]);
            for (i, v) in [t.x, t.y, t.z].into_iter().enumerate() {
                r[i] = (r[i].0.min(v), r[i].1.max(v));
            }
        }
        if let (Some(l), Some(scales)) = (&step.loaded, &self.load_scales) {
            loads::step(rec, self.scene, scales, &mut self.probe, l)?;
            let unloaded = l.unloaded.iter().flat_map(|u| u.shape.position.iter().copied());
            for p in loads::extent(scales, l).into_iter().chain(unloaded) {
                for i in 0..3 {
                    self.bounds.0[i] = self.bounds.0[i].min(p[i]);
                    self.bounds.1[i] = self.bounds.1[i].max(p[i]);
                }
            }
        }
        let snap = step.snap.map(|si| &summary.snaps[si].snap);
        plots::step(rec, self.scene, &self.plan, step, snap.map(|s| s.energy_released), &mut self.inputs)?;
        // Snap markers live for their step only.
        match snap {
            Some(s) => {
                robot::snap(rec, self.scene, s)?;
                self.snap_shown = true;
                if !self.snapped {
                    self.snapped = true;
                    text::key(rec, self.scene, true)?;
                }
            }
            None if self.snap_shown => {
                robot::clear_snap(rec)?;
                self.snap_shown = false;
            }
            None => {}
        }
        if let Some(m) = &step.marker {
            robot::marker(rec, m, &step.models)?;
            plots::marker(rec, m, &step.models)?;
        }
        if let Some(h) = &mut self.hysteresis {
            h.step(step, snap);
        }
        text::step(rec, &self.plan, step, summary)?;
        self.summary_rows.push_str(&text::summary_rows(step));
        Ok(())
    }

    /// Logs the summary and the hysteresis loop, and sends the layout with the camera framed on
    /// every step.
    pub fn finish(self, summary: &RunSummary) -> RecResult<()> {
        text::summary(self.rec, self.scene, &self.summary_rows, summary)?;
        if let Some(h) = &self.hysteresis {
            h.finish(self.rec)?;
        }
        let top = summary.snaps.iter().map(|s| s.snap.energy_released).fold(f64::NEG_INFINITY, f64::max);
        self.send_layout(top.is_finite().then_some(top.max(1e-12)))
    }

    fn send_layout(&self, snap_energy: Option<f64>) -> RecResult<()> {
        let x_axis = match &self.axis {
            Some(a) => (a.timeline.clone(), a.title.clone(), a.range()),
            None => {
                let what = if self.plan.has_markers { "measured row" } else { "step" };
                let steps: Vec<i64> = vec![0, self.full_steps.saturating_sub(1) as i64];
                (step_timeline(&self.plan).to_string(), what.to_string(), axis::span(&steps))
            }
        };
        blueprint::send(
            self.rec,
            &blueprint::Layout {
                plan: &self.plan,
                profiles: self.charts.iter().map(|(k, t, c)| (*k, *t, c.bounds())).collect(),
                tip_ranges: self.tips,
                key_entries: text::key_len(self.scene),
                hysteresis: self.hysteresis.as_ref().map(|h| h.view_bounds()),
                inputs: self.inputs.views(&self.plan),
                extra: self.extra_plots.clone(),
                snap_energy: plots::has_snap_energy(self.scene).then_some(snap_energy),
                x_axis,
                camera: blueprint::camera(self.bounds.0, self.bounds.1),
            },
        )
    }
}

/// Logs a collected run into `rec` (begin, every step, finish).
pub fn build(rec: &RecordingStream, scene: &Scene, run: &Run) -> RecResult<()> {
    let summary = run.summary();
    let mut r = Recorder::begin(rec, scene, &summary.plan)?;
    for step in &run.steps {
        r.step(step, &summary)?;
    }
    r.finish(&summary)
}
