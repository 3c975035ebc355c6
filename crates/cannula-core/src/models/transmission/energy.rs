//! The transmission model's energy U(ψ^c) with its gradient and Hessian, from the section kernel.
//!
//! U(ψ^c) = Σ_i GJ_i (ψ_i^c − α_i)² / (2 D_i) + Σ_segments ℓ · ½ Σ_i EI_i |ū − z_i|²; the
//! bending term's gradient is ℓ GJ_i ψ_i'' (the torsion law with ψ' = 0) and its Hessian
//! ℓ GJ_i ∂ψ_i''/∂ψ_k.

use crate::robot::{Configuration, Layout, Profile, GAUSS4};
use crate::section::Section;
use nalgebra::Vector2;

/// Largest sub-interval of the Gauss–Legendre quadrature where the bending term varies \[m\]
/// (4 points per 2 mm: relative errors ~ (2 mm · 1/(curvature radius or twist period))⁸).
const QUADRATURE_STEP: f64 = 2e-3;

/// One quadrature point of a segment: weight \[m\], each tube's precurvature (u*_x, u*_y) and
/// free twist ∫ u*_z there \[rad\].
pub struct QuadraturePoint {
    weight: f64,
    precurvature: Vec<Vector2<f64>>,
    free_twist: Vec<f64>,
}

/// The quadrature points of each segment: its midpoint with the segment's length where the
/// bending term is constant along it (arcs without twist), else Gauss–Legendre on ≤ 2 mm pieces.
pub fn quadrature(
    sections: &[Section],
    layout: &Layout,
    beta: &[f64],
    profiles: &[Option<Profile>],
) -> Vec<Vec<QuadraturePoint>> {
    let n = beta.len();
    layout
        .segments
        .iter()
        .zip(sections)
        .map(|(seg, sec)| {
            let twisting = (0..n).any(|i| seg.present[i] && profiles[i].as_ref().is_some_and(|p| p.twisted));
            let len = seg.s1 - seg.s0;
            let (pieces, points): (usize, &[(f64, f64)]) = if sec.is_varying() || twisting {
                ((len / QUADRATURE_STEP).ceil().max(1.0) as usize, &GAUSS4)
            } else {
                (1, &[(0.0, 2.0)])
            };
            let h = len / pieces as f64;
            (0..pieces)
                .flat_map(|piece| {
                    points.iter().map(move |&(x, w)| (seg.s0 + h * (piece as f64 + 0.5 * (1.0 + x)), 0.5 * w * h))
                })
                .map(|(s, weight)| QuadraturePoint {
                    weight,
                    precurvature: (0..n)
                        .map(|i| match &sec.varying[i] {
                            Some((p, b)) => p.on_curve(s - b).0.xy(),
                            None => sec.precurvature[i],
                        })
                        .collect(),
                    free_twist: (0..n)
                        .map(|i| profiles[i].as_ref().map_or(0.0, |p| p.free_twist_in_front(beta[i], s)))
                        .collect(),
                })
                .collect()
        })
        .collect()
}

/// Energy, gradient and Hessian at fixed tube angles of the curved parts.
pub struct Terms {
    /// U \[J\].
    pub energy: f64,
    /// ∂U/∂ψ^c [J/rad].
    pub gradient: Vec<f64>,
    /// ∂²U/∂ψ^c², row-major [J/rad²].
    pub hessian: Vec<f64>,
}

/// The transmission model of one configuration: sections, lengths and the tubes free to turn.
pub struct Energy<'a> {
    /// Sections of the layout.
    pub sections: &'a [Section],
    /// The configuration.
    pub cfg: &'a Configuration,
    /// Transmission length D_i from the actuator to where the curve starts in the robot \[m\].
    pub transmission: Vec<f64>,
    /// GJ_i of the transmission [N·m²] (D_i / ∫ dσ/GJ for a stepped tube).
    pub gj: Vec<f64>,
    /// Tubes with a transmission and a curve: the others keep ψ^c = α.
    pub free: Vec<usize>,
    /// The quadrature points of each segment ([`quadrature`]).
    pub quadrature: Vec<Vec<QuadraturePoint>>,
}

impl Energy<'_> {
    /// U, ∇U and ∇²U at `x` (all n tube angles).
    pub fn terms(&self, x: &[f64]) -> Terms {
        crate::with_tube_count!(x.len(), N => self.terms_n::<N>(x))
    }

    fn terms_n<const N: usize>(&self, x: &[f64]) -> Terms {
        let mut t = Terms { energy: 0.0, gradient: vec![0.0; N], hessian: vec![0.0; N * N] };
        let zeros = [0.0; N];
        for (sec, points) in self.sections.iter().zip(&self.quadrature) {
            for q in points {
                let mut psi = [0.0; N];
                let mut k = ([Vector2::zeros(); N], [0.0; N]);
                for i in 0..N {
                    psi[i] = x[i] + q.free_twist[i];
                    k.0[i] = q.precurvature[i];
                }
                let l = sec.local_with(&k, &psi);
                let w = q.weight;
                t.energy += w * sec.energy_density(&l, &zeros);
                let acc = sec.twist_acceleration(&l);
                let jac = sec.twist_jacobian(&l);
                for i in 0..N {
                    t.gradient[i] += w * sec.gj[i] * acc[i];
                    for q in 0..N {
                        t.hessian[i * N + q] += w * sec.gj[i] * jac[i][q];
                    }
                }
            }
        }
        for &i in &self.free {
            let (d, a) = (self.transmission[i], self.cfg.alpha[i]);
            t.energy += 0.5 * self.gj[i] * (x[i] - a).powi(2) / d;
            t.gradient[i] += self.gj[i] * (x[i] - a) / d;
            t.hessian[i * N + i] += self.gj[i] / d;
        }
        t
    }
}
