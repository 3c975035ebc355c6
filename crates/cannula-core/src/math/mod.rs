//! Numerical building blocks with no mechanics in them: Jacobi elliptic functions for any
//! parameter m ≥ 0, scalar root finding, the Runge–Kutta and Magnus integrators, small
//! determinants, rotations and non-negative least squares on a few generators.

pub(crate) mod det;
pub mod elliptic;
pub mod magnus;
pub(crate) mod newton;
pub(crate) mod nnls;
pub mod random;
pub(crate) mod roots;
pub mod rotation;
pub(crate) mod runge_kutta;

/// max_i |a_i − b_i| (the max-norm distance between two angle vectors, e.g. tip angles).
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}
