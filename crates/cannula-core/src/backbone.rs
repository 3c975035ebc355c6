//! The backbone for a known twist field: R' = R û, p' = R e_z from R(0) = I, p(0) = 0 (tangent
//! +z), integrated forward with RK4 together with the stored energy. Used by every model whose
//! twist is known in closed form (bending-only, transmission torsion, the two-tube closed form).

use crate::math::runge_kutta::{steps_for, Rk4, System};
use crate::robot::{Configuration, Layout, Robot};
use crate::section::{sections, transmission_energy, Section};
use crate::shape::{Node, Shape};
use nalgebra::{Matrix3, Vector2, Vector3};

/// Offsets of the frame R (9 entries, column-major) and position p (3) in a rod state.
pub(crate) const R: usize = 0;
pub(crate) const P: usize = 9;

/// R' = R û (û = hat(u_x, u_y, 0)) and p' = R e_z for a state holding R at `r` and p at `p`.
#[inline(always)]
pub(crate) fn frame_rates(y: &[f64], dy: &mut [f64], r: usize, p: usize, u: &Vector2<f64>) {
    let at = |row: usize, col: usize| y[r + col * 3 + row];
    for row in 0..3 {
        // û columns: (0, 0, −u_y), (0, 0, u_x), (u_y, −u_x, 0).
        dy[r + row] = -u.y * at(row, 2);
        dy[r + 3 + row] = u.x * at(row, 2);
        dy[r + 6 + row] = u.y * at(row, 0) - u.x * at(row, 1);
        dy[p + row] = at(row, 2);
    }
}

/// Tube angles ψ_i(s) and torsional strains q_i(s) = ψ_i' − u*_iz on segment `seg` at arc
/// length `s`, written into the two slices.
pub type TwistField<'a> = dyn Fn(usize, f64, &mut [f64], &mut [f64]) + 'a;

/// Integrates the shape forward from s = 0 for a known twist field, sampled at no more than
/// `max_step` \[m\]. Returns the shape and the total energy \[J\], transmissions included.
pub fn integrate_shape(
    robot: &Robot,
    cfg: &Configuration,
    layout: &Layout,
    max_step: f64,
    twist: &TwistField,
) -> (Shape, f64) {
    crate::with_tube_count!(robot.len(), N => integrate::<N>(robot, cfg, layout, max_step, twist))
}

/// State: R (9), p (3), energy (1).
const DIM: usize = 13;

struct Forward<'a, const N: usize> {
    section: &'a Section,
    segment: usize,
    twist: &'a TwistField<'a>,
    psi: [f64; N],
    dpsi: [f64; N],
    /// Arc length of the last evaluation, its curvature and energy density.
    cached: (f64, Vector2<f64>, f64),
    shape: &'a mut Shape,
    outermost: usize,
}

impl<const N: usize> Forward<'_, N> {
    /// ū and the energy density at `s`, evaluated once per distinct arc length.
    fn at(&mut self, s: f64) -> (Vector2<f64>, f64) {
        if s != self.cached.0 {
            (self.twist)(self.segment, s, &mut self.psi, &mut self.dpsi);
            let l = self.section.local::<N>(s, &self.psi);
            self.cached = (s, l.u, self.section.energy_density(&l, &self.dpsi));
        }
        (self.cached.1, self.cached.2)
    }
}

impl<const N: usize> System<DIM> for Forward<'_, N> {
    fn rhs(&mut self, s: f64, y: &[f64; DIM], dy: &mut [f64; DIM]) {
        let (u, e) = self.at(s);
        frame_rates(y, dy, R, P, &u);
        dy[12] = e;
    }

    /// Records the node; ψ, ψ' and ū hold the values of the last evaluation, at the step's end.
    fn node(&mut self, _: usize, s: f64, y: &[f64; DIM]) {
        self.shape.push(Node {
            s,
            position: Vector3::from_column_slice(&y[P..P + 3]),
            frame: Matrix3::from_column_slice(&y[R..R + 9]),
            psi: &self.psi,
            dpsi: &self.dpsi,
            curvature: self.cached.1,
            outermost: self.outermost,
        });
    }
}

fn integrate<const N: usize>(
    robot: &Robot,
    cfg: &Configuration,
    layout: &Layout,
    max_step: f64,
    twist: &TwistField,
) -> (Shape, f64) {
    let secs = sections(robot, &cfg.beta, layout);
    let nodes = 1 + layout.segments.iter().map(|g| steps_for(g.s0, g.s1, max_step)).sum::<usize>();
    let mut shape = Shape::with_capacity(N, nodes, layout.tips.clone());
    let (mut psi, mut dpsi) = ([0.0; N], [0.0; N]);
    twist(0, 0.0, &mut psi, &mut dpsi);
    let dpsi0 = dpsi;
    shape.push(Node {
        s: 0.0,
        position: Vector3::zeros(),
        frame: Matrix3::identity(),
        psi: &psi,
        dpsi: &dpsi,
        curvature: secs[0].curvature(0.0, &psi),
        outermost: layout.outermost(0),
    });
    let mut y = [0.0; DIM];
    (y[R], y[R + 4], y[R + 8]) = (1.0, 1.0, 1.0);
    let mut rk = Rk4::<DIM>::default();
    for (k, seg) in layout.segments.iter().enumerate() {
        let mut f = Forward::<N> {
            section: &secs[k],
            segment: k,
            twist,
            psi,
            dpsi,
            cached: (f64::NAN, Vector2::zeros(), 0.0),
            shape: &mut shape,
            outermost: layout.outermost(k),
        };
        rk.integrate(&mut y, DIM, (seg.s0, seg.s1), steps_for(seg.s0, seg.s1, max_step), &mut f);
        (psi, dpsi) = (f.psi, f.dpsi);
    }
    (shape, y[12] + transmission_energy(robot, cfg, &dpsi0))
}
