//! Numerical building blocks with no mechanics in them: Jacobi elliptic functions for any
//! parameter m ≥ 0, scalar root finding, and small rotation helpers.

pub mod elliptic;
pub mod roots;
pub mod rotation;
