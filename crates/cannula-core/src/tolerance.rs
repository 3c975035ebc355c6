//! Named tolerances: every "same root", "same length" and "close enough" decision of the core.

/// Two arc lengths closer than this are the same section boundary, and an actuator this far in
/// front of the plate still counts as at the plate \[m\].
pub const LENGTH_EPS: f64 = 1e-12;

/// Two equilibria whose tip angles differ by less than this (max-norm) are the same root
/// (deduplication after polishing) \[rad\].
pub const SAME_EQUILIBRIUM: f64 = 1e-7;

/// An equilibrium farther than this from the continued branch (max-norm of tip angles) is
/// listed as another equilibrium beside it \[rad\].
pub const DISTINCT_EQUILIBRIUM: f64 = 1e-6;

/// The branch tolerance: a warm start whose corrected tip angles lie farther than this from the
/// prediction they were corrected from (max-norm) has left the branch (lists, sweeps and the
/// loaded model alike) \[rad\].
pub const BRANCH_JUMP: f64 = 0.5;

/// A sweep step that fails and is bisected down to the fold tolerance is a snap only if the
/// state it lands on after the bracket is farther than this from the state before it (max-norm
/// of tip angles): otherwise the branch goes on through the bracket (the step was refused for
/// its length, e.g. a predictor that missed), and no snap is reported \[rad\].
pub const SNAP_JUMP: f64 = 1e-2;

/// A search start whose Newton iterate comes this close to a known candidate stops early:
/// it is heading for a root already found \[rad\].
pub const NEAR_CANDIDATE: f64 = 1e-3;

/// Newton steps taken with a residual below this integrate the shape too (the converging shot
/// doubles as the shape and stability pass) \[rad\].
pub const QUADRATIC_REGION: f64 = 1e-5;

/// A tip solve's Newton step taken with a residual below this makes the pass at its iterate carry
/// the linearisation (Jacobians, conjugate-point test) without the frame: the next step lands
/// within [`QUADRATIC_REGION`] (on the peers' walk the residual went down as 0.5 r² or faster),
/// and the tip comes from a pass without columns at the root \[rad\].
pub const LINEARISE_REGION: f64 = 2e-3;

/// The largest Newton step between the iterate where a tip solve linearised and its root; a
/// longer one, or a stability measure within [`STABILITY_GUARD`] of zero, makes the final pass
/// carry the linearisation again at the root \[rad\].
pub const LINEARISED_OFFSET: f64 = 1e-6;

/// A stability measure (det ∂α/∂ψ_tip or the smallest det V(s), both 1 for a torsionally rigid
/// robot) below this is near a fold: evaluated at the root itself, not a Newton step before it.
pub const STABILITY_GUARD: f64 = 1e-3;

/// Closed-form tip roots closer than this are one root \[rad\].
pub const SAME_TIP_ROOT: f64 = 1e-9;

/// Brent tolerance on the closed form's tip value θ_L \[rad\].
pub const TIP_ROOT_XTOL: f64 = 1e-14;

/// A closed-form equilibrium converged when |θ'(L)| + |h(θ_L) − Δα| is below this \[rad\].
pub const CLOSED_FORM_RESIDUAL: f64 = 1e-9;

/// Curvature magnitudes below this count as a straight backbone (φ undefined) [1/m].
pub const STRAIGHT_CURVATURE: f64 = 1e-12;

/// Coarsest tolerance the equilibrium search accepts before polishing \[rad\].
pub const SEARCH_TOLERANCE: f64 = 1e-10;
