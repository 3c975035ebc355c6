//! The solver core: tubes, configurations, the paper's three models, all equilibria with their
//! stability, and sweeps with snapping. Knows nothing of files, scenes or Rerun.

pub mod bending;
pub mod config;
pub mod equilibrium;
pub mod kinematics;
pub mod model;
pub mod sweep;
pub mod torsion;
pub mod transmission;
pub mod tube;
pub mod two_tube;

pub use config::{Configuration, Layout, Segment};
pub use equilibrium::{Convergence, Equilibrium, Method, ModelKind, Stability};
pub use kinematics::Shape;
pub use tube::{Material, Robot, Tube};
