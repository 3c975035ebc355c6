//! The constitutive kernel: the mechanics of one section of n concentric tubes (a stretch of
//! backbone on which the set of present and curved tubes is constant). Every model and solver
//! of the core evaluates the physics here and nowhere else.
//!
//! Conventions: B(s) is the Bishop frame of the backbone (no rotation about its z axis). ψ_i(s)
//! is tube i's material-frame angle about z measured from B, z_i = R_z(ψ_i) u*_i its
//! precurvature seen in B (0 where straight or absent). Then, for the tubes present,
//!
//! - backbone curvature ū = Σ EI_i z_i / Σ EI_i (u_z = 0), φ = atan2(ū_y, ū_x);
//! - torsion law ψ_i'' = (EI_i/GJ_i)(ū_x z_iy − ū_y z_ix) (`model.md`: GJ ψ'' = EI (u*_y u_x −
//!   u*_x u_y) in the tube frame), so Σ GJ_i ψ_i'' = 0;
//! - its Jacobian ∂ψ_i''/∂ψ_k = (EI_i/GJ_i)(δ_ik ū·z_i − w_k z_k·z_i), w_k = EI_k/Σ EI;
//! - energy density ½ Σ EI_i |ū − z_i|² + ½ Σ GJ_i ψ_i'² [J/m].
//!
//! The functions are generic over the tube count `N` (fixed-size arrays the compiler unrolls,
//! as the reference C++ code does with templates); `with_tube_count!`
//! turns a run-time count into `N`.

use crate::math::rotation::rot2;
use crate::robot::{Configuration, Layout, Robot, Segment, MAX_TUBES};
use nalgebra::Vector2;

/// Runs `$body` with `$N` bound to the run-time tube count `$n` as a constant (1 ..= 8).
macro_rules! with_tube_count {
    ($n:expr, $N:ident => $body:expr) => {
        match $n {
            1 => {
                const $N: usize = 1;
                $body
            }
            2 => {
                const $N: usize = 2;
                $body
            }
            3 => {
                const $N: usize = 3;
                $body
            }
            4 => {
                const $N: usize = 4;
                $body
            }
            5 => {
                const $N: usize = 5;
                $body
            }
            6 => {
                const $N: usize = 6;
                $body
            }
            7 => {
                const $N: usize = 7;
                $body
            }
            8 => {
                const $N: usize = 8;
                $body
            }
            n => unreachable!("Robot::new caps the tube count at {}, got {n}", $crate::MAX_TUBES),
        }
    };
}
pub(crate) use with_tube_count;

/// Constants of one section, per tube (entries beyond the robot's tube count are 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Tube i occupies the section.
    pub present: [bool; MAX_TUBES],
    /// w_i = EI_i / Σ_present EI (0 for absent tubes).
    pub weight: [f64; MAX_TUBES],
    /// Precurvature in the material frame where present and curved, else 0 [1/m].
    pub precurvature: [Vector2<f64>; MAX_TUBES],
    /// EI_i [N·m²].
    pub ei: [f64; MAX_TUBES],
    /// GJ_i [N·m²].
    pub gj: [f64; MAX_TUBES],
    /// EI_i/GJ_i where present and curved, else 0.
    pub ratio: [f64; MAX_TUBES],
}

/// Rotated precurvatures and the backbone curvature at one point.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Local<const N: usize> {
    /// z_i = R_z(ψ_i) u*_i in the Bishop frame [1/m].
    pub(crate) z: [Vector2<f64>; N],
    /// ū [1/m].
    pub(crate) u: Vector2<f64>,
}

impl Section {
    /// Constants of one segment of a layout.
    pub fn new(robot: &Robot, seg: &Segment) -> Section {
        let t = robot.tubes();
        let total: f64 = (0..t.len()).filter(|&i| seg.present[i]).map(|i| t[i].bending_stiffness).sum();
        let mut s = Section {
            present: [false; MAX_TUBES],
            weight: [0.0; MAX_TUBES],
            precurvature: [Vector2::zeros(); MAX_TUBES],
            ei: [0.0; MAX_TUBES],
            gj: [0.0; MAX_TUBES],
            ratio: [0.0; MAX_TUBES],
        };
        for (i, tube) in t.iter().enumerate() {
            s.present[i] = seg.present[i];
            s.weight[i] = if seg.present[i] { tube.bending_stiffness / total } else { 0.0 };
            s.precurvature[i] = seg.precurvature[i];
            s.ei[i] = tube.bending_stiffness;
            s.gj[i] = tube.torsional_stiffness;
            s.ratio[i] = if seg.curved[i] { tube.bending_stiffness / tube.torsional_stiffness } else { 0.0 };
        }
        s
    }

    /// z_i and ū for tube angles ψ (first `N` entries of `psi`).
    #[inline(always)]
    pub(crate) fn local<const N: usize>(&self, psi: &[f64]) -> Local<N> {
        let mut z = [Vector2::zeros(); N];
        let mut u = Vector2::zeros();
        for i in 0..N {
            let k = self.precurvature[i];
            if k.x != 0.0 || k.y != 0.0 {
                z[i] = rot2(psi[i], k);
                u += self.weight[i] * z[i];
            }
        }
        Local { z, u }
    }

    /// Torsion law ψ_i'' for every tube [rad/m²].
    #[inline(always)]
    pub(crate) fn twist_acceleration<const N: usize>(&self, l: &Local<N>) -> [f64; N] {
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = self.ratio[i] * (l.u.x * l.z[i].y - l.u.y * l.z[i].x);
        }
        out
    }

    /// ∂ψ_i''/∂ψ_k, `[i][k]` [1/m²].
    #[inline(always)]
    pub(crate) fn twist_jacobian<const N: usize>(&self, l: &Local<N>) -> [[f64; N]; N] {
        let mut jac = [[0.0; N]; N];
        for i in 0..N {
            for k in 0..N {
                jac[i][k] = -self.ratio[i] * self.weight[k] * l.z[k].dot(&l.z[i]);
            }
            jac[i][i] += self.ratio[i] * l.u.dot(&l.z[i]);
        }
        jac
    }

    /// Stored elastic energy per unit length for twist rates ψ' [J/m].
    #[inline(always)]
    pub(crate) fn energy_density<const N: usize>(&self, l: &Local<N>, dpsi: &[f64]) -> f64 {
        let mut e = 0.0;
        for i in 0..N {
            if self.present[i] {
                e += 0.5 * self.ei[i] * (l.u - l.z[i]).norm_squared() + 0.5 * self.gj[i] * dpsi[i] * dpsi[i];
            }
        }
        e
    }

    /// ū for `n` tube angles (run-time count) [1/m].
    pub fn curvature(&self, psi: &[f64]) -> Vector2<f64> {
        crate::with_tube_count!(psi.len(), N => self.local::<N>(psi).u)
    }

    /// Energy density for `n` tube angles and twist rates (run-time count) [J/m].
    pub fn energy(&self, psi: &[f64], dpsi: &[f64]) -> f64 {
        crate::with_tube_count!(psi.len(), N => self.energy_density(&self.local::<N>(psi), dpsi))
    }
}

/// The sections of every segment of a layout.
pub fn sections(robot: &Robot, layout: &Layout) -> Vec<Section> {
    layout.segments.iter().map(|s| Section::new(robot, s)).collect()
}

/// Energy stored in the straight transmissions behind the plate [J]: Σ ½ GJ_i ψ_i'(0)² (−β_i).
pub(crate) fn transmission_energy(robot: &Robot, cfg: &Configuration, dpsi0: &[f64]) -> f64 {
    robot.tubes().iter().zip(dpsi0).zip(&cfg.beta).map(|((t, d), b)| 0.5 * t.torsional_stiffness * d * d * (-b)).sum()
}
