//! The two-tube snap-free design test of `model.md`, as reported.

use super::schema::DesignCheck;
use crate::units::{show, Unit};
use cannula_core::models::bending_torsion::ClosedForm;
use cannula_core::{Configuration, Curve, Interpolation, Robot, Tube};

/// The snap-free test for a two-tube scene at `cfg` (None for other tube counts).
pub fn design_check(robot: &Robot, cfg: &Configuration) -> Option<DesignCheck> {
    let tt = ClosedForm::new(robot, cfg).ok()?;
    Some(DesignCheck { lambda: tt.lambda(), b: tt.b(), margin: tt.snap_free_margin(), snap_free: tt.is_snap_free() })
}

/// What a tube is when it is not a planar arc with sharp ends and uniform stiffness (None for
/// those).
fn curve_words(t: &Tube) -> Option<String> {
    let mut parts = Vec::new();
    if let Curve::Table(table) = &t.curve {
        let how = match table.interpolation() {
            Interpolation::Linear => "linear",
            Interpolation::Cubic => "cubic",
        };
        parts.push(format!("a curvature table ({} knots, {how})", table.knots().len()));
    }
    if t.precurvature_torsion != 0.0 {
        parts.push(format!("a torsional precurvature of {}", show(t.precurvature_torsion, Unit::PerMm)));
    }
    if t.onset_width > 0.0 {
        parts.push(format!("ends smoothed over {}", show(t.onset_width, Unit::Mm)));
    }
    if !t.stiffness_steps.is_empty() {
        let at: Vec<String> = t.stiffness_steps.iter().map(|s| show(s.from, Unit::Mm)).collect();
        parts.push(format!("stiffness steps at {}", at.join(", ")));
    }
    (!parts.is_empty()).then(|| format!("{} has {}", t.name, parts.join(" and ")))
}

/// Notes on the models a scene's tubes allow: the two-tube closed form and the snap-free test
/// hold only for planar arcs of constant curvature, so other tubes are solved numerically.
pub fn tube_notes(robot: &Robot) -> Vec<String> {
    let words: Vec<String> = robot.tubes().iter().filter_map(curve_words).collect();
    if words.is_empty() {
        return Vec::new();
    }
    let mut note = format!("not planar arcs of uniform stiffness: {}", words.join("; "));
    if robot.len() == 2 {
        note.push_str(
            "; the two-tube closed form and the snap-free design test hold only for planar arcs of constant curvature and stiffness, so bending_torsion is solved numerically and the design test is not made",
        );
    }
    vec![note]
}
