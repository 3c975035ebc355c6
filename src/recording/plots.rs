//! Plots on the step timeline, one unit per plot: tip x, y, z [mm] (one series per model), the
//! inputs (the swept input; for lists and markers the α [deg] and β [mm] that change), the
//! energy released by each snap [J] as points, and the tip errors against markers [mm].

use super::paths;
use super::style::{model_color, model_label, tube_color, INPUT};
use super::RecResult;
use crate::measurement::markers::Marker;
use crate::scene::{Plan, Scene, StepResult};
use crate::units::{to_deg, to_mm, Unit};
use cannula_core::sweep::Snap;
use cannula_core::ModelSolution;
use rerun::RecordingStream;

/// Series styles of the tip plots, the snap energies and the tip errors.
pub fn begin(rec: &RecordingStream, scene: &Scene, plan: &Plan) -> RecResult<()> {
    for &m in &scene.models {
        for axis in ['x', 'y', 'z'] {
            rec.log_static(
                paths::tip_plot(axis, m),
                &rerun::SeriesLines::new()
                    .with_colors([model_color(m)])
                    .with_names([model_label(m)])
                    .with_widths([2.0]),
            )?;
        }
        if plan.has_markers {
            rec.log_static(
                paths::tip_error_plot(m),
                &rerun::SeriesLines::new().with_colors([model_color(m)]).with_names([model_label(m)]),
            )?;
        }
    }
    rec.log_static(
        paths::SNAP_ENERGY,
        &rerun::SeriesPoints::new()
            .with_colors([super::style::SNAP_BEFORE])
            .with_names(["energy released by the snap"])
            .with_markers([rerun::components::MarkerShape::Diamond])
            .with_marker_sizes([6.0]),
    )?;
    if let (Some(unit), false) = (plan.input_unit.as_deref(), plan.has_markers) {
        let unit = Unit::from_key(unit).unwrap_or(Unit::Rad);
        rec.log_static(
            paths::input_plot(&format!("{}_{}", plan.timeline, unit.key()), "value"),
            &rerun::SeriesLines::new().with_colors([INPUT]).with_names([format!("{} [{}]", plan.timeline, unit.key())]),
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
    /// Series styles logged, per (α, β) and tube.
    styled: Vec<[bool; 2]>,
}

impl Inputs {
    /// For a scene's tubes.
    pub fn new(scene: &Scene) -> Inputs {
        Inputs { tubes: scene.robot.tubes().iter().map(|t| t.name.clone()).collect(), ..Inputs::default() }
    }

    /// The input plots to show: (entity parent, title).
    pub fn views(&self, plan: &Plan) -> Vec<(String, String)> {
        if let (Some(unit), false) = (plan.input_unit.as_deref(), plan.has_markers) {
            let q = format!("{}_{}", plan.timeline, Unit::from_key(unit).unwrap_or(Unit::Rad).key());
            return vec![(format!("plots/{q}"), format!("swept input {} [{unit}]", plan.timeline))];
        }
        let mut v = Vec::new();
        if self.alpha.iter().any(|&c| c) {
            v.push(("plots/alpha_deg".to_string(), "α of the tubes that turn [deg]".to_string()));
        }
        if self.beta.iter().any(|&c| c) {
            v.push(("plots/beta_mm".to_string(), "β of the tubes that move [mm]".to_string()));
        }
        v
    }
}

/// Tip coordinates, the inputs, for one step.
pub fn step(rec: &RecordingStream, plan: &Plan, st: &StepResult, inputs: &mut Inputs) -> RecResult<()> {
    for sol in &st.models {
        let tip = sol.selected().shape.tip_position().map(to_mm);
        for (axis, v) in [('x', tip.x), ('y', tip.y), ('z', tip.z)] {
            rec.log(paths::tip_plot(axis, sol.model), &rerun::Scalars::single(v))?;
        }
    }
    if let (Some(v), Some(unit)) = (st.input_value, plan.input_unit.as_deref()) {
        let unit = Unit::from_key(unit).unwrap_or(Unit::Rad);
        rec.log(
            paths::input_plot(&format!("{}_{}", plan.timeline, unit.key()), "value"),
            &rerun::Scalars::single(unit.from_si(v)),
        )?;
        return Ok(());
    }
    let (a, b) = (&st.config.alpha, &st.config.beta);
    let n = a.len();
    if inputs.first.is_none() {
        inputs.first = Some((a.clone(), b.clone()));
        inputs.alpha = vec![false; n];
        inputs.beta = vec![false; n];
        inputs.styled = vec![[false; 2]; n];
    }
    let Some((a0, b0)) = inputs.first.clone() else { return Ok(()) };
    for i in 0..n {
        inputs.alpha[i] |= a[i] != a0[i];
        inputs.beta[i] |= b[i] != b0[i];
        if inputs.alpha[i] {
            log_input(rec, "alpha_deg", &inputs.tubes[i], i, to_deg(a[i]), &mut inputs.styled[i][0])?;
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
        rec.log_static(path.as_str(), &rerun::SeriesLines::new().with_colors([tube_color(i)]).with_names([name]))?;
        *styled = true;
    }
    rec.log(path, &rerun::Scalars::single(v))
}

/// The energy a snap released (none under a tip moment, which has no potential: no NaN point).
pub fn snap(rec: &RecordingStream, s: &Snap) -> RecResult<()> {
    if !s.energy_released.is_finite() {
        return Ok(());
    }
    rec.log(paths::SNAP_ENERGY, &rerun::Scalars::single(s.energy_released))
}

/// Tip errors against a marker.
pub fn marker(rec: &RecordingStream, m: &Marker, models: &[ModelSolution]) -> RecResult<()> {
    for sol in models {
        let tip = sol.selected().shape.tip_position();
        rec.log(paths::tip_error_plot(sol.model), &rerun::Scalars::single(to_mm((tip - m.tip).norm())))?;
    }
    Ok(())
}
