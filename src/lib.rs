//! cannula: shapes of concentric-tube robots (active cannulas) from the mechanics of Rucker &
//! Webster (2008), for any number of tubes, written to Rerun recordings.
//!
//! Layers (dependencies point down only):
//! - [`math`]: elliptic functions, root finding, rotations;
//! - [`mechanics`]: the solver core (tubes, three models, equilibria, stability, sweeps);
//! - [`scene`]: scene files (TOML) and marker files (CSV) → validated domain objects, and
//!   the comparison with measurements;
//! - [`recording`]: the scene builder that turns results into Rerun archetypes.
//!
//! Units: SI (m, rad, Pa, N·m², J) everywhere inside the library.
#![warn(missing_docs)]

pub mod error;
pub mod math;
pub mod mechanics;

pub use error::{Error, Result};
pub mod recording;
pub mod scene;
