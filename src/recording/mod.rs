//! The scene builder: turns a solved scene ([`crate::scene::Run`]) into Rerun archetypes on a
//! [`rerun::RecordingStream`]. Knows nothing of files or the CLI: the caller creates the stream
//! (file sink, memory sink, …) and finishes it.
//!
//! Layout (metres, Z up, right-handed; see README "Recording layout"):
//! - `world/<model>/backbone`: one strip per stretch, radius and shade of the outermost tube;
//! - `world/<model>/frames/<tube>`: material-frame x axes of each tube (shows ψ_i(s));
//! - `world/<model>/tip`, `world/<model>/others/<k>` (other equilibria; unstable = faded);
//! - `world/markers/measured`, `world/markers/error/<model>`;
//! - `plots/...` on the step timeline (tip, swept input, snaps) and on `arc_length_um`
//!   (φ(s), θ(s), ψ_i(s) per configuration);
//! - `profiles/<model>/{phi,theta}`: 2D strips [s in mm, −20·angle in rad] per step;
//! - `summary` (static markdown) and `info` (per step) text documents.

pub mod style;

use crate::scene::{Plan, Run, RunSummary, Scene, StepResult};
use crate::units::{to_deg, to_mm, Unit};
use cannula_core::{Equilibrium, ModelKind};
use rerun::RecordingStream;
use style::{model_color, tube_shade, PROFILE_SCALE};

/// Errors from logging.
pub type RecResult<T> = Result<T, rerun::RecordingStreamError>;

/// Application id of every recording (a blueprint must share it).
pub const APP_ID: &str = "cannula";

/// The chunk batcher of every recording: chunks are cut by size only, never by wall-clock time
/// (the default flushes every 200 ms), so the same scene gives the same chunks on every run.
pub fn batcher_config() -> rerun::log::ChunkBatcherConfig {
    rerun::log::ChunkBatcherConfig { flush_tick: std::time::Duration::MAX, ..rerun::log::ChunkBatcherConfig::DEFAULT }
}

/// The viewer layout: 3D view, step-timeline plots, arc-length profiles and the text panel.
pub fn blueprint(plan: &Plan) -> rerun::blueprint::Blueprint {
    use rerun::blueprint::components::{PanelState, PlayState};
    use rerun::blueprint::{Blueprint, BlueprintPanel, Horizontal, SelectionPanel, Spatial3DView, TimePanel, Vertical};
    Blueprint::new(
        Horizontal::new([
            Spatial3DView::new("3D (m, Z up)").with_origin("world").into(),
            Vertical::new(right_column(plan)).into(),
        ])
        .with_column_shares([2.0, 1.0]),
    )
    .with_time_panel(
        TimePanel::new()
            .with_timeline(plan.timeline.clone())
            .with_play_state(PlayState::Following)
            .with_state(PanelState::Collapsed),
    )
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
}

/// Plots, profiles and text on the right; a tip-error plot when the scene has markers.
fn right_column(plan: &Plan) -> Vec<rerun::blueprint::ContainerLike> {
    use rerun::blueprint::{Spatial2DView, TextDocumentView, TimeSeriesView};
    let mut v: Vec<rerun::blueprint::ContainerLike> =
        vec![TimeSeriesView::new(format!("tip [mm] and inputs vs {}", plan.timeline)).with_origin("plots/step").into()];
    if plan.has_markers {
        v.push(TimeSeriesView::new("tip error vs measured [mm]").with_origin("plots/error").into());
    }
    v.push(Spatial2DView::new("φ(s), θ(s) profiles: x = s [mm], y = −20·angle [rad]").with_origin("profiles").into());
    v.push(TextDocumentView::new("summary").with_origin("summary").into());
    v.push(TextDocumentView::new("this step").with_origin("info").into());
    v
}

fn f32v(v: &nalgebra::Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// Logs a run step by step, as the steps are solved ([`crate::scene::run_streaming`]); memory
/// does not grow with the number of steps beyond one summary-table row each.
pub struct Recorder<'a> {
    rec: &'a RecordingStream,
    scene: &'a Scene,
    timeline: rerun::TimelineName,
    per_arc: bool,
    summary_rows: String,
}

impl<'a> Recorder<'a> {
    /// Logs what does not depend on the steps (coordinates, plate, series styles).
    pub fn begin(rec: &'a RecordingStream, scene: &'a Scene, plan: &Plan) -> RecResult<Recorder<'a>> {
        rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        let plate = 0.01_f32;
        rec.log_static(
            "world/plate",
            &rerun::LineStrips3D::new([[
                [-plate, -plate, 0.0],
                [plate, -plate, 0.0],
                [plate, plate, 0.0],
                [-plate, plate, 0.0],
                [-plate, -plate, 0.0],
            ]])
            .with_colors([rerun::Color::from_unmultiplied_rgba(160, 160, 160, 255)])
            .with_radii([rerun::Radius::new_ui_points(1.0)])
            .with_labels(["constraint plate (s = 0)"]),
        )?;
        for model in &scene.models {
            let c = model_color(*model);
            rec.log_static(
                format!("plots/step/tip_mm/{}", model.name()),
                &rerun::SeriesLines::new().with_colors([c, c, c]).with_names([
                    format!("{} x", model.name()),
                    format!("{} y", model.name()),
                    format!("{} z", model.name()),
                ]),
            )?;
        }
        if plan.has_markers {
            for model in &scene.models {
                rec.log_static(
                    format!("plots/error/tip_mm/{}", model.name()),
                    &rerun::SeriesLines::new().with_colors([model_color(*model)]).with_names([model.name()]),
                )?;
            }
        }
        let timeline = rerun::TimelineName::try_new(&plan.timeline)
            .unwrap_or_else(|_| rerun::TimelineName::from_static_str("config"));
        let per_arc = plan.steps <= 64 && plan.input_unit.is_none();
        Ok(Recorder { rec, scene, timeline, per_arc, summary_rows: String::new() })
    }

    /// Logs one step; `summary` holds the snaps and branch changes up to this step.
    pub fn step(&mut self, step: &StepResult, summary: &RunSummary) -> RecResult<()> {
        let (rec, scene) = (self.rec, self.scene);
        rec.set_time_sequence(self.timeline, step.index as i64);
        if let Some(v) = step.input_value {
            let unit = display_unit(summary.plan.input_unit.as_deref());
            rec.log(format!("plots/step/input_{}", unit.key()), &rerun::Scalars::single(unit.from_si(v)))?;
        }
        let mut info = format!("## step {}\n\n", step.index);
        info.push_str(&format!(
            "α = {:?} deg, β = {:?} mm\n\n",
            step.config.alpha.iter().map(|a| round3(to_deg(*a))).collect::<Vec<_>>(),
            step.config.beta.iter().map(|b| round3(to_mm(*b))).collect::<Vec<_>>()
        ));
        for sol in &step.models {
            let eq = sol.selected();
            log_equilibrium(rec, scene, sol.model, eq, &format!("world/{}", sol.model.name()))?;
            // Other equilibria: faded, thinner; unstable ones fainter still.
            for k in 0..8 {
                let path = format!("world/{}/others/{k}", sol.model.name());
                let other = sol.equilibria.iter().enumerate().filter(|(i, _)| *i != sol.selected).nth(k);
                match other {
                    Some((_, e)) => {
                        let alpha = if e.stability.stable { 140 } else { 60 };
                        let [r, g, b] = model_color(sol.model);
                        let pts: Vec<[f32; 3]> = e.shape.position.iter().map(f32v).collect();
                        rec.log(
                            path,
                            &rerun::LineStrips3D::new([pts])
                                .with_colors([rerun::Color::from_unmultiplied_rgba(r, g, b, alpha)])
                                .with_radii([rerun::Radius::new_ui_points(1.0)])
                                .with_labels([format!(
                                    "{} {} (E = {:.3e} J)",
                                    sol.model.name(),
                                    if e.stability.stable { "stable" } else { "unstable" },
                                    e.energy
                                )]),
                        )?;
                    }
                    None => rec.log(path, &rerun::Clear::flat())?,
                }
            }
            let tip = eq.shape.tip_position().map(to_mm);
            rec.log(format!("plots/step/tip_mm/{}", sol.model.name()), &rerun::Scalars::new([tip.x, tip.y, tip.z]))?;
            // Profiles φ(s), θ(s) as 2D strips.
            let s_mm: Vec<f64> = eq.shape.s.iter().map(|&s| to_mm(s)).collect();
            let phi = eq.shape.phi();
            let strip = |vals: &[f64]| -> Vec<Vec<[f32; 2]>> {
                let mut out = vec![Vec::new()];
                for (s, v) in s_mm.iter().zip(vals) {
                    if v.is_finite() {
                        out.last_mut().unwrap().push([*s as f32, (-PROFILE_SCALE * v) as f32]);
                    } else if !out.last().unwrap().is_empty() {
                        out.push(Vec::new());
                    }
                }
                out.retain(|s| s.len() > 1);
                out
            };
            let c = model_color(sol.model);
            rec.log(
                format!("profiles/{}/phi", sol.model.name()),
                &rerun::LineStrips2D::new(strip(&phi))
                    .with_colors([c])
                    .with_labels([format!("φ(s) {}", sol.model.name())]),
            )?;
            if eq.shape.psi.len() == 2 {
                let theta: Vec<f64> = eq.shape.psi[1].iter().zip(&eq.shape.psi[0]).map(|(a, b)| a - b).collect();
                rec.log(
                    format!("profiles/{}/theta", sol.model.name()),
                    &rerun::LineStrips2D::new(strip(&theta))
                        .with_colors([tube_shade(c, 2)])
                        .with_labels([format!("θ(s) {}", sol.model.name())]),
                )?;
            }
            if self.per_arc {
                log_arc_series(rec, scene, sol.model, eq, step.index)?;
            }
            info.push_str(&format!(
                "- **{}**: tip = ({:.3}, {:.3}, {:.3}) mm, {} equilibri{}, selected {} (E = {:.4e} J), residual {:.1e}, {} it.\n",
                sol.model.name(),
                tip.x,
                tip.y,
                tip.z,
                sol.equilibria.len(),
                if sol.equilibria.len() == 1 { "um" } else { "a" },
                if eq.stability.stable { "stable" } else { "UNSTABLE" },
                eq.energy,
                eq.convergence.residual,
                eq.convergence.iterations
            ));
        }
        for (_, model) in summary.branch_changes.iter().filter(|(k, _)| *k == step.index) {
            let msg = format!(
                "{}: branch change at {} {} (the previous equilibrium's branch ended)",
                model.name(),
                summary.plan.timeline,
                step.index
            );
            info.push_str(&format!("\n**{msg}**\n"));
            rec.log("events", &rerun::TextLog::new(msg).with_level(rerun::TextLogLevel::WARN))?;
        }
        if let Some(m) = &step.marker {
            rec.log(
                "world/markers/measured",
                &rerun::Points3D::new([f32v(&m.tip)])
                    .with_colors([rerun::Color::from_rgb(20, 20, 20)])
                    .with_radii([0.0015])
                    .with_labels([format!("measured (row {})", m.row)]),
            )?;
            if !m.points.is_empty() {
                rec.log(
                    "world/markers/points",
                    &rerun::Points3D::new(m.points.iter().map(|p| f32v(&p.position)))
                        .with_colors([rerun::Color::from_rgb(60, 60, 60)])
                        .with_radii([0.001]),
                )?;
            }
            for sol in &step.models {
                let sh = &sol.selected().shape;
                if !m.points.is_empty() {
                    rec.log(
                        format!("world/markers/point_error/{}", sol.model.name()),
                        &rerun::LineStrips3D::new(
                            m.points.iter().map(|p| [f32v(&sh.position_at(p.s)), f32v(&p.position)]),
                        )
                        .with_colors([model_color(sol.model)])
                        .with_radii([rerun::Radius::new_ui_points(1.0)]),
                    )?;
                }
                let tip = sh.tip_position();
                rec.log(
                    format!("world/markers/error/{}", sol.model.name()),
                    &rerun::LineStrips3D::new([[f32v(&tip), f32v(&m.tip)]])
                        .with_colors([model_color(sol.model)])
                        .with_radii([rerun::Radius::new_ui_points(1.5)])
                        .with_labels([format!("{:.2} mm", to_mm((tip - m.tip).norm()))]),
                )?;
                rec.log(
                    format!("plots/error/tip_mm/{}", sol.model.name()),
                    &rerun::Scalars::single(to_mm((tip - m.tip).norm())),
                )?;
            }
        }
        if let Some(si) = step.snap {
            let s = &summary.snaps[si].snap;
            let unit = display_unit(summary.plan.input_unit.as_deref());
            let msg = format!(
                "snap at {} = {:.6} {}: energy released {:.4e} J; tip moved {:.2} mm",
                summary.plan.timeline,
                unit.from_si(s.at),
                unit.key(),
                s.energy_released,
                to_mm((s.after.shape.tip_position() - s.before.shape.tip_position()).norm())
            );
            info.push_str(&format!("\n**{msg}**\n"));
            rec.log("events", &rerun::TextLog::new(msg).with_level(rerun::TextLogLevel::WARN))?;
            rec.log("plots/step/snaps/energy_released_mj", &rerun::Scalars::single(s.energy_released * 1e3))?;
            rec.log(
                "world/snaps",
                &rerun::Points3D::new([f32v(&s.before.shape.tip_position()), f32v(&s.after.shape.tip_position())])
                    .with_colors([rerun::Color::from_rgb(255, 140, 0), rerun::Color::from_rgb(255, 220, 0)])
                    .with_radii([0.002])
                    .with_labels(["before snap", "after snap"]),
            )?;
        }
        rec.log("info", &rerun::TextDocument::from_markdown(info))?;
        self.summary_rows.push_str(&summary_rows(step));
        Ok(())
    }

    /// Logs the summary document (scene, tip table, snaps).
    pub fn finish(self, summary: &RunSummary) -> RecResult<()> {
        self.rec.log_static(
            "summary",
            &rerun::TextDocument::from_markdown(summary_markdown(self.scene, &self.summary_rows, summary)),
        )
    }
}

/// Logs a collected run into `rec`.
pub fn build(rec: &RecordingStream, scene: &Scene, run: &Run) -> RecResult<()> {
    let summary = RunSummary {
        plan: Plan {
            timeline: run.timeline.clone(),
            input_unit: run.input_unit.clone(),
            steps: run.steps.len(),
            has_markers: run.steps.iter().any(|s| s.marker.is_some()),
        },
        snaps: run.snaps.clone(),
        branch_changes: run.branch_changes.clone(),
    };
    let mut r = Recorder::begin(rec, scene, &summary.plan)?;
    for step in &run.steps {
        r.step(step, &summary)?;
    }
    r.finish(&summary)
}

fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

/// The display unit of a swept input (SI → shown; radians if unknown).
fn display_unit(unit: Option<&str>) -> Unit {
    unit.and_then(Unit::from_key).unwrap_or(Unit::Rad)
}

/// Backbone strips, tip and per-tube material frames of one equilibrium under `base`.
fn log_equilibrium(
    rec: &RecordingStream,
    scene: &Scene,
    model: ModelKind,
    eq: &Equilibrium,
    base: &str,
) -> RecResult<()> {
    let tubes = scene.robot.tubes();
    let sh = &eq.shape;
    let c = model_color(model);
    // Split the backbone where the outermost tube changes.
    let mut strips: Vec<Vec<[f32; 3]>> = Vec::new();
    let mut radii = Vec::new();
    let mut colors = Vec::new();
    let mut current = usize::MAX;
    for k in 1..sh.s.len() {
        let o = sh.outermost[k];
        if o != current {
            current = o;
            strips.push(vec![f32v(&sh.position[k - 1])]);
            radii.push(rerun::Radius::from(0.5 * tubes[o].outer_diameter as f32));
            colors.push(rerun::Color::from(tube_shade(c, o)));
        }
        strips.last_mut().unwrap().push(f32v(&sh.position[k]));
    }
    rec.log(format!("{base}/backbone"), &rerun::LineStrips3D::new(strips).with_radii(radii).with_colors(colors))?;
    let tip = sh.tip_position();
    rec.log(
        format!("{base}/tip"),
        &rerun::Points3D::new([f32v(&tip)])
            .with_colors([c])
            .with_radii([rerun::Radius::new_ui_points(5.0)])
            .with_labels([format!("{} tip", model.name())]),
    )?;
    // Material frames: tube i's x axis R(s) R_z(ψ_i) e_x at every `frame_spacing`.
    let len = scene.frame_spacing.max(1e-4);
    for (i, t) in tubes.iter().enumerate() {
        let mut origins = Vec::new();
        let mut vectors = Vec::new();
        let mut next = 0.0;
        for k in 0..sh.s.len() {
            if sh.s[k] + 1e-12 < next || sh.s[k] > sh.tube_tips[i] + 1e-12 {
                continue;
            }
            next = sh.s[k] + scene.frame_spacing;
            let (sn, cs) = sh.psi[i][k].sin_cos();
            let x = sh.frame[k] * nalgebra::Vector3::new(cs, sn, 0.0);
            origins.push(f32v(&sh.position[k]));
            vectors.push(f32v(&(x * (0.4 * len + 0.001 * i as f64))));
        }
        rec.log(
            format!("{base}/frames/{}", t.name),
            &rerun::Arrows3D::from_vectors(vectors)
                .with_origins(origins)
                .with_colors([tube_shade(c, i)])
                .with_radii([rerun::Radius::new_ui_points(1.0)]),
        )?;
    }
    Ok(())
}

/// φ(s), θ(s) and ψ_i(s) of one configuration on the `arc_length_um` timeline.
fn log_arc_series(rec: &RecordingStream, scene: &Scene, model: ModelKind, eq: &Equilibrium, k: usize) -> RecResult<()> {
    let sh = &eq.shape;
    let um: Vec<i64> = sh.s.iter().map(|s| (s * 1e6).round() as i64).collect();
    let send = |path: String, vals: Vec<f64>, name: String, shade: usize| -> RecResult<()> {
        let (t, v): (Vec<i64>, Vec<f64>) =
            um.iter().zip(vals).filter(|(_, v)| v.is_finite()).map(|(a, b)| (*a, b)).unzip();
        rec.log_static(
            path.as_str(),
            &rerun::SeriesLines::new().with_colors([tube_shade(model_color(model), shade)]).with_names([name]),
        )?;
        rec.send_columns(
            path.as_str(),
            [rerun::TimeColumn::new_sequence("arc_length_um", t)],
            rerun::Scalars::new(v).columns_of_unit_batches()?,
        )
    };
    send(format!("plots/arc/phi_rad/{}/c{k}", model.name()), sh.phi(), format!("φ {} #{k}", model.name()), 0)?;
    if sh.psi.len() == 2 {
        let theta = sh.psi[1].iter().zip(&sh.psi[0]).map(|(a, b)| a - b).collect();
        send(format!("plots/arc/theta_rad/{}/c{k}", model.name()), theta, format!("θ {} #{k}", model.name()), 1)?;
    }
    for (i, t) in scene.robot.tubes().iter().enumerate() {
        send(
            format!("plots/arc/psi_rad/{}/{}/c{k}", model.name(), t.name),
            sh.psi[i].clone(),
            format!("ψ {} {} #{k}", t.name, model.name()),
            i,
        )?;
    }
    Ok(())
}

/// The summary table's rows of one step.
fn summary_rows(st: &StepResult) -> String {
    let mut md = String::new();
    for sol in &st.models {
        let e = sol.selected();
        let t = e.shape.tip_position().map(to_mm);
        md.push_str(&format!(
            "| {} | {} | {:.3} | {:.3} | {:.3} | {} | {} | {:.1e} |\n",
            st.index,
            sol.model.name(),
            t.x,
            t.y,
            t.z,
            sol.equilibria.len(),
            e.stability.stable,
            e.convergence.residual
        ));
    }
    md
}

fn summary_markdown(scene: &Scene, rows: &str, summary: &RunSummary) -> String {
    let mut md =
        format!("# {}\n\n{}\n\n**s = 0:** {}\n\n", scene.name, scene.description, scene.arc_length_origin.trim());
    md.push_str("Units: metres in the 3D view (Z up); the table is in mm.\n\n");
    md.push_str("| step | model | tip x | tip y | tip z | equilibria | stable | residual |\n|---|---|---|---|---|---|---|---|\n");
    md.push_str(rows);
    if !summary.snaps.is_empty() {
        md.push_str("\n## snaps\n\n| step | at | energy released [J] |\n|---|---|---|\n");
        for r in &summary.snaps {
            md.push_str(&format!("| {} | {:.7} | {:.4e} |\n", r.step, r.snap.at, r.snap.energy_released));
        }
    }
    md
}
