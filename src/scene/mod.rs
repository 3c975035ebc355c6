//! Scenes: the TOML format ([`file`]), the validated scene ([`Scene`]), running it through the
//! solver core ([`run`]), and measured markers ([`markers`]). No file-system access here: the
//! caller reads files and passes their text.

pub mod compare;
pub mod file;
pub mod fit;
pub mod markers;
pub mod report;
pub mod run;

pub use file::{parse, Actuation, Scene};
pub use run::{run, Run, StepResult};

/// Scenes shipped inside the binary: (name, TOML text).
pub const EMBEDDED: &[(&str, &str)] = &[
    ("full-overlap", include_str!("../../scenes/full-overlap.toml")),
    ("partial-overlap", include_str!("../../scenes/partial-overlap.toml")),
    ("long-cannula", include_str!("../../scenes/long-cannula.toml")),
    ("three-tube", include_str!("../../scenes/three-tube.toml")),
    ("snap-sweep", include_str!("../../scenes/snap-sweep.toml")),
];

/// Name of the default embedded scene.
pub const DEFAULT: &str = "full-overlap";
