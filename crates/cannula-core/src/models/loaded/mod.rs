//! The externally loaded model (Rucker, Jones & Webster, T-RO 2010, written in the Bishop frame
//! of the unloaded model): every tube shares the backbone's position and bending, each has its
//! own torsion, and the backbone carries an internal force and moment balancing a tip force, a
//! tip moment and distributed forces (weights). With no load it is the paper's bending-and-
//! torsion model (the same equations, so the same shapes to the integrator's accuracy).
//!
//! - [`Loads`]: what loads a robot can carry (world frame, dead loads);
//! - [`LoadedSolver`]: one integration tip → plate with the variational equations, Newton on the
//!   tip frame and tip angles, stability (no conjugate point: det D(s) > 0 from the tip to the
//!   actuators), a continuation in the load;
//! - [`TipSensitivity`]: the tip Jacobian ∂pose/∂(α, β) and the compliance ∂pose/∂(F, M)
//!   ([`Sensitivities`]: both, or the Jacobian alone);
//! - [`LoadedSweeper`]: sweeps of an actuator input or of the load scale with folds and snaps,
//!   and the step for a tip accuracy in metres under the loads ([`LoadedSweeper::for_accuracy`]).
//!
//! The two-tube closed form (`bending_torsion::closed_form`) is the unloaded model's only.

mod accuracy;
mod continuation;
mod loads;
mod sensitivity;
mod shooting;
mod solver;

pub use continuation::{LoadedInput, LoadedSweeper};
pub use loads::{Loads, NITINOL_DENSITY, STANDARD_GRAVITY};
pub use sensitivity::{Sensitivities, TipSensitivity};
pub use solver::{LoadedEquilibrium, LoadedSolver, LoadedStart};
