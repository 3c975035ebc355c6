//! The paper's bending-and-torsion model: every tube twists along its whole length.
//!
//! - [`ShootingSolver`]: the numerical boundary-value solver for any number of tubes (integration
//!   from the tips with the variational equations), with Newton on the tip angles, the
//!   equilibrium search over a [`SearchRange`], the step chosen for a tip accuracy
//!   ([`StepChoice`]) and the warm-start predictor ([`predict_from`], [`Linearisation`]);
//! - [`ClosedForm`]: the paper's two-tube solution with Jacobi elliptic functions, and
//!   [`ClosedTip`], its tip pose without the shape.

mod accuracy;
mod closed_form;
mod closed_tip;
mod newton;
mod predictor;
mod search;
mod shooting;

pub(crate) use crate::problem::Problem;
pub use accuracy::{StepChoice, MIN_STEP};
pub use closed_form::{ClosedForm, MAX_TWIST_TURNS, ROOT_SAMPLES, TOP_MARGIN, TOP_STEP};
pub use closed_tip::ClosedTip;
pub use newton::TipSolution;
pub use predictor::{predict_from, rigid_guess, Linearisation};
pub use search::SearchRange;
pub use shooting::{Integrator, Pass, ShootingSolver, Shot, TipPose};
