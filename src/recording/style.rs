//! Fixed colours: one hue per model, lighter shades for inner tubes.

use cannula_core::ModelKind;

/// Profile strips plot −`PROFILE_SCALE`·angle[rad] against s[mm] (2D views have +y down).
pub const PROFILE_SCALE: f64 = 20.0;

/// The fixed colour of a model (RGB).
pub fn model_color(m: ModelKind) -> [u8; 3] {
    match m {
        ModelKind::BendingOnly => [76, 114, 176],
        ModelKind::TransmissionTorsion => [85, 168, 104],
        ModelKind::BendingTorsion => [196, 78, 82],
    }
}

/// The model colour lightened for tube `i` (0 = outermost = the model colour itself).
pub fn tube_shade(c: [u8; 3], i: usize) -> [u8; 3] {
    let f = (0.3 * i as f64).min(0.75);
    c.map(|v| (v as f64 + (255.0 - v as f64) * f).round() as u8)
}
