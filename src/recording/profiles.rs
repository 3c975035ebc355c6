//! The profiles along the backbone of the current step, in plots with numbered axes (x: s in
//! mm; y: degrees, or 1/m for |u|): φ(s) the direction of the backbone curvature, θ(s) = ψ₂ − ψ₁
//! for two tubes, each tube's ψ_i(s) (the primary model's, in the tube colours of the twist
//! arrows), |u|(s), and for tubes that are not planar arcs each tube's precurvature |u*_i|(s)
//! (and u*_iz where it is not 0, thin) at the step's β. One line per model in the model colours; the colour key names them
//! (no legend over the data) and hovering a line names it. Angles are shown in (−180°, 180°],
//! broken where they wrap. The axes are fixed per scene (s up to the longest backbone, |u| up to
//! a bound on the curvature), so the lines animate with the step timeline against steady axes.

use super::chart::Chart;
use super::paths;
use super::style::{model_color, primary, scene_label, tube_color};
use super::RecResult;
use crate::scene::{Actuation, Scene};
use crate::units::{to_deg, to_mm, wrap_deg};
use cannula_core::models::loaded::LoadedInput;
use cannula_core::{ModelKind, ModelSolution, Shape};
use rerun::RecordingStream;

/// One profile: its quantity key, title, y axis and whether it is an angle.
struct Quantity {
    key: &'static str,
    title: &'static str,
    y_title: &'static str,
    angle: bool,
}

const PHI: Quantity =
    Quantity { key: "phi_deg", title: "φ(s): curvature direction", y_title: "φ [deg]", angle: true };
const THETA: Quantity =
    Quantity { key: "theta_deg", title: "θ(s) = ψ₂ − ψ₁", y_title: "θ [deg]", angle: true };
const PSI: Quantity = Quantity { key: "psi_deg", title: "ψ_i(s): twist per tube", y_title: "ψ_i [deg]", angle: true };
const CURVATURE: Quantity =
    Quantity { key: "curvature_per_m", title: "|u|(s): curvature", y_title: "|u| [1/m]", angle: false };
const PRECURVATURE: Quantity =
    Quantity { key: "precurvature_per_m", title: "u*(s): precurvature per tube", y_title: "u* [1/m]", angle: false };

/// The profiles of a scene: (key, title, chart).
pub type Charts = Vec<(&'static str, &'static str, Chart)>;

/// The profiles a scene shows (keys, titles), in layout order.
fn quantities(scene: &Scene) -> Vec<&'static Quantity> {
    let mut q = vec![&PHI];
    if scene.robot.len() == 2 {
        q.push(&THETA);
    }
    if primary(scene) != ModelKind::BendingOnly {
        q.push(&PSI);
    }
    q.push(&CURVATURE);
    if scene.robot.tubes().iter().any(|t| !t.is_plain_arc()) {
        q.push(&PRECURVATURE);
    }
    q
}

/// The y range of the precurvature profile [1/m]: 0 (or the lowest u*_z) to the largest |u*|.
fn precurvature_range(scene: &Scene) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0f64, 1e-9f64);
    for t in scene.robot.tubes() {
        let p = t.profile();
        for k in 0..=400 {
            let v = p.at(t.length() * k as f64 / 400.0).0;
            (lo, hi) = (lo.min(v.z), hi.max(v.xy().norm()).max(v.z));
        }
    }
    (1.05 * lo, 1.05 * hi)
}

/// How many profiles a scene shows.
pub fn count(scene: &Scene) -> usize {
    quantities(scene).len()
}

/// The largest |u| any drawn shape can have [1/m]. Without loads the largest precurvature
/// (every model's bending curvature is a stiffness-weighted mean of the precurvatures). Under
/// loads the moment balance adds at most |m(s)| / Σ EI_i(s): the load moment about the backbone
/// at s (tip moment, tip force and weights times their lever arms, bounded by the distance to
/// the tip) over the bending stiffness of the tubes present there, maximised over the scene's
/// configurations and load scales.
fn curvature_bound(scene: &Scene) -> f64 {
    let tubes = scene.robot.tubes();
    let kmax = tubes.iter().map(|t| t.precurvature.abs()).fold(0.0, f64::max).max(1e-9);
    let Some(l) = &scene.loads else { return kmax };
    let scale = match &scene.actuation {
        Actuation::Sweep { input: LoadedInput::LoadScale, values, .. } => {
            values.iter().fold(0.0, |a: f64, v| a.max(v.abs()))
        }
        _ => 1.0,
    };
    let weight: f64 = l.distributed.iter().map(|w| w.norm()).sum();
    let mut configs = scene.actuation.configurations();
    if configs.is_empty() || scene.markers.is_some() {
        configs = vec![cannula_core::Configuration { alpha: vec![0.0; tubes.len()], beta: vec![0.0; tubes.len()] }];
    }
    let mut extra: f64 = 0.0;
    for c in &configs {
        let tips: Vec<f64> = tubes.iter().zip(&c.beta).map(|(t, b)| b + t.length()).collect();
        let reach = tips.iter().copied().fold(0.0, f64::max);
        for k in 0..=64 {
            let s = reach * k as f64 / 64.0;
            let ei: f64 = tubes.iter().zip(&tips).filter(|(_, &t)| t >= s).map(|(t, _)| t.bending_stiffness).sum();
            let arm = reach - s;
            let m = l.tip_moment.norm() + l.tip_force.norm() * arm + 0.5 * weight * arm * arm;
            if ei > 0.0 {
                extra = extra.max(scale * m / ei);
            }
        }
    }
    kmax + extra
}

/// The profiles a scene shows, with their charts shaped to the panel aspects (width / height)
/// the layout gives them ([`super::blueprint::profile_aspects`]).
pub fn charts(scene: &Scene, aspects: &[f64]) -> Charts {
    // The longest backbone over the scene's configurations (marker rows: the longest tube).
    let longest_tube = scene.robot.tubes().iter().map(|t| t.length()).fold(0.0, f64::max);
    let length = match (&scene.markers, &scene.actuation) {
        (None, a) => a
            .configurations()
            .iter()
            .map(|c| c.beta.iter().zip(scene.robot.tubes()).map(|(b, t)| b + t.length()).fold(0.0, f64::max))
            .fold(0.0, f64::max),
        _ => longest_tube,
    };
    let length = to_mm(if length > 0.0 { length } else { longest_tube });
    quantities(scene)
        .into_iter()
        .enumerate()
        .map(|(i, q)| {
            let chart = if q.angle {
                Chart::new((0.0, length), (-180.0, 180.0), Some(90.0))
            } else if q.key == PRECURVATURE.key {
                Chart::new((0.0, length), precurvature_range(scene), None)
            } else {
                Chart::new((0.0, length), (0.0, 1.05 * curvature_bound(scene)), None)
            };
            (q.key, q.title, chart.fitted(aspects.get(i).copied().unwrap_or(1.2), 0))
        })
        .collect()
}

fn quantity(key: &str) -> &'static Quantity {
    [&PHI, &THETA, &PSI, &CURVATURE, &PRECURVATURE].into_iter().find(|q| q.key == key).unwrap_or(&PHI)
}

/// The axes of every profile (static).
pub fn begin(rec: &RecordingStream, charts: &Charts) -> RecResult<()> {
    for (key, _, chart) in charts {
        let q = quantity(key);
        chart.axes(rec, &format!("{}/frame", paths::profile_view(key)), "s [mm]", q.y_title)?;
    }
    Ok(())
}

/// A profile line: the primary model's wide and drawn first, a comparison's narrow on top of
/// it, so coinciding lines both show.
fn line(
    chart: &Chart,
    sh: &Shape,
    values: &[f64],
    (angle, main): (bool, bool),
    color: [u8; 3],
    label: String,
) -> rerun::LineStrips2D {
    let s: Vec<f64> = sh.s.iter().map(|&v| to_mm(v)).collect();
    rerun::LineStrips2D::new(chart.strips(&s, values, angle.then_some(360.0)))
        .with_colors([color])
        .with_radii([rerun::Radius::new_ui_points(if main { 2.5 } else { 1.0 })])
        .with_draw_order(if main { 10.0 } else { 20.0 })
        .with_labels([label])
        .with_show_labels(false)
}

/// The profiles of one model's selected equilibrium, on the scene's `charts`.
pub fn step(rec: &RecordingStream, scene: &Scene, charts: &Charts, sol: &ModelSolution) -> RecResult<()> {
    let m = sol.model;
    let sh = &sol.selected().shape;
    let c = model_color(m);
    let name = scene_label(scene, m);
    let main = m == primary(scene);
    for (key, _, chart) in charts {
        let key = *key;
        match key {
            "phi_deg" => {
                let v: Vec<f64> = sh.phi().into_iter().map(|a| wrap_deg(to_deg(a))).collect();
                rec.log(paths::profile(key, m.name()), &line(chart, sh, &v, (true, main), c, name.clone()))?;
            }
            "theta_deg" => {
                let v: Vec<f64> = sh.psi[1].iter().zip(&sh.psi[0]).map(|(a, b)| wrap_deg(to_deg(a - b))).collect();
                rec.log(paths::profile(key, m.name()), &line(chart, sh, &v, (true, main), c, name.clone()))?;
            }
            "psi_deg" if main => {
                for (i, t) in scene.robot.tubes().iter().enumerate() {
                    let v: Vec<f64> = sh.psi[i].iter().map(|&a| wrap_deg(to_deg(a))).collect();
                    let path = paths::profile(key, &format!("{}_{}", m.name(), t.name));
                    rec.log(
                        path,
                        &line(chart, sh, &v, (true, false), tube_color(i), format!("{name}: ψ of tube {}", t.name)),
                    )?;
                }
            }
            "curvature_per_m" => {
                let v: Vec<f64> = sh.curvature.iter().map(|u| u.norm()).collect();
                rec.log(paths::profile(key, m.name()), &line(chart, sh, &v, (false, main), c, name.clone()))?;
            }
            "precurvature_per_m" if main => {
                for (i, t) in scene.robot.tubes().iter().enumerate() {
                    // σ = s − β_i along the backbone, up to the tube's tip (β_i = tip_i − length).
                    let (p, tip) = (t.profile(), sh.tube_tips[i]);
                    let beta = tip - t.length();
                    let u: Vec<_> = sh.s.iter().map(|&s| (s <= tip).then(|| p.at(s - beta).0)).collect();
                    let bend: Vec<f64> = u.iter().map(|v| v.map_or(f64::NAN, |v| v.xy().norm())).collect();
                    let path = paths::profile(key, &t.name);
                    let label = format!("|u*| of tube {}", t.name);
                    rec.log(path, &line(chart, sh, &bend, (false, true), tube_color(i), label))?;
                    if u.iter().flatten().any(|v| v.z != 0.0) {
                        let twist: Vec<f64> = u.iter().map(|v| v.map_or(f64::NAN, |v| v.z)).collect();
                        let path = paths::profile(key, &format!("{}_z", t.name));
                        let label = format!("u*_z of tube {}", t.name);
                        rec.log(path, &line(chart, sh, &twist, (false, false), tube_color(i), label))?;
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}
