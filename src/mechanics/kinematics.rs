//! From tube twist angles to backbone curvature, stored energy and shape.
//!
//! Conventions: B(s) is the Bishop frame of the backbone (no rotation about its z axis), equal to
//! the world frame at s = 0 (R(0) = I, p(0) = 0, tangent +z). ψ_i(s) is tube i's material-frame
//! angle about z measured from B. z_i = R_z(ψ_i) u*_i is tube i's precurvature seen in B; the
//! backbone curvature is ū = Σ EI_i z_i / Σ EI_i over the tubes present (u_z = 0), and
//! φ(s) = atan2(ū_y, ū_x) is the paper's curvature direction.

use super::config::{Configuration, Layout, Segment};
use super::tube::Robot;
use crate::math::rotation::rot2;
use nalgebra::{Matrix3, Vector2, Vector3};

/// Per-segment mechanical constants.
#[derive(Debug, Clone)]
pub struct SectionMech {
    /// Tube present on the segment.
    pub present: Vec<bool>,
    /// EI_i / Σ_present EI (0 for absent tubes).
    pub weight: Vec<f64>,
    /// Precurvature vector in the material frame where curved, else 0 [1/m].
    pub kappa: Vec<Vector2<f64>>,
    /// EI_i [N·m²].
    pub ei: Vec<f64>,
    /// GJ_i [N·m²].
    pub gj: Vec<f64>,
    /// EI_i/GJ_i where tube i is present and curved, else 0.
    pub ratio: Vec<f64>,
}

/// Largest number of tubes a robot may have (fixed-size scratch in the hot loops).
pub const MAX_TUBES: usize = 8;

impl SectionMech {
    /// Constants of one segment.
    pub fn new(robot: &Robot, seg: &Segment) -> SectionMech {
        let t = robot.tubes();
        let total: f64 = (0..t.len()).filter(|&i| seg.present[i]).map(|i| t[i].bending_stiffness).sum();
        SectionMech {
            present: seg.present.clone(),
            weight: (0..t.len())
                .map(|i| if seg.present[i] { t[i].bending_stiffness / total } else { 0.0 })
                .collect(),
            kappa: (0..t.len())
                .map(|i| if seg.curved[i] { t[i].precurvature_vector() } else { Vector2::zeros() })
                .collect(),
            ei: t.iter().map(|x| x.bending_stiffness).collect(),
            gj: t.iter().map(|x| x.torsional_stiffness).collect(),
            ratio: (0..t.len())
                .map(|i| if seg.curved[i] { t[i].bending_stiffness / t[i].torsional_stiffness } else { 0.0 })
                .collect(),
        }
    }

    /// z_i = R_z(ψ_i) u*_i for every tube (0 where straight or absent) into `z`.
    #[inline]
    pub fn rotated(&self, psi: &[f64], z: &mut [Vector2<f64>]) {
        for i in 0..psi.len() {
            z[i] = if self.weight[i] != 0.0 && self.kappa[i] != Vector2::zeros() { rot2(psi[i], self.kappa[i]) } else { Vector2::zeros() };
        }
    }

    /// Backbone curvature ū = Σ w_i z_i in B [1/m].
    #[inline]
    pub fn curvature_of(&self, z: &[Vector2<f64>]) -> Vector2<f64> {
        let mut u = Vector2::zeros();
        for (w, zi) in self.weight.iter().zip(z) {
            u += *w * zi;
        }
        u
    }

    /// Backbone curvature ū in B [1/m] for tube angles ψ.
    pub fn curvature(&self, psi: &[f64]) -> Vector2<f64> {
        let mut z = [Vector2::zeros(); MAX_TUBES];
        self.rotated(psi, &mut z);
        self.curvature_of(&z[..psi.len()])
    }

    /// Torsion law ψ_i'' = (EI_i/GJ_i) (ū_x z_iy − ū_y z_ix) (`model.md`: GJ ψ'' = EI (u*_y u_x − u*_x u_y)
    /// in the tube frame); zero for absent or straight tubes. Σ GJ_i ψ_i'' = 0 by construction.
    #[inline]
    pub fn twist_acceleration(&self, z: &[Vector2<f64>], u: &Vector2<f64>, out: &mut [f64]) {
        for i in 0..z.len() {
            out[i] = self.ratio[i] * (u.x * z[i].y - u.y * z[i].x);
        }
    }

    /// ∂ψ_i''/∂ψ_k (row-major n×n into `out`), for the variational equations.
    #[inline]
    pub fn twist_jacobian(&self, z: &[Vector2<f64>], u: &Vector2<f64>, out: &mut [f64]) {
        let n = z.len();
        for i in 0..n {
            let c = self.ratio[i];
            for k in 0..n {
                out[i * n + k] = -c * self.weight[k] * z[k].dot(&z[i]);
            }
            out[i * n + i] += c * u.dot(&z[i]);
        }
    }

    /// Stored elastic energy per unit length [J/m]:
    /// ½ Σ EI_i |ū − z_i|² + ½ Σ GJ_i ψ_i'² over the present tubes.
    #[inline]
    pub fn energy_of(&self, z: &[Vector2<f64>], dpsi: &[f64], u: &Vector2<f64>) -> f64 {
        let mut e = 0.0;
        for i in 0..z.len() {
            if self.present[i] {
                e += 0.5 * self.ei[i] * (u - z[i]).norm_squared() + 0.5 * self.gj[i] * dpsi[i] * dpsi[i];
            }
        }
        e
    }

    /// [`Self::energy_of`] from tube angles.
    pub fn energy_density(&self, psi: &[f64], dpsi: &[f64], u: &Vector2<f64>) -> f64 {
        let mut z = [Vector2::zeros(); MAX_TUBES];
        self.rotated(psi, &mut z);
        self.energy_of(&z[..psi.len()], dpsi, u)
    }
}

/// Mechanics constants of every segment of a layout.
pub fn section_mechanics(robot: &Robot, layout: &Layout) -> Vec<SectionMech> {
    layout.segments.iter().map(|s| SectionMech::new(robot, s)).collect()
}

/// Energy stored in the straight transmissions behind the plate [J]:
/// Σ ½ GJ_i ψ_i'(0)² (−β_i).
pub fn transmission_energy(robot: &Robot, cfg: &Configuration, dpsi0: &[f64]) -> f64 {
    robot
        .tubes()
        .iter()
        .zip(dpsi0)
        .zip(&cfg.beta)
        .map(|((t, d), b)| 0.5 * t.torsional_stiffness * d * d * (-b))
        .sum()
}

/// Backbone shape and per-tube twist sampled at arc-length nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Arc length of each node [m], ascending from 0.
    pub s: Vec<f64>,
    /// Backbone position [m] (world frame, origin at the plate).
    pub position: Vec<Vector3<f64>>,
    /// Bishop frame B(s) (columns: x, y, tangent) in the world frame.
    pub frame: Vec<Matrix3<f64>>,
    /// ψ_i at each node [rad], `psi[i][k]`; beyond its tip a tube keeps its tip value.
    pub psi: Vec<Vec<f64>>,
    /// ψ_i' at each node [rad/m]; 0 beyond a tube's tip.
    pub dpsi: Vec<Vec<f64>>,
    /// Backbone curvature ū in B at each node [1/m].
    pub curvature: Vec<Vector2<f64>>,
    /// Index of the outermost tube present on the stretch that ends at each node.
    pub outermost: Vec<usize>,
    /// Tip arc length of each tube [m].
    pub tube_tips: Vec<f64>,
}

impl Shape {
    /// Tip position [m].
    pub fn tip_position(&self) -> Vector3<f64> {
        *self.position.last().unwrap()
    }

    /// Tip frame (Bishop frame at the distal end).
    pub fn tip_frame(&self) -> Matrix3<f64> {
        *self.frame.last().unwrap()
    }

    /// Curvature direction φ(s) = atan2(ū_y, ū_x) [rad], unwrapped along s; NaN where ū = 0.
    pub fn phi(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.s.len());
        let mut prev: Option<f64> = None;
        for u in &self.curvature {
            if u.norm() < 1e-12 {
                out.push(f64::NAN);
                continue;
            }
            let mut a = u.y.atan2(u.x);
            if let Some(p) = prev {
                a += (2.0 * std::f64::consts::PI) * ((p - a) / (2.0 * std::f64::consts::PI)).round();
            }
            prev = Some(a);
            out.push(a);
        }
        out
    }

    /// ψ_i at its own tip [rad].
    pub fn tube_tip_angle(&self, i: usize) -> f64 {
        *self.psi[i].last().unwrap()
    }

    /// Position of the backbone at arc length `s` [m], linear between nodes (clamped).
    pub fn position_at(&self, s: f64) -> Vector3<f64> {
        let k = self.s.partition_point(|&x| x < s);
        if k == 0 {
            return self.position[0];
        }
        if k >= self.s.len() {
            return *self.position.last().unwrap();
        }
        let t = (s - self.s[k - 1]) / (self.s[k] - self.s[k - 1]);
        self.position[k - 1] * (1.0 - t) + self.position[k] * t
    }
}

/// R û for û = hat(u_x, u_y, 0) (u_z = 0 in the Bishop frame), without forming û.
#[inline]
fn r_hat(r: &Matrix3<f64>, u: &Vector2<f64>) -> Matrix3<f64> {
    let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
    Matrix3::from_columns(&[c2 * -u.y, c2 * u.x, c0 * u.y - c1 * u.x])
}

/// Number of equal RK steps on [s0, s1] so that no step exceeds `max_step`.
pub fn steps_for(s0: f64, s1: f64, max_step: f64) -> usize {
    (((s1 - s0) / max_step).ceil() as usize).max(1)
}

/// Integrates the shape forward from s = 0 for a known twist field (RK4 on R, p and the stored
/// energy, with exact evaluations of ψ at every stage). `twist(seg, s, psi, dpsi)` writes ψ_i(s)
/// and ψ_i'(s) for every tube on segment `seg`. Returns the shape and the total energy [J],
/// including the transmissions behind the plate.
pub fn integrate_shape(
    robot: &Robot,
    cfg: &Configuration,
    layout: &Layout,
    max_step: f64,
    twist: &dyn Fn(usize, f64, &mut [f64], &mut [f64]),
) -> (Shape, f64) {
    let n = robot.len();
    let mech = section_mechanics(robot, layout);
    let mut psi = vec![0.0; n];
    let mut dpsi = vec![0.0; n];
    let nodes = 1 + layout.segments.iter().map(|g| steps_for(g.s0, g.s1, max_step)).sum::<usize>();
    let mut shape = Shape {
        s: Vec::with_capacity(nodes),
        position: Vec::with_capacity(nodes),
        frame: Vec::with_capacity(nodes),
        psi: vec![Vec::with_capacity(nodes); n],
        dpsi: vec![Vec::with_capacity(nodes); n],
        curvature: Vec::with_capacity(nodes),
        outermost: Vec::with_capacity(nodes),
        tube_tips: layout.tips.clone(),
    };
    shape.s.push(0.0);
    shape.position.push(Vector3::zeros());
    shape.frame.push(Matrix3::identity());
    shape.outermost.push(layout.outermost(0));
    let record = |shape: &mut Shape, psi: &[f64], dpsi: &[f64], u: Vector2<f64>| {
        for i in 0..n {
            shape.psi[i].push(psi[i]);
            shape.dpsi[i].push(dpsi[i]);
        }
        shape.curvature.push(u);
    };
    twist(0, 0.0, &mut psi, &mut dpsi);
    let dpsi0 = dpsi.clone();
    record(&mut shape, &psi, &dpsi, mech[0].curvature(&psi));
    let mut r = Matrix3::identity();
    let mut p = Vector3::zeros();
    let mut energy = 0.0;
    let ez = Vector3::z();
    for (k, seg) in layout.segments.iter().enumerate() {
        let m = &mech[k];
        let steps = steps_for(seg.s0, seg.s1, max_step);
        let h = (seg.s1 - seg.s0) / steps as f64;
        let eval = |s: f64, psi: &mut [f64], dpsi: &mut [f64]| -> (Vector2<f64>, f64) {
            twist(k, s, psi, dpsi);
            let mut zbuf = [Vector2::zeros(); MAX_TUBES];
            let z = &mut zbuf[..n];
            m.rotated(psi, z);
            let u = m.curvature_of(z);
            (u, m.energy_of(z, dpsi, &u))
        };
        // The end of one step is the start of the next (same segment): evaluate it once.
        let mut start = eval(seg.s0, &mut psi, &mut dpsi);
        for j in 0..steps {
            let s = seg.s0 + j as f64 * h;
            let (u1, e1) = start;
            let (u2, e2) = eval(s + 0.5 * h, &mut psi, &mut dpsi);
            let (u4, e4) = eval(if j + 1 == steps { seg.s1 } else { s + h }, &mut psi, &mut dpsi);
            start = (u4, e4);
            let uend = u4;
            // RK4 for R' = R û, p' = R e_z (û at the midpoint is shared by stages 2 and 3).
            let k1r = r_hat(&r, &u1);
            let k1p = r * ez;
            let r2 = r + k1r * (0.5 * h);
            let k2r = r_hat(&r2, &u2);
            let k2p = r2 * ez;
            let r3 = r + k2r * (0.5 * h);
            let k3r = r_hat(&r3, &u2);
            let k3p = r3 * ez;
            let r4 = r + k3r * h;
            let k4r = r_hat(&r4, &u4);
            let k4p = r4 * ez;
            r += (k1r + 2.0 * k2r + 2.0 * k3r + k4r) * (h / 6.0);
            p += (k1p + 2.0 * k2p + 2.0 * k3p + k4p) * (h / 6.0);
            energy += (e1 + 4.0 * e2 + e4) * (h / 6.0);
            shape.s.push(if j + 1 == steps { seg.s1 } else { s + h });
            shape.position.push(p);
            shape.frame.push(r);
            shape.outermost.push(layout.outermost(k));
            // psi/dpsi hold the values at the end of this step (last eval).
            record(&mut shape, &psi, &dpsi, uend);
        }
    }
    (shape, energy + transmission_energy(robot, cfg, &dpsi0))
}
