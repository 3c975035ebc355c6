//! The rod pass: one integration of the bending-and-torsion equations from the distal tip to
//! the plate, with or without external loads, generic over what it computes
//! ([`Computes`]: loads, the frame, the conjugate-point test, the shape, β sensitivities).
//! Both shooting models (`bending_torsion`'s unloaded solver and `loaded`) are this pass, the
//! way the Vanderbilt C++ reference has one state equation with compile-time options.
//!
//! In the Bishop frame B(s) of the backbone (u_z = 0), with the constitutive kernel of
//! `section.rs` (z_i = R_z(ψ_i) u*_i, weights w_i = EI_i/Σ EI):
//!
//! - ū = Σ w_i z_i, plus (Σ EI)⁻¹ (Rᵀ m)_xy with loads (the section's bending moment is
//!   Σ EI_i (ū − z_i));
//! - ψ_i' = q_i + u*_iz, q_i' = (EI_i/GJ_i)(ū_x z_iy − ū_y z_ix) (q_i the torsional strain);
//! - with the frame: R' = R û, p' = R e_z; with loads also n' = −f(s), m' = −p' × n (n, m the
//!   internal force and moment the distal part exerts on the proximal part, world frame);
//! - the stored energy ∫ ½ Σ EI_i |ū − z_i|² + ½ Σ GJ_i q_i² ds rides along.
//!
//! Without loads m ≡ 0 and the frame does not feed back, so Newton's unknowns are the tip
//! angles ψ_i(tip_i) alone and the frame is integrated only when the tip or the shape is asked.
//! With loads the unknowns add the tip frame R(ℓ) (perturbed as R(ℓ) exp(ŵ)). Tangent columns
//! (the variational equations) ride along for Newton's directions and, on request, for the tip
//! force F, the tip moment M and each β_j. A β_j shift moves tube j's section ends (its tip,
//! curve start, stiffness steps): the jump J f_above(y⁺) − f_moved(y) of the right-hand side at
//! each such end ([`jumps`]), and where tube j's precurvature varies inside a section the forcing
//! −∂f/∂σ_j.

mod jumps;
mod pass;
mod rates;
mod slots;

pub(crate) use pass::{distal_shares, integrate, pass_len, Computes, End, Options, Residual, TipConditions};
pub(crate) use rates::SectionLoad;
