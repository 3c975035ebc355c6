//! Rotation helpers on nalgebra types. Angles in radians, right-handed.

use nalgebra::{Matrix3, Vector2, Vector3};

/// Planar rotation R_z(a) applied to a 2-vector.
#[inline]
pub fn rot2(a: f64, v: Vector2<f64>) -> Vector2<f64> {
    let (s, c) = a.sin_cos();
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// 3×3 rotation about z by `a`.
#[inline]
pub fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Skew-symmetric matrix û with û v = u × v.
#[inline]
pub fn hat(u: Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -u.z, u.y, u.z, 0.0, -u.x, -u.y, u.x, 0.0)
}

/// Closest rotation matrix to `m` (polar decomposition by SVD), for re-orthonormalising
/// integrated or measured frames.
pub fn orthonormalize(m: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = m.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let mut r = u * vt;
    if r.determinant() < 0.0 {
        let mut u2 = u;
        u2.column_mut(2).neg_mut();
        r = u2 * vt;
    }
    r
}

/// Unit quaternion (x, y, z, w) of a rotation matrix.
pub fn quaternion_xyzw(r: &Matrix3<f64>) -> [f64; 4] {
    let q = nalgebra::UnitQuaternion::from_matrix(r);
    [q.i, q.j, q.k, q.w]
}
