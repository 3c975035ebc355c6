//! How things look: one hue per model, one per tube (its twist arrows and its ψ_i(s)), how the
//! comparison models, other equilibria, snaps, loads and markers are told apart, and the labels
//! that say what each drawn thing is.
//!
//! The scene's **primary model** (bending + torsion, the paper's model, when the scene runs it;
//! else the last model listed) is drawn as a solid tube with each tube's radius. The **comparison
//! models** are dashed tubes slightly wider than it, each dash at its own phase along s, so that
//! where the shapes coincide the primary shows between the dashes and every model stays visible.

use crate::scene::Scene;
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

/// The model's name in this scene: under `[loads]` only bending + torsion carries them, so the
/// others say "no load" and it says "loaded".
pub fn scene_label(scene: &Scene, m: ModelKind) -> String {
    match (scene.loads.is_some(), m) {
        (false, _) => model_label(m).to_string(),
        (true, ModelKind::BendingTorsion) => format!("{}, loaded", model_label(m)),
        (true, _) => format!("{}, no load", model_label(m)),
    }
}

/// The model drawn solid (see the module doc).
pub fn primary(scene: &Scene) -> ModelKind {
    if scene.models.contains(&ModelKind::BendingTorsion) {
        ModelKind::BendingTorsion
    } else {
        scene.models.last().copied().unwrap_or(ModelKind::BendingTorsion)
    }
}

/// The dash phase of a comparison drawn beside the primary model: 0, 1, … in the scene's order
/// (the unloaded copy of a loaded scene takes the next one).
pub fn dash_phase(scene: &Scene, m: ModelKind) -> usize {
    let p = primary(scene);
    scene.models.iter().filter(|&&k| k != p).position(|&k| k == m).unwrap_or(0)
}

/// Comparison tubes are this much wider than the primary model's (so they show where they
/// coincide with it).
pub const DASH_WIDEN: f32 = 1.3;
/// Length of a dash and of the gap the primary model shows through \[m\]; a dash pattern repeats
/// every `(comparisons + 1) × DASH` (each comparison takes its slot, the primary the last one).
pub const DASH: f64 = 0.004;
/// Other equilibria are thin lines: this fraction of the outermost tube's radius.
pub const OTHER_WIDTH: f32 = 0.35;

/// The colour of tube `i`'s twist arrows and ψ_i(s) line, distinct from every model colour and
/// from the snap, load and marker colours.
pub fn tube_color(i: usize) -> [u8; 3] {
    const C: [[u8; 3]; 8] = [
        [20, 180, 190],
        [150, 70, 210],
        [210, 60, 170],
        [150, 150, 30],
        [90, 160, 250],
        [120, 90, 60],
        [250, 110, 110],
        [40, 120, 110],
    ];
    C[i % C.len()]
}

/// Other equilibria: stable ones a pale tint of the model colour (thin, never mistaken for the
/// solid selected tube), unstable ones grey.
pub fn other_color(m: ModelKind, stable: bool) -> rerun::Color {
    if stable {
        let [r, g, b] = model_color(m).map(|v| (v as f64 + (255.0 - v as f64) * 0.55).round() as u8);
        rerun::Color::from_rgb(r, g, b)
    } else {
        rerun::Color::from_rgb(120, 120, 120)
    }
}

/// The shape and tip just before a snap.
pub const SNAP_BEFORE: [u8; 3] = [255, 140, 0];
/// The tip just after a snap.
pub const SNAP_AFTER: [u8; 3] = [255, 255, 255];
/// Up and down branches of the hysteresis loop.
pub const UP: [u8; 3] = [230, 90, 80];
/// Down branch.
pub const DOWN: [u8; 3] = [80, 130, 240];
/// Measured markers (light: the viewer's background is dark).
pub const MEASURED: [u8; 3] = [245, 245, 245];
/// The tip force arrow.
pub const LOAD_FORCE: [u8; 3] = [250, 220, 60];
/// The tip moment arrow.
pub const LOAD_MOMENT: [u8; 3] = [240, 120, 240];
/// The weights along the backbone.
pub const LOAD_WEIGHT: [u8; 3] = [140, 200, 255];
/// The bending + torsion shape without the loads, beside the loaded one.
pub const UNLOADED: [u8; 3] = [235, 175, 175];
/// Axes, ticks and titles of the drawn charts.
pub const AXES: [u8; 3] = [160, 160, 160];
