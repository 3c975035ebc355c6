//! The profiles along the backbone of the current step, in plots with numbered axes (x: s in
//! mm; y: degrees, or 1/m for |u|), one line per model (per model and tube for ψ_i) and a
//! legend: φ(s) the direction of the backbone curvature, θ(s) = ψ₂ − ψ₁ for two tubes, each
//! ψ_i(s), and |u|(s). Angles are shown in (−180°, 180°], broken where they wrap. The axes are
//! fixed per scene (s up to the longest tube, |u| up to the largest precurvature), so the lines
//! animate with the step timeline against steady axes.

use super::chart::Chart;
use super::paths;
use super::style::{model_color, model_label, tube_shade};
use super::RecResult;
use crate::scene::Scene;
use crate::units::{to_deg, to_mm, wrap_deg};
use cannula_core::{ModelKind, ModelSolution, Shape};
use rerun::RecordingStream;

/// One profile: its quantity key, title, y axis, tick spacing and whether it is an angle.
struct Quantity {
    key: &'static str,
    title: &'static str,
    y_title: &'static str,
    angle: bool,
}

const PHI: Quantity =
    Quantity { key: "phi_deg", title: "φ(s): direction of the curvature", y_title: "φ [deg]", angle: true };
const THETA: Quantity =
    Quantity { key: "theta_deg", title: "θ(s) = ψ₂ − ψ₁", y_title: "θ [deg]", angle: true };
const PSI: Quantity =
    Quantity { key: "psi_deg", title: "ψ_i(s): each tube's twist", y_title: "ψ_i [deg]", angle: true };
const CURVATURE: Quantity =
    Quantity { key: "curvature_per_m", title: "|u|(s): backbone curvature", y_title: "|u| [1/m]", angle: false };

/// The profiles of a scene: (key, title, chart).
pub type Charts = Vec<(&'static str, &'static str, Chart)>;

/// The profiles a scene shows, with their charts.
pub fn charts(scene: &Scene) -> Charts {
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
    let kmax = scene.robot.tubes().iter().map(|t| t.precurvature.abs()).fold(0.0, f64::max).max(1e-9);
    let mut q = vec![&PHI];
    if scene.robot.len() == 2 {
        q.push(&THETA);
    }
    if twisting(scene) {
        q.push(&PSI);
    }
    q.push(&CURVATURE);
    q.into_iter()
        .map(|q| {
            let chart = if q.angle {
                Chart::new((0.0, length), (-180.0, 180.0), Some(90.0))
            } else {
                Chart::new((0.0, length), (0.0, 1.05 * kmax), None)
            };
            (q.key, q.title, chart)
        })
        .collect()
}

fn twisting(scene: &Scene) -> bool {
    scene.models.iter().any(|m| *m != ModelKind::BendingOnly)
}

fn quantity(key: &str) -> &'static Quantity {
    [&PHI, &THETA, &PSI, &CURVATURE].into_iter().find(|q| q.key == key).unwrap_or(&PHI)
}

/// The axes and legends of every profile (static).
pub fn begin(rec: &RecordingStream, scene: &Scene, charts: &Charts) -> RecResult<()> {
    for (key, _, chart) in charts {
        let key = *key;
        let q = quantity(key);
        chart.axes(rec, &format!("{}/frame", paths::profile_view(key)), "s [mm]", q.y_title)?;
        let entries: Vec<([u8; 3], String)> =
            if key == PSI.key {
                scene
                    .models
                    .iter()
                    .filter(|m| **m != ModelKind::BendingOnly)
                    .flat_map(|&m| {
                        scene.robot.tubes().iter().enumerate().map(move |(i, t)| {
                            (tube_shade(model_color(m), i), format!("{} {}", model_label(m), t.name))
                        })
                    })
                    .collect()
            } else {
                scene.models.iter().map(|&m| (model_color(m), model_label(m).to_string())).collect()
            };
        chart.legend(rec, &format!("{}/frame/legend", paths::profile_view(key)), &entries)?;
    }
    Ok(())
}

fn line(chart: &Chart, sh: &Shape, values: &[f64], angle: bool, color: [u8; 3]) -> rerun::LineStrips2D {
    let s: Vec<f64> = sh.s.iter().map(|&v| to_mm(v)).collect();
    rerun::LineStrips2D::new(chart.strips(&s, values, angle.then_some(360.0)))
        .with_colors([color])
        .with_radii([rerun::Radius::new_ui_points(1.5)])
}

/// The profiles of one model's selected equilibrium, on the scene's `charts`.
pub fn step(rec: &RecordingStream, scene: &Scene, charts: &Charts, sol: &ModelSolution) -> RecResult<()> {
    let m = sol.model;
    let sh = &sol.selected().shape;
    let c = model_color(m);
    for (key, _, chart) in charts {
        let key = *key;
        match key {
            "phi_deg" => {
                let v: Vec<f64> = sh.phi().into_iter().map(|a| wrap_deg(to_deg(a))).collect();
                rec.log(paths::profile(key, m.name()), &line(chart, sh, &v, true, c))?;
            }
            "theta_deg" => {
                let v: Vec<f64> = sh.psi[1].iter().zip(&sh.psi[0]).map(|(a, b)| wrap_deg(to_deg(a - b))).collect();
                rec.log(paths::profile(key, m.name()), &line(chart, sh, &v, true, c))?;
            }
            "psi_deg" if m != ModelKind::BendingOnly => {
                for (i, t) in scene.robot.tubes().iter().enumerate() {
                    let v: Vec<f64> = sh.psi[i].iter().map(|&a| wrap_deg(to_deg(a))).collect();
                    let path = paths::profile(key, &format!("{}_{}", m.name(), t.name));
                    rec.log(path, &line(chart, sh, &v, true, tube_shade(c, i)))?;
                }
            }
            "curvature_per_m" => {
                let v: Vec<f64> = sh.curvature.iter().map(|u| u.norm()).collect();
                rec.log(paths::profile(key, m.name()), &line(chart, sh, &v, false, c))?;
            }
            _ => {}
        }
    }
    Ok(())
}
