//! Path dependence: quasi-static sweeps of one actuator input with branch continuation, fold
//! location, snapping and hysteresis (bending-and-torsion model, any number of tubes).
//!
//! Each step predicts the tip angles from the previous equilibrium (δψ_tip = J⁻¹ δα), corrects
//! with Newton and keeps the result if it continues the branch (converged, stable, within
//! [`BRANCH_JUMP`](crate::tolerance::BRANCH_JUMP) of the prediction). Otherwise the
//! fold is bracketed and bisected on the input to `fold_tolerance`; the robot then snaps to the
//! stable equilibrium just past the fold that is nearest (max-norm of tip angles) to the state at
//! the fold, and the sweep goes on from there. Each snap is reported with the energy released.

mod continuation;
mod design;
mod input;
mod ramp;

pub(crate) use continuation::{advance, sweep_branch, Advanced, Sweepable};
pub use continuation::{Continuation, Snap, Sweep, SweepStep};
pub use design::rotation_check;
pub use input::Input;
pub use ramp::{ramp, ramp_len};
