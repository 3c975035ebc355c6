//! Plots on the step timeline (and on the input timeline where the input is monotone:
//! [`super::axis`]), one unit per plot: tip x, y, z \[mm\] (one series per model: the primary model
//! wide, the comparisons narrow on top, so coinciding lines both show), the inputs of lists and
//! markers where the x axis is not already the input (the α [deg, unwrapped] and β \[mm\] that
//! change), the energy each step's snap released \[J\] (0 where
//! none; sweeps that have a potential), and the tip errors against markers \[mm\]. No legends over
//! the data: the colour key names every colour, hovering a line names it.

use super::paths;
use super::style::{model_color, primary, scene_label, tube_color};
use super::RecResult;
use crate::measurement::markers::Marker;
use crate::scene::{Actuation, Plan, Scene, StepResult};
use crate::units::{to_deg, to_mm};
use cannula_core::ModelSolution;
use rerun::RecordingStream;

/// Line widths of the primary model and of the comparisons [ui points].
const WIDE: f32 = 3.5;
/// The comparisons.
const NARROW: f32 = 1.5;

/// Whether the scene's sweeps plot snap energies: a sweep whose snaps release energy (a dead
/// tip moment has no potential).
pub fn has_snap_energy(scene: &Scene) -> bool {
    let moment = scene.loads.as_ref().is_some_and(|l| l.tip_moment.norm() > 0.0);
    matches!(scene.actuation, Actuation::Sweep { .. }) && scene.markers.is_none() && !moment
}

fn width(scene: &Scene, m: cannula_core::ModelKind) -> f32 {
    if m == primary(scene) {
        WIDE
    } else {
        NARROW
    }
}

/// Series styles of the tip plots, the snap energies and the tip errors.
pub fn begin(rec: &RecordingStream, scene: &Scene, plan: &Plan) -> RecResult<()> {
    for &m in &scene.models {
        for axis in ['x', 'y', 'z'] {
            rec.log_static(
                paths::tip_plot(axis, m),
                &rerun::SeriesLines::new()
                    .with_colors([model_color(m)])
                    .with_names([scene_label(scene, m)])
                    .with_widths([width(scene, m)]),
            )?;
        }
        if plan.has_markers {
            // The comparisons' errors translucent under the primary's.
            let [r, g, b] = model_color(m);
            let alpha = if m == primary(scene) { 255 } else { 150 };
            rec.log_static(
                paths::tip_error_plot(m),
                &rerun::SeriesLines::new()
                    .with_colors([rerun::Color::from_unmultiplied_rgba(r, g, b, alpha)])
                    .with_names([scene_label(scene, m)])
                    .with_widths([width(scene, m)]),
            )?;
        }
    }
    if has_snap_energy(scene) {
        rec.log_static(
            paths::SNAP_ENERGY,
            &rerun::SeriesLines::new()
                .with_colors([super::style::SNAP_BEFORE])
                .with_names(["energy released by a snap on the way to the step [J]"])
                .with_widths([2.0]),
        )?;
    }
    Ok(())
}

/// Which list inputs change (α or β of a tube), known from the steps seen.
#[derive(Debug, Default)]
pub struct Inputs {
    /// Tube names.
    tubes: Vec<String>,
    first: Option<(Vec<f64>, Vec<f64>)>,
    alpha: Vec<bool>,
    beta: Vec<bool>,
    /// The last α plotted per tube \[deg\], for unwrapping.
    last_alpha: Vec<Option<f64>>,
    /// Series styles logged, per (α, β) and tube.
    styled: Vec<[bool; 2]>,
    /// The x axis is the input itself (no input plot for lists).
    on_axis: bool,
    /// The step index of `first`.
    first_index: i64,
}

impl Inputs {
    /// For a scene's tubes; `on_axis`: the plots' x axis is the input ([`super::axis`]).
    pub fn new(scene: &Scene, on_axis: bool) -> Inputs {
        Inputs { tubes: scene.robot.tubes().iter().map(|t| t.name.clone()).collect(), on_axis, ..Inputs::default() }
    }

    /// The input plots to show: (entity parent, title). Sweeps have none: a one-way sweep is
    /// the x axis, an up-and-back one the hysteresis view's x axis (and in the step text).
    pub fn views(&self, plan: &Plan) -> Vec<(String, String)> {
        if plan.input_unit.is_some() || self.on_axis {
            return Vec::new();
        }
        let mut v = Vec::new();
        if self.alpha.iter().any(|&c| c) {
            v.push(("plots/alpha_deg".to_string(), "α [deg] (unwrapped)".to_string()));
        }
        if self.beta.iter().any(|&c| c) {
            v.push(("plots/beta_mm".to_string(), "β [mm]".to_string()));
        }
        v
    }
}

/// Tip coordinates, the inputs and the snap energy, for one step.
pub fn step(
    rec: &RecordingStream,
    scene: &Scene,
    plan: &Plan,
    st: &StepResult,
    released: Option<f64>,
    inputs: &mut Inputs,
) -> RecResult<()> {
    for sol in &st.models {
        let tip = sol.selected().shape.tip_position().map(to_mm);
        for (axis, v) in [('x', tip.x), ('y', tip.y), ('z', tip.z)] {
            rec.log(paths::tip_plot(axis, sol.model), &rerun::Scalars::single(v))?;
        }
    }
    if has_snap_energy(scene) {
        let e = released.filter(|e| e.is_finite()).unwrap_or(0.0);
        rec.log(paths::SNAP_ENERGY, &rerun::Scalars::single(e))?;
    }
    if plan.input_unit.is_some() || inputs.on_axis {
        return Ok(());
    }
    let (a, b) = (&st.config.alpha, &st.config.beta);
    let n = a.len();
    if inputs.first.is_none() {
        inputs.first = Some((a.clone(), b.clone()));
        inputs.first_index = st.index as i64;
        inputs.alpha = vec![false; n];
        inputs.beta = vec![false; n];
        inputs.styled = vec![[false; 2]; n];
        inputs.last_alpha = vec![None; n];
    }
    let Some((a0, b0)) = inputs.first.clone() else { return Ok(()) };
    let timeline = super::step_timeline_name(plan);
    for i in 0..n {
        // An input plotted from the step it first changes at also gets the steps before, where
        // it still had its first value (logged at their times), so its line starts with the run.
        let (alpha_starts, beta_starts) = (!inputs.alpha[i] && a[i] != a0[i], !inputs.beta[i] && b[i] != b0[i]);
        if alpha_starts || beta_starts {
            for k in inputs.first_index..st.index as i64 {
                rec.set_time_sequence(timeline, k);
                if alpha_starts {
                    log_input(rec, "alpha_deg", &inputs.tubes[i], i, to_deg(a0[i]), &mut inputs.styled[i][0])?;
                }
                if beta_starts {
                    log_input(rec, "beta_mm", &inputs.tubes[i], i, to_mm(b0[i]), &mut inputs.styled[i][1])?;
                }
            }
            rec.set_time_sequence(timeline, st.index as i64);
        }
        inputs.alpha[i] |= a[i] != a0[i];
        inputs.beta[i] |= b[i] != b0[i];
        // α unwrapped: the representative nearest the last one plotted (no vertical wrap lines).
        // (Only jumps of more than half a turn: a list that turns a tube by exactly 180° keeps it.)
        let mut deg = to_deg(a[i]);
        if let Some(last) = inputs.last_alpha[i] {
            while deg - last > 180.0 {
                deg -= 360.0;
            }
            while deg - last < -180.0 {
                deg += 360.0;
            }
        }
        inputs.last_alpha[i] = Some(deg);
        if inputs.alpha[i] {
            log_input(rec, "alpha_deg", &inputs.tubes[i], i, deg, &mut inputs.styled[i][0])?;
        }
        if inputs.beta[i] {
            log_input(rec, "beta_mm", &inputs.tubes[i], i, to_mm(b[i]), &mut inputs.styled[i][1])?;
        }
    }
    Ok(())
}

fn log_input(rec: &RecordingStream, q: &str, tube: &str, i: usize, v: f64, styled: &mut bool) -> RecResult<()> {
    let path = paths::input_plot(q, tube);
    if !*styled {
        let name = if q == "alpha_deg" { format!("α {tube} [deg]") } else { format!("β {tube} [mm]") };
        rec.log_static(
            path.as_str(),
            &rerun::SeriesLines::new().with_colors([tube_color(i)]).with_names([name]).with_widths([2.0]),
        )?;
        *styled = true;
    }
    rec.log(path, &rerun::Scalars::single(v))
}

/// Tip errors against a marker.
pub fn marker(rec: &RecordingStream, m: &Marker, models: &[ModelSolution]) -> RecResult<()> {
    for sol in models {
        let tip = sol.selected().shape.tip_position();
        rec.log(paths::tip_error_plot(sol.model), &rerun::Scalars::single(to_mm((tip - m.tip).norm())))?;
    }
    Ok(())
}
