//! The sampled backbone of one equilibrium: positions, frames, per-tube twist and curvature.

use crate::tolerance::STRAIGHT_CURVATURE;
use nalgebra::{Matrix3, Vector2, Vector3};

/// Backbone shape and per-tube twist sampled at arc-length nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Arc length of each node \[m\], ascending from 0.
    pub s: Vec<f64>,
    /// Backbone position \[m\] (world frame, origin at the plate).
    pub position: Vec<Vector3<f64>>,
    /// Bishop frame B(s) (columns: x, y, tangent) in the world frame.
    pub frame: Vec<Matrix3<f64>>,
    /// ψ_i at each node \[rad\], `psi[i][k]`; beyond its tip a tube keeps its tip value.
    pub psi: Vec<Vec<f64>>,
    /// The torsional strain q_i = ψ_i' − u*_iz at each node [rad/m] (ψ_i' for tubes without
    /// torsional precurvature; GJ_i q_i is the tube's axial moment); 0 beyond a tube's tip.
    pub dpsi: Vec<Vec<f64>>,
    /// Backbone curvature ū in B at each node [1/m].
    pub curvature: Vec<Vector2<f64>>,
    /// Index of the outermost tube present on the stretch that ends at each node.
    pub outermost: Vec<usize>,
    /// Tip arc length of each tube \[m\].
    pub tube_tips: Vec<f64>,
}

/// One node of a [`Shape`] (what both shape builders record).
#[derive(Debug, Clone, Copy)]
pub struct Node<'a> {
    /// Arc length \[m\].
    pub s: f64,
    /// Position \[m\].
    pub position: Vector3<f64>,
    /// Bishop frame.
    pub frame: Matrix3<f64>,
    /// ψ_i \[rad\].
    pub psi: &'a [f64],
    /// ψ_i' [rad/m].
    pub dpsi: &'a [f64],
    /// ū [1/m].
    pub curvature: Vector2<f64>,
    /// Outermost tube on the stretch ending here.
    pub outermost: usize,
}

/// Where a shooting pass keeps, in each recorded state, what a node needs: the frame R (9,
/// column-major), the position p (3), ψ and ψ' (n each).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Offsets {
    pub(crate) r: usize,
    pub(crate) p: usize,
    pub(crate) psi: usize,
    pub(crate) dpsi: usize,
}

impl Shape {
    /// The shape of a shooting pass (the unloaded and the loaded one alike) from its `count`
    /// states recorded tip → base, `node(k)` = (s, state, segment), in the plate frame:
    /// `to_plate` = R(0)ᵀ and `p0` = p(0) in the integration's frame; `curvature(s, state,
    /// segment)` is ū at a recorded node.
    pub(crate) fn from_recorded<'y>(
        layout: &crate::robot::Layout,
        n: usize,
        (count, node): (usize, impl Fn(usize) -> (f64, &'y [f64], usize)),
        (at, to_plate, p0): (Offsets, Matrix3<f64>, Vector3<f64>),
        curvature: impl Fn(f64, &'y [f64], usize) -> Vector2<f64>,
    ) -> Shape {
        let mut shape = Shape::with_capacity(n, count, layout.tips.clone());
        for k in (0..count).rev() {
            let (s, y, seg) = node(k);
            let p = Vector3::from_column_slice(&y[at.p..at.p + 3]);
            shape.push(Node {
                s,
                position: to_plate * (p - p0),
                frame: to_plate * Matrix3::from_column_slice(&y[at.r..at.r + 9]),
                psi: &y[at.psi..at.psi + n],
                dpsi: &y[at.dpsi..at.dpsi + n],
                curvature: curvature(s, y, seg),
                outermost: layout.outermost(seg),
            });
        }
        shape
    }

    /// An empty shape for `tubes` tubes with room for `nodes` nodes.
    pub fn with_capacity(tubes: usize, nodes: usize, tube_tips: Vec<f64>) -> Shape {
        Shape {
            s: Vec::with_capacity(nodes),
            position: Vec::with_capacity(nodes),
            frame: Vec::with_capacity(nodes),
            psi: vec![Vec::with_capacity(nodes); tubes],
            dpsi: vec![Vec::with_capacity(nodes); tubes],
            curvature: Vec::with_capacity(nodes),
            outermost: Vec::with_capacity(nodes),
            tube_tips,
        }
    }

    /// Appends a node (in ascending s).
    pub fn push(&mut self, node: Node) {
        self.s.push(node.s);
        self.position.push(node.position);
        self.frame.push(node.frame);
        for (i, (p, d)) in node.psi.iter().zip(node.dpsi).enumerate() {
            self.psi[i].push(*p);
            self.dpsi[i].push(*d);
        }
        self.curvature.push(node.curvature);
        self.outermost.push(node.outermost);
    }

    /// Tip position \[m\].
    pub fn tip_position(&self) -> Vector3<f64> {
        self.position.last().copied().unwrap_or_else(Vector3::zeros)
    }

    /// Tip frame (Bishop frame at the distal end).
    pub fn tip_frame(&self) -> Matrix3<f64> {
        self.frame.last().copied().unwrap_or_else(Matrix3::identity)
    }

    /// Arc length of the distal tip \[m\].
    pub fn length(&self) -> f64 {
        self.s.last().copied().unwrap_or(0.0)
    }

    /// Curvature direction φ(s) = atan2(ū_y, ū_x) \[rad\], unwrapped along s; NaN where ū = 0.
    pub fn phi(&self) -> Vec<f64> {
        use std::f64::consts::TAU;
        let mut out = Vec::with_capacity(self.s.len());
        let mut prev: Option<f64> = None;
        for u in &self.curvature {
            if u.norm() < STRAIGHT_CURVATURE {
                out.push(f64::NAN);
                continue;
            }
            let mut a = u.y.atan2(u.x);
            if let Some(p) = prev {
                a += TAU * ((p - a) / TAU).round();
            }
            prev = Some(a);
            out.push(a);
        }
        out
    }

    /// ψ_i at its own tip \[rad\].
    pub fn tube_tip_angle(&self, i: usize) -> f64 {
        self.psi[i].last().copied().unwrap_or(f64::NAN)
    }

    /// Position of the backbone at arc length `s` \[m\], linear between nodes (clamped).
    pub fn position_at(&self, s: f64) -> Vector3<f64> {
        let k = self.s.partition_point(|&x| x < s);
        if k == 0 {
            return self.position.first().copied().unwrap_or_else(Vector3::zeros);
        }
        if k >= self.s.len() {
            return self.tip_position();
        }
        let t = (s - self.s[k - 1]) / (self.s[k] - self.s[k - 1]);
        self.position[k - 1] * (1.0 - t) + self.position[k] * t
    }
}
