//! Fixed colours: one hue per model, one per tube for the twist, and how other equilibria look.

use cannula_core::ModelKind;

/// The fixed colour of a model (RGB).
pub fn model_color(m: ModelKind) -> [u8; 3] {
    match m {
        ModelKind::BendingOnly => [76, 114, 176],
        ModelKind::TransmissionTorsion => [85, 168, 104],
        ModelKind::BendingTorsion => [196, 78, 82],
    }
}

/// The model's name as a person reads it.
pub fn model_label(m: ModelKind) -> &'static str {
    match m {
        ModelKind::BendingOnly => "bending-only",
        ModelKind::TransmissionTorsion => "transmission torsion",
        ModelKind::BendingTorsion => "bending + torsion",
    }
}

/// The model colour lightened for tube `i` (0 = outermost = the model colour itself).
pub fn tube_shade(c: [u8; 3], i: usize) -> [u8; 3] {
    let f = (0.3 * i as f64).min(0.75);
    c.map(|v| (v as f64 + (255.0 - v as f64) * f).round() as u8)
}

/// The colour of tube `i`'s twist arrows (material x axis), distinct from every model colour.
pub fn tube_color(i: usize) -> [u8; 3] {
    const C: [[u8; 3]; 8] = [
        [240, 150, 20],
        [150, 70, 210],
        [20, 180, 190],
        [210, 60, 170],
        [120, 120, 20],
        [40, 40, 40],
        [250, 110, 110],
        [90, 160, 250],
    ];
    C[i % C.len()]
}

/// Other equilibria: stable ones in the model colour, faded; unstable ones grey.
pub fn other_color(m: ModelKind, stable: bool) -> rerun::Color {
    if stable {
        let [r, g, b] = model_color(m);
        rerun::Color::from_unmultiplied_rgba(r, g, b, 150)
    } else {
        rerun::Color::from_unmultiplied_rgba(110, 110, 110, 230)
    }
}

/// Before / after a snap.
pub const SNAP_BEFORE: [u8; 3] = [255, 140, 0];
/// After a snap.
pub const SNAP_AFTER: [u8; 3] = [230, 200, 0];
/// Up and down branches of the hysteresis loop.
pub const UP: [u8; 3] = [200, 60, 60];
/// Down branch.
pub const DOWN: [u8; 3] = [50, 90, 200];
/// Measured markers (light: the viewer's background is dark).
pub const MEASURED: [u8; 3] = [235, 235, 235];
/// Inputs on the step plots.
pub const INPUT: [u8; 3] = [60, 60, 60];
/// The tip force arrow.
pub const LOAD_FORCE: [u8; 3] = [250, 220, 60];
/// The tip moment arrow.
pub const LOAD_MOMENT: [u8; 3] = [240, 120, 240];
/// The weights along the backbone.
pub const LOAD_WEIGHT: [u8; 3] = [140, 200, 255];
