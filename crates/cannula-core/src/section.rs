//! The constitutive kernel: the mechanics of one section of n concentric tubes (a stretch of
//! backbone on which the set of present and curved tubes is constant). Every model and solver
//! of the core evaluates the physics here and nowhere else.
//!
//! Conventions: B(s) is the Bishop frame of the backbone (no rotation about its z axis). ψ_i(s)
//! is tube i's material-frame angle about z measured from B, z_i = R_z(ψ_i) u*_i its bending
//! precurvature seen in B (0 where straight or absent), u*_iz its torsional precurvature, and
//! q_i = ψ_i' − u*_iz its torsional strain (GJ_i q_i is the tube's axial moment). Then, for the
//! tubes present,
//!
//! - backbone curvature ū = Σ EI_i z_i / Σ EI_i (u_z = 0), φ = atan2(ū_y, ū_x);
//! - torsion law q_i' = (EI_i/GJ_i)(ū_x z_iy − ū_y z_ix) (`model.md`: GJ (u_z − u*_z)' =
//!   EI (u*_y u_x − u*_x u_y) in the tube frame), so Σ GJ_i q_i' = 0; ψ_i' = q_i + u*_iz;
//! - its Jacobian ∂q_i'/∂ψ_k = (EI_i/GJ_i)(δ_ik ū·z_i − w_k z_k·z_i), w_k = EI_k/Σ EI;
//! - energy density ½ Σ EI_i |ū − z_i|² + ½ Σ GJ_i q_i² [J/m].
//!
//! u*_i is a constant of the section for arcs; where it varies along the section (a table, a
//! smoothed end: [`Section::varying`]) it is evaluated at every arc length asked, u*_i(s − β_i).
//!
//! The functions are generic over the tube count `N` (fixed-size arrays the compiler unrolls,
//! as the reference C++ code does with templates); `with_tube_count!`
//! turns a run-time count into `N`.

use crate::math::rotation::{rotate, Angles, Exact};
use crate::robot::{Configuration, Layout, Profile, Robot, Segment, MAX_TUBES};
use nalgebra::{Vector2, Vector3};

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
    /// Bending precurvature in the material frame where present and curved, else 0 [1/m] (at
    /// the section's midpoint where it varies).
    pub precurvature: [Vector2<f64>; MAX_TUBES],
    /// Torsional precurvature u*_z where present, else 0 [1/m] (at the midpoint where it varies).
    pub twist: [f64; MAX_TUBES],
    /// The tubes whose precurvature varies along the section, with their actuator position
    /// β_i \[m\] (u*_i is evaluated at σ = s − β_i).
    pub varying: [Option<(Profile, f64)>; MAX_TUBES],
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
    /// u*_iz [1/m].
    pub(crate) twist: [f64; N],
}

/// How a section's z_i and u*_iz change when tube i's precurvature slides distally along the
/// backbone: d/dβ_i of (z_i, u*_iz) = −(R_z(ψ_i) du*_i/dσ, du*_iz/dσ) (0 where it is uniform).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Shift<const N: usize> {
    pub(crate) dz: [Vector2<f64>; N],
    pub(crate) dtwist: [f64; N],
    /// Some tube's precurvature varies here.
    pub(crate) any: bool,
}

impl<const N: usize> Shift<N> {
    /// No tube's precurvature varies.
    pub(crate) fn none() -> Shift<N> {
        Shift { dz: [Vector2::zeros(); N], dtwist: [0.0; N], any: false }
    }
}

impl Section {
    /// Constants of one segment of a layout whose actuators are at `beta` \[m\].
    pub fn new(robot: &Robot, beta: &[f64], seg: &Segment) -> Section {
        let t = robot.tubes();
        let total: f64 = (0..t.len()).filter(|&i| seg.present[i]).map(|i| seg.stiffness[i].0).sum();
        let mut s = Section {
            present: [false; MAX_TUBES],
            weight: [0.0; MAX_TUBES],
            precurvature: [Vector2::zeros(); MAX_TUBES],
            twist: [0.0; MAX_TUBES],
            varying: Default::default(),
            ei: [0.0; MAX_TUBES],
            gj: [0.0; MAX_TUBES],
            ratio: [0.0; MAX_TUBES],
        };
        for (i, tube) in t.iter().enumerate() {
            s.present[i] = seg.present[i];
            let (ei, gj) = seg.stiffness[i];
            s.weight[i] = if seg.present[i] { ei / total } else { 0.0 };
            s.precurvature[i] = seg.precurvature[i];
            s.twist[i] = seg.twist[i];
            s.varying[i] = seg.varying[i].then(|| (tube.profile(), beta[i]));
            s.ei[i] = ei;
            s.gj[i] = gj;
            s.ratio[i] = if seg.curved[i] { ei / gj } else { 0.0 };
        }
        s
    }

    /// z_i, ū and u*_iz at arc length `s` \[m\] for tube angles ψ (first `N` entries of `psi`).
    #[inline(always)]
    pub(crate) fn local<const N: usize>(&self, s: f64, psi: &[f64]) -> Local<N> {
        self.local_in(s, psi, false, &mut Exact).0
    }

    /// [`Section::local`] with the sines and cosines of ψ from `angles`, and with `slide` the
    /// [`Shift`] of each varying tube's precurvature, from one evaluation of each profile.
    #[inline(always)]
    pub(crate) fn local_in<const N: usize>(
        &self,
        s: f64,
        psi: &[f64],
        slide: bool,
        angles: &mut impl Angles,
    ) -> (Local<N>, Shift<N>) {
        let (k, rates) = self.precurvature_at::<N>(s);
        let mut shift = Shift::none();
        for i in 0..N {
            if slide && self.varying[i].is_some() {
                shift.dz[i] = -rotate(angles.sin_cos(i, psi[i]), rates[i].xy());
                shift.dtwist[i] = -rates[i].z;
                shift.any = true;
            }
        }
        (self.local_from(&k, psi, angles), shift)
    }

    /// Each tube's (u*_x, u*_y) and u*_z at arc length `s` \[m\]: the section's constants, or
    /// the profile where it varies; and du*/dσ there (0 where uniform).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    pub(crate) fn precurvature_at<const N: usize>(&self, s: f64) -> (([Vector2<f64>; N], [f64; N]), [Vector3<f64>; N]) {
        let (mut k, mut twist, mut rates) = ([Vector2::zeros(); N], [0.0; N], [Vector3::zeros(); N]);
        for i in 0..N {
            (k[i], twist[i]) = match &self.varying[i] {
                None => (self.precurvature[i], self.twist[i]),
                Some((p, beta)) => {
                    let (v, r) = p.on_curve(s - beta);
                    rates[i] = r;
                    (v.xy(), v.z)
                }
            };
        }
        ((k, twist), rates)
    }

    /// z_i, ū and u*_iz for given precurvatures ([`Section::precurvature_at`]) and tube angles ψ.
    #[inline(always)]
    pub(crate) fn local_with<const N: usize>(&self, k: &([Vector2<f64>; N], [f64; N]), psi: &[f64]) -> Local<N> {
        self.local_from(k, psi, &mut Exact)
    }

    /// [`Section::local_with`] with the sines and cosines of ψ from `angles`.
    #[inline(always)]
    fn local_from<const N: usize>(
        &self,
        (k, twist): &([Vector2<f64>; N], [f64; N]),
        psi: &[f64],
        angles: &mut impl Angles,
    ) -> Local<N> {
        let mut z = [Vector2::zeros(); N];
        let mut u = Vector2::zeros();
        for i in 0..N {
            if k[i].x != 0.0 || k[i].y != 0.0 {
                z[i] = rotate(angles.sin_cos(i, psi[i]), k[i]);
                u += self.weight[i] * z[i];
            }
        }
        Local { z, u, twist: *twist }
    }

    /// Torsion law q_i' for every tube [rad/m²].
    #[inline(always)]
    pub(crate) fn twist_acceleration<const N: usize>(&self, l: &Local<N>) -> [f64; N] {
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = self.ratio[i] * (l.u.x * l.z[i].y - l.u.y * l.z[i].x);
        }
        out
    }

    /// ∂q_i'/∂ψ_k, `[i][k]` [1/m²].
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

    /// Stored elastic energy per unit length for torsional strains q [J/m].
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

    /// ū at arc length `s` \[m\] for `n` tube angles (run-time count) [1/m].
    pub fn curvature(&self, s: f64, psi: &[f64]) -> Vector2<f64> {
        crate::with_tube_count!(psi.len(), N => self.local::<N>(s, psi).u)
    }

    /// Energy density at arc length `s` for `n` tube angles and torsional strains (run-time
    /// count) [J/m].
    pub fn energy(&self, s: f64, psi: &[f64], strain: &[f64]) -> f64 {
        crate::with_tube_count!(psi.len(), N => self.energy_density(&self.local::<N>(s, psi), strain))
    }

    /// Some tube's precurvature varies along this section.
    pub fn is_varying(&self) -> bool {
        self.varying.iter().any(Option::is_some)
    }
}

/// At a boundary where a tube's GJ steps (a stiffness step), its torque GJ q is continuous, not
/// its strain q: integrating from `above` into `below`, q_i is multiplied by GJ_above/GJ_below.
/// The ratios per tube (1 where GJ does not change), or None where no tube's GJ changes.
pub(crate) fn torque_ratios<const N: usize>(above: &Section, below: &Section) -> Option<[f64; N]> {
    let mut r = [1.0; N];
    let mut any = false;
    for i in 0..N {
        if above.present[i] && below.present[i] && above.gj[i] != below.gj[i] {
            r[i] = above.gj[i] / below.gj[i];
            any = true;
        }
    }
    any.then_some(r)
}

/// The sections of every segment of a layout for actuators at `beta` \[m\].
pub fn sections(robot: &Robot, beta: &[f64], layout: &Layout) -> Vec<Section> {
    layout.segments.iter().map(|s| Section::new(robot, beta, s)).collect()
}

/// Energy stored in the straight transmissions behind the plate [J]: Σ ½ GJ_i ψ_i'(0)² (−β_i)
/// for uniform tubes ([`crate::Tube::transmission_energy`]).
pub(crate) fn transmission_energy(robot: &Robot, cfg: &Configuration, dpsi0: &[f64]) -> f64 {
    robot.tubes().iter().zip(dpsi0).zip(&cfg.beta).map(|((t, d), b)| t.transmission_energy(*b, *d)).sum()
}
