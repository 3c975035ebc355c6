//! Every entity path of a recording, in one place (the code that logs and the tests that read
//! back use the same functions).

use cannula_core::ModelKind;

/// Root of the 3D scene (metres, Z up).
pub const WORLD: &str = "world";
/// The constraint plate.
pub const PLATE: &str = "world/plate";
/// The shape just before a snap (logged at the snap step, cleared at the next).
pub const SNAP_SHAPE: &str = "world/snap/before";
/// Tips before and after a snap (logged at the snap step, cleared at the next).
pub const SNAP_TIPS: &str = "world/snap/tips";
/// The tip force arrow [N, drawn to the recording's force scale].
pub const LOAD_FORCE: &str = "world/loads/tip_force";
/// The tip moment arrow [N·m].
pub const LOAD_MOMENT: &str = "world/loads/tip_moment";
/// The weights along the backbone [N/m].
pub const LOAD_WEIGHT: &str = "world/loads/weight";
/// The tip's compliance ellipsoid.
pub const COMPLIANCE: &str = "world/loads/compliance";
/// The unloaded shape at the same inputs, faded.
pub const UNLOADED: &str = "world/bending_torsion/unloaded";
/// Measured tip.
pub const MEASURED: &str = "world/markers/measured";
/// Measured backbone points.
pub const MEASURED_POINTS: &str = "world/markers/points";
/// Energy released by each snap \[J\] (points on the step timeline).
pub const SNAP_ENERGY: &str = "plots/snap_energy_j";
/// The hysteresis loop (2D view with drawn axes).
pub const HYSTERESIS: &str = "hysteresis";
/// Snap and branch-change messages.
pub const EVENTS: &str = "events";
/// Static summary document.
pub const SUMMARY: &str = "summary";
/// The scene file's keys and values as written, one `key = value` line each (static).
pub const PARAMETERS: &str = "parameters";
/// Per-step text.
pub const INFO: &str = "info";
/// The colour key (2D view).
pub const KEY: &str = "key";

/// Selected equilibrium's backbone.
pub fn backbone(m: ModelKind) -> String {
    format!("world/{}/backbone", m.name())
}
/// Selected equilibrium's tip.
pub fn tip(m: ModelKind) -> String {
    format!("world/{}/tip", m.name())
}
/// The k-th other equilibrium.
pub fn other(m: ModelKind, k: usize) -> String {
    format!("world/{}/others/{k}", m.name())
}
/// Tube `tube`'s material x axis along s (the twist ψ_i(s)).
pub fn twist(m: ModelKind, tube: &str) -> String {
    format!("world/{}/twist/{tube}", m.name())
}
/// Segment from a model's tip to the measured tip.
pub fn tip_error_segment(m: ModelKind) -> String {
    format!("world/markers/error/{}", m.name())
}
/// Segments from the model's backbone to the measured points.
pub fn point_error_segments(m: ModelKind) -> String {
    format!("world/markers/point_error/{}", m.name())
}
/// Profile `quantity` (e.g. `phi_deg`) of one series (a model, or a model and a tube).
pub fn profile(quantity: &str, series: &str) -> String {
    format!("profiles/{quantity}/{series}")
}
/// The parent of one profile's series.
pub fn profile_view(quantity: &str) -> String {
    format!("profiles/{quantity}")
}
/// Tip coordinate `axis` (x, y, z) of a model \[mm\] on the step timeline.
pub fn tip_plot(axis: char, m: ModelKind) -> String {
    format!("plots/tip_{axis}_mm/{}", m.name())
}
/// The parent of one tip-coordinate plot.
pub fn tip_plot_view(axis: char) -> String {
    format!("plots/tip_{axis}_mm")
}
/// An input on the step timeline: `quantity` is `alpha_deg`, `beta_mm` or the swept input's
/// `<timeline>_<unit>`; `series` names the tube.
pub fn input_plot(quantity: &str, series: &str) -> String {
    format!("plots/{quantity}/{series}")
}
/// Tip error against the markers \[mm\].
pub fn tip_error_plot(m: ModelKind) -> String {
    format!("plots/tip_error_mm/{}", m.name())
}
