//! The command-line front end: one file per command (`render`, `solve`, `fit`, `sample`, `reach`,
//! `diff`, `scenes`) and the pieces that touch the outside world: the scene as loaded with the files it
//! names, files, the viewer address, progress, standard output.

pub mod diff;
pub mod files;
pub mod fit;
pub mod loaded;
pub mod progress;
pub mod reach;
pub mod render;
pub mod sample;
pub mod scenes;
pub mod solve;
pub mod stdout;
pub mod steps;
pub mod targets;
pub mod viewer;

/// Output formats of `solve` and `fit`.
#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
pub enum Format {
    /// An aligned table.
    Table,
    /// JSON (`solve`: schema_version 1).
    Json,
    /// CSV, one row per step and model.
    Csv,
}
