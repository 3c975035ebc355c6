//! Rotation helpers on nalgebra types. Angles in radians, right-handed.

use nalgebra::Vector2;

/// Planar rotation R_z(a) applied to a 2-vector.
#[inline]
pub fn rot2(a: f64, v: Vector2<f64>) -> Vector2<f64> {
    let (s, c) = libm::sincos(a);
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}
