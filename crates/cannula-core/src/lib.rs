#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
// Index loops over tubes and state offsets mirror the equations (ψ_i, V_ij) one to one.
#![allow(clippy::needless_range_loop)]

pub mod backbone;
pub mod batch;
pub mod branch;
pub mod catalogue;
pub mod equilibrium;
pub mod error;
pub mod math;
pub mod models;
pub mod robot;
pub mod section;
pub mod shape;
pub mod sweep;
pub mod tolerance;

pub use equilibrium::{Convergence, Equilibrium, Stability};
pub use error::{Error, Field, LoadQuantity, Result, TubeQuantity};
pub use models::{solve, Method, ModelKind, ModelSolution, SolveOptions};
pub use robot::{Configuration, Layout, Material, Robot, Segment, Tube, MAX_TUBES};
pub use shape::Shape;
