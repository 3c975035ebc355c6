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

pub mod blueprint;
pub mod chart;
pub mod hysteresis;
pub mod loads;
pub mod paths;
pub mod plots;
pub mod profiles;
pub mod robot;
pub mod study;
pub mod style;
pub mod text;

use crate::scene::{Actuation, Plan, Run, RunSummary, Scene, StepResult};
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

/// Logs a run step by step, as the steps are solved ([`crate::scene::run_streaming`]); what it
/// keeps grows by a few numbers per step (bounds, the hysteresis points, a summary row).
pub struct Recorder<'a> {
    rec: &'a RecordingStream,
    scene: &'a Scene,
    plan: Plan,
    timeline: rerun::TimelineName,
    /// Box around every drawn backbone and the plate [m].
    bounds: ([f64; 3], [f64; 3]),
    /// The profile charts.
    charts: profiles::Charts,
    /// Range of each tip coordinate so far [mm].
    tips: Option<[(f64, f64); 3]>,
    inputs: plots::Inputs,
    hysteresis: Option<hysteresis::Loop>,
    snap_shown: bool,
    summary_rows: String,
    /// Arrow scales of the scene's loads (scenes with `[loads]`).
    load_scales: Option<loads::Scales>,
}

impl<'a> Recorder<'a> {
    /// Logs what does not depend on the steps (coordinates, plate, styles, key) and a first
    /// layout with the camera on the robot's reach.
    pub fn begin(rec: &'a RecordingStream, scene: &'a Scene, plan: &Plan) -> RecResult<Recorder<'a>> {
        robot::begin(rec)?;
        plots::begin(rec, scene, plan)?;
        let charts = profiles::charts(scene);
        profiles::begin(rec, scene, &charts)?;
        text::key(rec, scene)?;
        let timeline = rerun::TimelineName::try_new(&plan.timeline)
            .unwrap_or_else(|_| rerun::TimelineName::from_static_str("config"));
        let hysteresis = match &scene.actuation {
            Actuation::Sweep { values, .. } if plan.input_unit.is_some() && !plan.has_markers => {
                hysteresis::Loop::for_sweep(values, plan.input_unit.as_deref(), &plan.timeline)
            }
            _ => None,
        };
        // Until the steps are known: a box that holds any shape of the robot.
        let reach = scene.robot.tubes().iter().map(|t| t.length()).fold(0.0, f64::max);
        let r = Recorder {
            rec,
            scene,
            plan: plan.clone(),
            timeline,
            bounds: ([-0.3 * reach, -0.3 * reach, 0.0], [0.3 * reach, 0.3 * reach, reach]),
            tips: None,
            charts,
            inputs: plots::Inputs::new(scene),
            load_scales: loads::Scales::of(scene),
            hysteresis,
            snap_shown: false,
            summary_rows: String::new(),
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
            loads::step(rec, self.scene, scales, l)?;
            let unloaded = l.unloaded.iter().flat_map(|u| u.shape.position.iter().copied());
            for p in loads::extent(scales, l).into_iter().chain(unloaded) {
                for i in 0..3 {
                    self.bounds.0[i] = self.bounds.0[i].min(p[i]);
                    self.bounds.1[i] = self.bounds.1[i].max(p[i]);
                }
            }
        }
        plots::step(rec, &self.plan, step, &mut self.inputs)?;
        // Snap markers live for their step only.
        match step.snap {
            Some(si) => {
                let s = &summary.snaps[si];
                robot::snap(rec, &s.snap)?;
                plots::snap(rec, &s.snap)?;
                self.snap_shown = true;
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
            h.step(step);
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
        blueprint::send(
            self.rec,
            &blueprint::Layout {
                plan: &self.plan,
                profiles: self.charts.iter().map(|(k, t, c)| (*k, *t, c.bounds())).collect(),
                tip_ranges: self.tips,
                key_entries: text::key_entries(self.scene).len(),
                hysteresis: self.hysteresis.as_ref().map(|h| h.view_bounds()),
                inputs: self.inputs.views(&self.plan),
                snap_energy,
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
