//! The transmission model's energy U(ψ^c) with its gradient and Hessian, from the section kernel.
//!
//! U(ψ^c) = Σ_i GJ_i (ψ_i^c − α_i)² / (2 D_i) + Σ_segments ℓ · ½ Σ_i EI_i |ū − z_i|²; the
//! bending term's gradient is ℓ GJ_i ψ_i'' (the torsion law with ψ' = 0) and its Hessian
//! ℓ GJ_i ∂ψ_i''/∂ψ_k.

use crate::robot::{Configuration, Layout};
use crate::section::Section;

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
    /// The layout.
    pub layout: &'a Layout,
    /// The configuration.
    pub cfg: &'a Configuration,
    /// Transmission length D_i from the actuator to where the curve starts in the robot \[m\].
    pub transmission: Vec<f64>,
    /// GJ_i [N·m²].
    pub gj: Vec<f64>,
    /// Tubes with a transmission and a curve: the others keep ψ^c = α.
    pub free: Vec<usize>,
}

impl Energy<'_> {
    /// U, ∇U and ∇²U at `x` (all n tube angles).
    pub fn terms(&self, x: &[f64]) -> Terms {
        crate::with_tube_count!(x.len(), N => self.terms_n::<N>(x))
    }

    fn terms_n<const N: usize>(&self, x: &[f64]) -> Terms {
        let mut t = Terms { energy: 0.0, gradient: vec![0.0; N], hessian: vec![0.0; N * N] };
        let zeros = [0.0; N];
        for (k, seg) in self.layout.segments.iter().enumerate() {
            let len = seg.s1 - seg.s0;
            let sec = &self.sections[k];
            let l = sec.local::<N>(x);
            t.energy += len * sec.energy_density(&l, &zeros);
            let acc = sec.twist_acceleration(&l);
            let jac = sec.twist_jacobian(&l);
            for i in 0..N {
                t.gradient[i] += len * self.gj[i] * acc[i];
                for q in 0..N {
                    t.hessian[i * N + q] += len * self.gj[i] * jac[i][q];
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
