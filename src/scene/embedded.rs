//! Scenes shipped inside the binary.

/// (name, TOML text) of every embedded scene.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("full-overlap", include_str!("../../scenes/full-overlap.toml")),
    ("partial-overlap", include_str!("../../scenes/partial-overlap.toml")),
    ("long-cannula", include_str!("../../scenes/long-cannula.toml")),
    ("three-tube", include_str!("../../scenes/three-tube.toml")),
    ("snap-sweep", include_str!("../../scenes/snap-sweep.toml")),
    ("tip-load", include_str!("../../scenes/tip-load.toml")),
    ("helical", include_str!("../../scenes/helical.toml")),
];

/// Name of the default embedded scene.
pub const DEFAULT: &str = "full-overlap";

/// The text of embedded scene `name`, if there is one.
pub fn embedded(name: &str) -> Option<&'static str> {
    EMBEDDED.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The names of the embedded scenes, comma-separated.
pub fn names() -> String {
    EMBEDDED.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
}
