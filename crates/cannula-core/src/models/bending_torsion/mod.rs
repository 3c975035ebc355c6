//! The paper's bending-and-torsion model: every tube twists along its whole length.
//!
//! - [`shooting`]: the numerical boundary-value solver for any number of tubes (integration from
//!   the tips with the variational equations), with [`newton`] on the tip angles, the
//!   equilibrium [`search`] and the warm-start [`predictor`];
//! - [`closed_form`]: the paper's two-tube solution with Jacobi elliptic functions.

pub mod accuracy;
pub mod closed_form;
pub mod closed_tip;
pub mod newton;
pub mod predictor;
pub mod problem;
pub mod search;
pub mod shooting;
pub mod state;

pub use accuracy::StepChoice;
pub use closed_form::ClosedForm;
pub use closed_tip::ClosedTip;
pub use newton::TipSolution;
pub use predictor::{predict_from, rigid_guess, Linearisation};
pub use problem::Problem;
pub use search::{twist_bound, SearchRange};
pub use shooting::{Integrator, Pass, ShootingSolver, Shot, TipPose};
