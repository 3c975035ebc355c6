//! The sixth-order Magnus integrator for linear equations Y' = A(t) Y (or Y' = Y A(t)) whose
//! coefficient is known in closed form, on the three Gauss–Legendre nodes of each step
//! (Blanes, Casas & Ros, BIT 40, 2000; Blanes, Casas, Oteo & Ros, Phys. Rep. 470, 2009,
//! eq. 253), with the exponentials of the two algebras the closed form needs: se(3) (a frame
//! moving with body curvature ω and velocity v) and traceless 2 × 2 matrices (a Jacobi field).
//! The step stays in the group (a rotation stays a rotation), and three evaluations of A
//! replace the seven stages of an RK6 step at the same order.

use nalgebra::{Matrix3, SVector, Vector3};

/// Gauss–Legendre nodes on [0, 1]: 1/2 − √15/10, 1/2, 1/2 + √15/10.
pub const GAUSS_NODES: [f64; 3] = [0.112_701_665_379_258_3, 0.5, 0.887_298_334_620_741_7];

/// Weights of [`GAUSS_NODES`] (5/18, 8/18, 5/18): ∫₀¹ f ≈ Σ wᵢ f(cᵢ), exact to degree 5.
pub const GAUSS_WEIGHTS: [f64; 3] = [5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0];

/// The Magnus exponent Ω of one step of length `h` (either sign) from A at the step's Gauss
/// nodes (in the direction of integration): Y(t + h) = exp(Ω) Y(t) with `bracket` the
/// commutator [X, Y] = XY − YX, and Y(t + h) = Y(t) exp(Ω) with the reversed one (YX − XY).
pub fn magnus6<const K: usize>(
    a: [SVector<f64, K>; 3],
    h: f64,
    bracket: impl Fn(&SVector<f64, K>, &SVector<f64, K>) -> SVector<f64, K>,
) -> SVector<f64, K> {
    let a1 = a[1] * h;
    let a2 = (a[2] - a[0]) * (15f64.sqrt() * h / 3.0);
    let a3 = (a[2] - a[1] * 2.0 + a[0]) * (10.0 * h / 3.0);
    let c1 = bracket(&a1, &a2);
    let c2 = bracket(&a1, &(a3 * 2.0 + c1)) * (-1.0 / 60.0);
    a1 + a3 / 12.0 + bracket(&(a1 * -20.0 - a3 + c1), &(a2 + c2)) / 240.0
}

/// se(3) as (ω, v) stacked: the commutator of [[ω̂, v], [0, 0]] matrices, (ω₁ × ω₂, ω₁ × v₂ − ω₂ × v₁).
pub fn se3_bracket(x: &SVector<f64, 6>, y: &SVector<f64, 6>) -> SVector<f64, 6> {
    let (w1, v1) = (x.fixed_rows::<3>(0), x.fixed_rows::<3>(3));
    let (w2, v2) = (y.fixed_rows::<3>(0), y.fixed_rows::<3>(3));
    let w = w1.cross(&w2);
    let v = w1.cross(&v2) - w2.cross(&v1);
    SVector::<f64, 6>::new(w.x, w.y, w.z, v.x, v.y, v.z)
}

/// exp of the twist (ω, v) (Rodrigues): the rotation exp(ω̂) and the translation
/// ∫₀¹ exp(τ ω̂) v dτ (a body moving with constant curvature ω and velocity v for unit time).
pub fn se3_exp(w: Vector3<f64>, v: Vector3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let th2 = w.norm_squared();
    let k = w.cross_matrix();
    let k2 = k * k;
    // exp(ω̂) = I + a ω̂ + b ω̂², ∫ = I + b ω̂ + c ω̂² (θ = |ω|).
    let (a, b, c) = if th2 < 1e-12 {
        (1.0 - th2 / 6.0, 0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0)
    } else {
        let th = th2.sqrt();
        let (s, co) = libm::sincos(th);
        (s / th, (1.0 - co) / th2, (th - s) / (th2 * th))
    };
    (Matrix3::identity() + k * a + k2 * b, v + (k * v) * b + (k2 * v) * c)
}

/// Traceless 2 × 2 matrices [[p, q], [r, −p]] as (p, q, r): their commutator.
pub fn sl2_bracket(x: &SVector<f64, 3>, y: &SVector<f64, 3>) -> SVector<f64, 3> {
    SVector::<f64, 3>::new(
        x[1] * y[2] - y[1] * x[2],
        2.0 * (x[0] * y[1] - x[1] * y[0]),
        2.0 * (x[2] * y[0] - x[0] * y[2]),
    )
}

/// exp of the traceless [[p, q], [r, −p]]: cosh(√s) I + sinh(√s)/√s Ω with s = p² + qr
/// (Ω² = s I; cos and sin of √−s for s < 0), row-major.
pub fn sl2_exp(o: &SVector<f64, 3>) -> [[f64; 2]; 2] {
    let s = o[0] * o[0] + o[1] * o[2];
    let (c, sh) = if s.abs() < 1.0 {
        // Σ sᵏ/(2k)! and Σ sᵏ/(2k + 1)! to k = 9 (the rest below 1/20! ≈ 4e-19), by Horner:
        // the k-th factor is 1/((2k − 1) 2k), resp. 1/(2k (2k + 1)).
        const EVEN: [f64; 9] = [
            1.0 / 2.0,
            1.0 / 12.0,
            1.0 / 30.0,
            1.0 / 56.0,
            1.0 / 90.0,
            1.0 / 132.0,
            1.0 / 182.0,
            1.0 / 240.0,
            1.0 / 306.0,
        ];
        const ODD: [f64; 9] = [
            1.0 / 6.0,
            1.0 / 20.0,
            1.0 / 42.0,
            1.0 / 72.0,
            1.0 / 110.0,
            1.0 / 156.0,
            1.0 / 210.0,
            1.0 / 272.0,
            1.0 / 342.0,
        ];
        EVEN.iter().zip(&ODD).rev().fold((1.0, 1.0), |(c, sh), (e, o)| (1.0 + s * e * c, 1.0 + s * o * sh))
    } else if s > 0.0 {
        let r = s.sqrt();
        (r.cosh(), r.sinh() / r)
    } else {
        let r = (-s).sqrt();
        let (sn, cs) = libm::sincos(r);
        (cs, sn / r)
    };
    [[c + sh * o[0], sh * o[1]], [sh * o[2], c - sh * o[0]]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;

    /// Y' = A(t) Y with A(t) = [[0, 1], [a(t), 0]], a(t) = 3 cos 2t − 1 (the Jacobi-field form;
    /// A at two times does not commute) against RK6 on 4096 steps, and the order: halving the
    /// step divides the error by about 2⁶.
    #[test]
    fn magnus6_is_sixth_order_on_a_non_commuting_problem() {
        let a = |t: f64| 3.0 * (2.0 * t).cos() - 1.0;
        let run = |n: usize| {
            let h = 2.0 / n as f64;
            let mut y = Matrix2::identity();
            for j in 0..n {
                let t = j as f64 * h;
                let nodes = GAUSS_NODES.map(|c| SVector::<f64, 3>::new(0.0, 1.0, a(t + c * h)));
                let e = sl2_exp(&magnus6(nodes, h, sl2_bracket));
                y = Matrix2::new(e[0][0], e[0][1], e[1][0], e[1][1]) * y;
            }
            y
        };
        // Reference: RK6 (the crate's) on the 4-entry system, very fine.
        use crate::math::runge_kutta::{Rk6, System};
        struct Sys<F>(F);
        impl<F: Fn(f64) -> f64> System<4> for Sys<F> {
            fn rhs(&mut self, t: f64, y: &[f64; 4], dy: &mut [f64; 4]) {
                // Columns (y00, y10), (y01, y11): y' = [[0, 1], [a, 0]] y.
                let at = (self.0)(t);
                (dy[0], dy[1], dy[2], dy[3]) = (y[1], at * y[0], y[3], at * y[2]);
            }
        }
        let mut y = [1.0, 0.0, 0.0, 1.0];
        Rk6::<4>::default().integrate(&mut y, 4, (0.0, 2.0), 4096, &mut Sys(a));
        let want = Matrix2::new(y[0], y[2], y[1], y[3]);
        let err = |n: usize| (run(n) - want).abs().max();
        let (e16, e32, e64) = (err(16), err(32), err(64));
        assert!(e64 < 1e-10, "{e16:e} {e32:e} {e64:e}");
        let (r1, r2) = (e16 / e32, e32 / e64);
        assert!(r1 > 40.0 && r2 > 40.0 && r2 < 100.0, "error ratios {r1} {r2} (2^6 = 64)");
        // det = 1 (the step stays in SL(2)).
        assert!((run(8).determinant() - 1.0).abs() < 1e-14);
    }

    /// sl2_exp against the exponential series of the matrix, on both sides of the switch
    /// between its series and cosh/sinh or cos/sin (s = p² + qr from −9 to 9).
    #[test]
    fn sl2_exp_matches_the_matrix_series() {
        for &(p, q, r) in
            &[(0.0, 1.0, 9.0), (0.3, 1.0, 0.5), (0.2, 0.1, -0.5), (0.0, 1.0, -9.0), (1.0, 0.0, 0.0), (0.0, 0.0, 0.0)]
        {
            let o = Matrix2::new(p, q, r, -p);
            let (mut term, mut sum) = (Matrix2::identity(), Matrix2::identity());
            for k in 1..60 {
                term = term * o / k as f64;
                sum += term;
            }
            let e = sl2_exp(&SVector::<f64, 3>::new(p, q, r));
            let got = Matrix2::new(e[0][0], e[0][1], e[1][0], e[1][1]);
            assert!((got - sum).abs().max() < 1e-13 * sum.abs().max(), "{p} {q} {r}: {got} {sum}");
        }
    }

    /// A frame with curvature and torsion varying along s: Magnus on se(3) with the reversed
    /// bracket (g' = g ξ) against RK6 on R' = R ω̂, p' = R e_z, sixth order.
    #[test]
    fn magnus6_on_se3_matches_rk6_on_the_frame() {
        let w = |t: f64| Vector3::new(3.0 * (2.0 * t).cos(), 1.0 + t, 4.0 * t.sin());
        let run = |n: usize| {
            let h = 1.5 / n as f64;
            let (mut r, mut p) = (Matrix3::identity(), Vector3::zeros());
            for j in 0..n {
                let t = j as f64 * h;
                let nodes = GAUSS_NODES.map(|c| {
                    let u = w(t + c * h);
                    SVector::<f64, 6>::new(u.x, u.y, u.z, 0.0, 0.0, 1.0)
                });
                let o = magnus6(nodes, h, |x, y| -se3_bracket(x, y));
                let (er, ep) = se3_exp(o.fixed_rows::<3>(0).into(), o.fixed_rows::<3>(3).into());
                p += r * ep;
                r *= er;
            }
            (r, p)
        };
        use crate::math::runge_kutta::{Rk6, System};
        struct Frame<F>(F);
        impl<F: Fn(f64) -> Vector3<f64>> System<12> for Frame<F> {
            fn rhs(&mut self, t: f64, y: &[f64; 12], dy: &mut [f64; 12]) {
                let r = Matrix3::from_column_slice(&y[..9]);
                let dr = r * (self.0)(t).cross_matrix();
                dy[..9].copy_from_slice(dr.as_slice());
                dy[9..].copy_from_slice(r.column(2).as_slice());
            }
        }
        let mut y = [0.0; 12];
        (y[0], y[4], y[8]) = (1.0, 1.0, 1.0);
        Rk6::<12>::default().integrate(&mut y, 12, (0.0, 1.5), 4096, &mut Frame(w));
        let (rw, pw) = (Matrix3::from_column_slice(&y[..9]), Vector3::new(y[9], y[10], y[11]));
        let err = |n: usize| {
            let (r, p) = run(n);
            (r - rw).abs().max().max((p - pw).abs().max())
        };
        let (e16, e32, e64) = (err(16), err(32), err(64));
        assert!(e64 < 1e-10, "{e16:e} {e32:e} {e64:e}");
        let (r1, r2) = (e16 / e32, e32 / e64);
        assert!(r1 > 40.0 && r2 > 40.0 && r2 < 100.0, "error ratios {r1} {r2} (2^6 = 64)");
        let (r, _) = run(8);
        assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 1e-14);
    }
}
