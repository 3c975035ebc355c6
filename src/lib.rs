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
//!
//! # Example
//!
//! The independent cross-check case of `model.md`, solved by the closed form and by the
//! numerical boundary-value solver:
//!
//! ```
//! use cannula::mechanics::torsion::{Problem, TorsionSolver};
//! use cannula::mechanics::two_tube::TwoTube;
//! use cannula::mechanics::{Configuration, Material, Robot, Tube};
//!
//! let nitinol = Material { youngs_modulus: 60e9, poisson_ratio: 0.3, shear_modulus: None };
//! // Outermost first: OD, ID, straight length, curved length [m], precurvature [1/m].
//! let outer = Tube::from_material("outer", 1.6e-3, 1.2e-3, 0.020, 0.125, 5.0, nitinol);
//! let inner = Tube::from_material("inner", 1.1e-3, 0.8e-3, 0.050, 0.150, 5.0, nitinol);
//! let robot = Robot::new(vec![outer, inner])?;
//! // α [rad] and actuator positions β [m] (s = 0 is the constraint plate).
//! let cfg = Configuration { alpha: vec![2.0, 0.0], beta: vec![-0.020, -0.050] };
//!
//! let closed = TwoTube::new(&robot, &cfg)?.equilibria(2.5e-4);
//! assert_eq!(closed.len(), 1);
//! let tip = closed[0].shape.tip_position();
//! assert!((tip - nalgebra::Vector3::new(0.04309428, 0.00505343, 0.14131428)).amax() < 1e-7);
//!
//! let solver = TorsionSolver::default();
//! let numeric = solver.solve_from(&Problem::new(&robot, &cfg)?, &cfg.alpha);
//! assert!(numeric.convergence.converged && numeric.stability.stable);
//! assert!((numeric.shape.tip_position() - tip).amax() < 1e-9);
//! # Ok::<(), cannula::Error>(())
//! ```
#![warn(missing_docs)]

pub mod error;
pub mod math;
pub mod mechanics;

pub use error::{Error, Result};
pub mod recording;
pub mod scene;
