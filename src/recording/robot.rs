//! The robot in 3D: the primary model's selected backbone as a solid tube (each tube's radius),
//! the comparison models as wider dashed tubes ([`super::style`]), their tips, the other
//! equilibria as thin lines (stable: a pale tint of the model colour; unstable: grey), each
//! tube's material x axis along s for the primary model (tube colours), snaps, and measured
//! markers. Radii are in metres (scene units), so what covers what is a matter of geometry.

use super::paths;
use super::style::{
    dash_phase, model_color, other_color, primary, scene_label, tube_color, DASH, DASH_WIDEN, MEASURED, OTHER_WIDTH,
    SNAP_AFTER, SNAP_BEFORE,
};
use super::{f32v, RecResult};
use crate::measurement::markers::Marker;
use crate::scene::Scene;
use cannula_core::sweep::Snap;
use cannula_core::{Equilibrium, ModelKind, ModelSolution, Shape};
use rerun::RecordingStream;

/// Most other equilibria drawn per model.
const MAX_OTHERS: usize = 8;

/// The static parts: coordinates and the plate.
pub fn begin(rec: &RecordingStream) -> RecResult<()> {
    rec.log_static(paths::WORLD, &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    let p = 0.01_f32;
    rec.log_static(
        paths::PLATE,
        &rerun::LineStrips3D::new([[[-p, -p, 0.0], [p, -p, 0.0], [p, p, 0.0], [-p, p, 0.0], [-p, -p, 0.0]]])
            .with_colors([rerun::Color::from_unmultiplied_rgba(160, 160, 160, 255)])
            .with_radii([rerun::Radius::new_ui_points(1.0)])
            .with_labels(["constraint plate (s = 0)"])
            .with_show_labels(false),
    )
}

/// The smallest radius drawn, as a fraction of the longest tube (a 600 mm cannula of 2 mm
/// tubes would otherwise be a hairline).
const MIN_RADIUS: f64 = 0.002;

/// The radius drawn at node `k` of a shape: the outermost tube's, at least [`MIN_RADIUS`] of
/// the longest tube \[m\].
fn radius(scene: &Scene, sh: &Shape, k: usize) -> f32 {
    let tubes = scene.robot.tubes();
    let r = 0.5 * tubes[sh.outermost[k].min(tubes.len() - 1)].outer_diameter;
    r.max(MIN_RADIUS * tubes.iter().map(|t| t.length()).fold(0.0, f64::max)) as f32
}

/// The thin radius of other equilibria and the shape before a snap \[m\].
fn thin(scene: &Scene, sh: &Shape) -> f32 {
    OTHER_WIDTH * radius(scene, sh, 0)
}

/// A backbone as solid strips split where the outermost tube changes, with that tube's radius
/// (the same colour throughout: the step in radius shows where a tube ends).
fn solid(scene: &Scene, sh: &Shape, c: [u8; 3]) -> rerun::LineStrips3D {
    let mut strips: Vec<Vec<[f32; 3]>> = Vec::new();
    let mut radii = Vec::new();
    let mut current = usize::MAX;
    for k in 1..sh.s.len() {
        let o = sh.outermost[k];
        if o != current {
            current = o;
            strips.push(vec![f32v(&sh.position[k - 1])]);
            radii.push(rerun::Radius::from(radius(scene, sh, k)));
        }
        if let Some(s) = strips.last_mut() {
            s.push(f32v(&sh.position[k]));
        }
    }
    rerun::LineStrips3D::new(strips).with_radii(radii).with_colors([c])
}

/// A backbone as dashes of length [`DASH`] in slot `phase` of `slots` (the pattern repeats every
/// `slots × DASH` of s), [`DASH_WIDEN`] × the outermost tube's radius.
pub fn dashed(scene: &Scene, sh: &Shape, c: [u8; 3], (phase, slots): (usize, usize)) -> rerun::LineStrips3D {
    let slot = |s: f64| ((s / DASH).floor() as i64).rem_euclid(slots.max(1) as i64) as usize;
    // (points, radius) of each dash; a dash ends at the first node past its slot.
    let mut dashes: Vec<(Vec<[f32; 3]>, f32)> = Vec::new();
    let mut open = false;
    for k in 0..sh.s.len() {
        let on = slot(sh.s[k]) == phase;
        if on && !open {
            dashes.push((Vec::new(), DASH_WIDEN * radius(scene, sh, k)));
        }
        if on || open {
            if let Some(d) = dashes.last_mut() {
                d.0.push(f32v(&sh.position[k]));
            }
        }
        open = on;
    }
    let (strips, radii): (Vec<_>, Vec<_>) =
        dashes.into_iter().filter(|d| d.0.len() > 1).map(|(p, r)| (p, rerun::Radius::from(r))).unzip();
    rerun::LineStrips3D::new(strips).with_radii(radii).with_colors([c])
}

/// Slots of the dash pattern: one per comparison drawn beside the primary model (the other
/// models, and the unloaded copy under `[loads]`) plus the primary's own.
pub fn dash_slots(scene: &Scene) -> usize {
    scene.models.len() + usize::from(scene.loads.is_some())
}

/// The selected equilibrium, its twist (primary model), and the other equilibria of one model.
pub fn equilibria(rec: &RecordingStream, scene: &Scene, sol: &ModelSolution) -> RecResult<()> {
    let m = sol.model;
    let eq = sol.selected();
    let c = model_color(m);
    let main = m == primary(scene);
    let drawn = if main {
        solid(scene, &eq.shape, c)
    } else {
        dashed(scene, &eq.shape, c, (dash_phase(scene, m), dash_slots(scene)))
    };
    rec.log(paths::backbone(m), &drawn.with_labels([scene_label(scene, m)]).with_show_labels(false))?;
    let tip_r = 1.6 * radius(scene, &eq.shape, eq.shape.s.len().saturating_sub(1));
    rec.log(
        paths::tip(m),
        &rerun::Points3D::new([f32v(&eq.shape.tip_position())])
            .with_colors([c])
            .with_radii([tip_r])
            .with_labels([format!(
                "{} tip ({})",
                scene_label(scene, m),
                if eq.stability.stable { "stable" } else { "UNSTABLE" }
            )])
            .with_show_labels(false),
    )?;
    if main && m != ModelKind::BendingOnly {
        twist(rec, scene, m, eq)?;
    }
    let others: Vec<&Equilibrium> =
        sol.equilibria.iter().enumerate().filter(|(i, _)| *i != sol.selected).map(|(_, e)| e).collect();
    let thin = thin(scene, &eq.shape);
    for k in 0..MAX_OTHERS {
        let path = paths::other(m, k);
        match others.get(k) {
            Some(e) => {
                let pts: Vec<[f32; 3]> = e.shape.position.iter().map(f32v).collect();
                let stable = e.stability.stable;
                rec.log(
                    path,
                    &rerun::LineStrips3D::new([pts])
                        .with_colors([other_color(m, stable)])
                        .with_radii([thin])
                        .with_labels([format!(
                            "{}: other equilibrium, {} (E = {:.3e} J)",
                            scene_label(scene, m),
                            if stable { "stable" } else { "unstable" },
                            e.energy
                        )])
                        .with_show_labels(false),
                )?;
            }
            None => rec.log(path, &rerun::Clear::flat())?,
        }
    }
    Ok(())
}

/// Each tube's material x axis R(s) R_z(ψ_i) e_x every `frame_spacing`, in the tube's colour.
fn twist(rec: &RecordingStream, scene: &Scene, m: ModelKind, eq: &Equilibrium) -> RecResult<()> {
    let sh = &eq.shape;
    let len = 0.45 * scene.frame_spacing.max(1e-4);
    for (i, t) in scene.robot.tubes().iter().enumerate() {
        let (mut origins, mut vectors) = (Vec::new(), Vec::new());
        let mut next = 0.0;
        for k in 0..sh.s.len() {
            if sh.s[k] + 1e-12 < next || sh.s[k] > sh.tube_tips[i] + 1e-12 {
                continue;
            }
            next = sh.s[k] + scene.frame_spacing;
            let (sn, cs) = sh.psi[i][k].sin_cos();
            let x = sh.frame[k] * nalgebra::Vector3::new(cs, sn, 0.0);
            origins.push(f32v(&sh.position[k]));
            vectors.push(f32v(&(x * len)));
        }
        rec.log(
            paths::twist(m, &t.name),
            &rerun::Arrows3D::from_vectors(vectors)
                .with_origins(origins)
                .with_colors([tube_color(i)])
                .with_radii([rerun::Radius::new_ui_points(1.5)])
                .with_labels([format!("{}: material x axis of tube {}", super::style::model_label(m), t.name)])
                .with_show_labels(false),
        )?;
    }
    Ok(())
}

/// At a snap's step: the shape just before it (a thin orange line) and the tips before (orange)
/// and after (white); the key names them (no labels in the view: the two tips can be close).
pub fn snap(rec: &RecordingStream, scene: &Scene, s: &Snap) -> RecResult<()> {
    let pts: Vec<[f32; 3]> = s.before.shape.position.iter().map(f32v).collect();
    let thin = 1.5 * thin(scene, &s.before.shape);
    rec.log(
        paths::SNAP_SHAPE,
        &rerun::LineStrips3D::new([pts])
            .with_colors([SNAP_BEFORE])
            .with_radii([thin])
            .with_labels(["shape just before the snap"])
            .with_show_labels(false),
    )?;
    rec.log(
        paths::SNAP_TIPS,
        &rerun::Points3D::new([f32v(&s.before.shape.tip_position()), f32v(&s.after.shape.tip_position())])
            .with_colors([SNAP_BEFORE, SNAP_AFTER])
            .with_radii([rerun::Radius::new_ui_points(7.0)])
            .with_labels(["tip before the snap", "tip after the snap"])
            .with_show_labels(false),
    )?;
    Ok(())
}

/// After a snap's step: its markers go.
pub fn clear_snap(rec: &RecordingStream) -> RecResult<()> {
    rec.log(paths::SNAP_SHAPE, &rerun::Clear::flat())?;
    rec.log(paths::SNAP_TIPS, &rerun::Clear::flat())
}

/// Half the length of each arm of the measured tip's cross \[m\].
const CROSS: f32 = 0.004;

/// The measured tip (a white cross whose arms reach past the model tips' balls) and points, with
/// a segment from each model's prediction to them.
pub fn marker(rec: &RecordingStream, m: &Marker, models: &[ModelSolution]) -> RecResult<()> {
    let c = f32v(&m.tip);
    let arm = |i: usize| {
        let (mut a, mut b) = (c, c);
        a[i] -= CROSS;
        b[i] += CROSS;
        [a, b]
    };
    rec.log(
        paths::MEASURED,
        &rerun::LineStrips3D::new([arm(0), arm(1), arm(2)])
            .with_colors([MEASURED])
            .with_radii([0.0003])
            .with_labels([format!("measured tip (row {})", m.row)])
            .with_show_labels(false),
    )?;
    if !m.points.is_empty() {
        rec.log(
            paths::MEASURED_POINTS,
            &rerun::Points3D::new(m.points.iter().map(|p| f32v(&p.position)))
                .with_colors([MEASURED])
                .with_radii([0.001]),
        )?;
    }
    for sol in models {
        let sh = &sol.selected().shape;
        if !m.points.is_empty() {
            rec.log(
                paths::point_error_segments(sol.model),
                &rerun::LineStrips3D::new(m.points.iter().map(|p| [f32v(&sh.position_at(p.s)), f32v(&p.position)]))
                    .with_colors([model_color(sol.model)])
                    .with_radii([rerun::Radius::new_ui_points(1.0)]),
            )?;
        }
        let tip = sh.tip_position();
        rec.log(
            paths::tip_error_segment(sol.model),
            &rerun::LineStrips3D::new([[f32v(&tip), f32v(&m.tip)]])
                .with_colors([model_color(sol.model)])
                .with_radii([rerun::Radius::new_ui_points(1.5)])
                .with_labels([format!("{:.2} mm", crate::units::to_mm((tip - m.tip).norm()))])
                .with_show_labels(false),
        )?;
    }
    Ok(())
}
