//! The types most programs need, in one import: `use cannula_core::prelude::*;`.

pub use crate::batch::{BatchSolver, Continuity, ListSolver, Output};
pub use crate::models::bending_torsion::{ClosedForm, Integrator, SearchRange, ShootingSolver, TipSolution};
pub use crate::models::loaded::{LoadedEquilibrium, LoadedSolver, LoadedSweeper, Loads};
pub use crate::sweep::{Continuation, Input, Snap, Sweep};
pub use crate::{
    solve, Configuration, Equilibrium, Error, Geometry, Material, ModelKind, ModelSolution, Problem, Result, Robot,
    Shape, SolveOptions, Tube,
};
