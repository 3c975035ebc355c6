//! The paper's three models, each in its own module, the loaded bending-and-torsion model, and
//! one entry point ([`crate::solve`]) that solves any of them for one configuration, under loads or not.

pub mod bending_only;
pub mod bending_torsion;
pub(crate) mod entry;
pub(crate) mod kind;
pub mod loaded;
pub mod transmission;

pub(crate) use entry::{solve, ModelSolution, SolveOptions};
pub(crate) use kind::{Method, ModelKind};

/// Starts per relative angle of the transmission model's search.
pub const TRANSMISSION_STARTS: usize = 12;
