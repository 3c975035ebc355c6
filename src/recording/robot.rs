//! The robot in 3D: each model's selected backbone (strips with the outermost tube's radius), its
//! tip, the other equilibria (stable: faded model colour; unstable: grey), each tube's material x
//! axis along s for the models that twist (tube colours), snaps, and measured markers.

use super::paths;
use super::style::{model_color, other_color, tube_color, tube_shade, MEASURED, SNAP_AFTER, SNAP_BEFORE};
use super::{f32v, RecResult};
use crate::measurement::markers::Marker;
use crate::scene::Scene;
use cannula_core::sweep::Snap;
use cannula_core::{Equilibrium, ModelKind, ModelSolution};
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

/// A backbone as strips split where the outermost tube changes, with that tube's radius.
fn strips(scene: &Scene, eq: &Equilibrium, c: [u8; 3]) -> rerun::LineStrips3D {
    let tubes = scene.robot.tubes();
    let sh = &eq.shape;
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
        if let Some(s) = strips.last_mut() {
            s.push(f32v(&sh.position[k]));
        }
    }
    rerun::LineStrips3D::new(strips).with_radii(radii).with_colors(colors)
}

/// The selected equilibrium, its twist, and the other equilibria of one model.
pub fn equilibria(rec: &RecordingStream, scene: &Scene, sol: &ModelSolution) -> RecResult<()> {
    let m = sol.model;
    let eq = sol.selected();
    let c = model_color(m);
    rec.log(paths::backbone(m), &strips(scene, eq, c))?;
    rec.log(
        paths::tip(m),
        &rerun::Points3D::new([f32v(&eq.shape.tip_position())])
            .with_colors([c])
            .with_radii([rerun::Radius::new_ui_points(5.0)])
            .with_labels([format!(
                "{} tip ({})",
                super::style::model_label(m),
                if eq.stability.stable { "stable" } else { "UNSTABLE" }
            )])
            .with_show_labels(false),
    )?;
    if m != ModelKind::BendingOnly {
        twist(rec, scene, m, eq)?;
    }
    let others: Vec<&Equilibrium> =
        sol.equilibria.iter().enumerate().filter(|(i, _)| *i != sol.selected).map(|(_, e)| e).collect();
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
                        .with_radii([rerun::Radius::new_ui_points(if stable { 2.0 } else { 1.5 })])
                        .with_labels([format!(
                            "{}: other equilibrium, {} (E = {:.3e} J)",
                            super::style::model_label(m),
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

/// At a snap's step: the shape just before it (faded orange) and the tips before and after.
pub fn snap(rec: &RecordingStream, s: &Snap) -> RecResult<()> {
    let pts: Vec<[f32; 3]> = s.before.shape.position.iter().map(f32v).collect();
    let [r, g, b] = SNAP_BEFORE;
    rec.log(
        paths::SNAP_SHAPE,
        &rerun::LineStrips3D::new([pts])
            .with_colors([rerun::Color::from_unmultiplied_rgba(r, g, b, 170)])
            .with_radii([rerun::Radius::new_ui_points(2.5)])
            .with_labels(["shape just before the snap"])
            .with_show_labels(false),
    )?;
    rec.log(
        paths::SNAP_TIPS,
        &rerun::Points3D::new([f32v(&s.before.shape.tip_position()), f32v(&s.after.shape.tip_position())])
            .with_colors([SNAP_BEFORE, SNAP_AFTER])
            .with_radii([rerun::Radius::new_ui_points(7.0)])
            .with_labels(["tip before the snap", "tip after the snap"])
            .with_show_labels(true),
    )?;
    Ok(())
}

/// After a snap's step: its markers go.
pub fn clear_snap(rec: &RecordingStream) -> RecResult<()> {
    rec.log(paths::SNAP_SHAPE, &rerun::Clear::flat())?;
    rec.log(paths::SNAP_TIPS, &rerun::Clear::flat())
}

/// The measured tip and points, with a segment from each model's prediction to them.
pub fn marker(rec: &RecordingStream, m: &Marker, models: &[ModelSolution]) -> RecResult<()> {
    rec.log(
        paths::MEASURED,
        &rerun::Points3D::new([f32v(&m.tip)])
            .with_colors([MEASURED])
            .with_radii([0.0015])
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
