//! Stiffness along a tube: EI and GJ piecewise constant in σ, the arc length from the tube's
//! proximal end (a stepped or laser-cut tube). From each step's `from` on, its values hold; before
//! the first step the tube's own `bending_stiffness` and `torsional_stiffness`.
//!
//! Behind the plate a tube is a straight transmission carrying a constant torque T from its
//! actuator to the plate: ψ(plate) − α = T ∫ dσ/GJ(σ) over the transmission, so with
//! q(0) = T / GJ(plate) the actuator angle is α = ψ(0) + λ q(0), λ = −GJ(plate) ∫ dσ/GJ (the
//! plate lever; λ = β for a uniform tube).

/// A change of a tube's stiffness from arc length `from` on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessStep {
    /// Arc length from the tube's proximal end where the step starts \[m\].
    pub from: f64,
    /// EI from here on [N·m²].
    pub bending: f64,
    /// GJ from here on [N·m²].
    pub torsional: f64,
}

/// (EI, GJ) at σ for a tube of base stiffness `base` and `steps` (ascending in `from`).
pub(crate) fn at(base: (f64, f64), steps: &[StiffnessStep], sigma: f64) -> (f64, f64) {
    steps.iter().take_while(|s| s.from <= sigma).last().map_or(base, |s| (s.bending, s.torsional))
}

/// ∫_{σ0}^{σ1} dσ/GJ(σ) [1/(N·m)] (σ0 ≤ σ1).
pub(crate) fn torsional_compliance(base: (f64, f64), steps: &[StiffnessStep], (s0, s1): (f64, f64)) -> f64 {
    let mut total = 0.0;
    let mut lo = s0;
    let cuts = steps.iter().map(|s| s.from).filter(|&f| f > s0 && f < s1).chain([s1]);
    for hi in cuts {
        total += (hi - lo) / at(base, steps, 0.5 * (lo + hi)).1;
        lo = hi;
    }
    total
}
