#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
// Index loops over tubes and state offsets mirror the equations (ψ_i, V_ij) one to one.
#![allow(clippy::needless_range_loop)]

mod backbone;
pub mod batch;
mod branch;
#[cfg(feature = "catalogue")]
pub mod catalogue;
mod conjugate;
mod equilibrium;
mod error;
pub mod math;
pub mod models;
pub mod prelude;
mod problem;
pub mod reach;
mod robot;
mod rod;
pub mod section;
mod shape;
pub mod sweep;
pub mod tolerance;

pub use equilibrium::{Convergence, Equilibrium, Stability};
pub use error::{Error, Field, LoadQuantity, Result, TubeQuantity};
pub use models::entry::{solve, ModelSolution, SolveOptions};
pub use models::kind::{Method, ModelKind};
pub use problem::Problem;
pub use robot::{
    Configuration, CurvatureTable, Curve, Geometry, Interpolation, Layout, Material, Profile, Robot, Segment,
    StiffnessStep, TableError, Tube, MAX_TUBES,
};
pub(crate) use section::with_tube_count;
pub use shape::Shape;
