//! cannula: shapes of concentric-tube robots (active cannulas) from the mechanics of Rucker &
//! Webster (2008), for any number of tubes, written to Rerun recordings.
//!
//! The mechanics live in the [`cannula_core`] crate (re-exported as [`core`]); this crate is the
//! application around it. Layers (dependencies point down only):
//! - [`scene`]: scene files (TOML) → validated scenes, and running them through the core;
//! - [`measurement`]: measured markers (CSV), errors, registration, input model, calibration;
//! - [`report`]: the JSON schema of results and its CSV / table renderings;
//! - [`recording`]: the scene builder that turns results into Rerun archetypes;
//! - [`units`]: every conversion between file units (mm, deg, GPa) and SI;
//! - [`cli`]: the front end shared by the command line (`src/main.rs`: flags, exit codes) and the
//!   Python module (`crates/cannula-py`): files read and written atomically, one function per
//!   command, errors worded for the user (anyhow: this is the program's edge).
//!
//! Units: SI (m, rad, Pa, N·m², J) everywhere inside.
//!
//! # Example
//!
//! Parse the embedded default scene, solve it and build its report:
//!
//! ```
//! let text = cannula::scene::embedded(cannula::scene::DEFAULT).expect("embedded");
//! let scene = cannula::scene::parse(text)?;
//! let run = cannula::scene::run(&scene, None, &|_, _| {})?;
//! let rep = cannula::report::report(&scene, &run, false);
//! assert_eq!(rep.steps.len(), run.steps.len());
//! assert!(rep.design.is_some_and(|d| !d.snap_free));
//! # Ok::<(), cannula::Error>(())
//! ```
#![warn(missing_docs)]
// Index loops over tubes mirror the equations (α_i, β_i) one to one.
#![allow(clippy::needless_range_loop)]

pub use cannula_core as core;

// The doc comments of the command's flags are its `--help` text, written for a terminal
// (`<tube>`, `[MiB]`), not rustdoc links or HTML.
#[allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links, rustdoc::private_intra_doc_links)]
pub mod cli;
pub mod diff;
pub mod error;
pub mod measurement;
pub mod recording;
pub mod report;
pub mod scene;
pub mod study;
pub mod units;

pub use error::{Error, Result};
