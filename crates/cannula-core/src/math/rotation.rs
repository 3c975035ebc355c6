//! Rotation helpers on nalgebra types. Angles in radians, right-handed.

use nalgebra::Vector2;

/// Planar rotation R_z(a) applied to a 2-vector.
#[inline]
pub fn rot2(a: f64, v: Vector2<f64>) -> Vector2<f64> {
    rotate(libm::sincos(a), v)
}

/// Planar rotation by the angle whose (sin, cos) is given, applied to a 2-vector.
#[inline(always)]
pub(crate) fn rotate((s, c): (f64, f64), v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Where (sin ψ_i, cos ψ_i) of tube i's angle comes from.
pub(crate) trait Angles {
    /// (sin a, cos a) for tube `i`'s angle a \[rad\].
    fn sin_cos(&mut self, i: usize, a: f64) -> (f64, f64);
}

/// `libm::sincos` at every call.
pub(crate) struct Exact;

impl Angles for Exact {
    #[inline(always)]
    fn sin_cos(&mut self, _: usize, a: f64) -> (f64, f64) {
        libm::sincos(a)
    }
}

/// Largest distance from a tube's last exactly evaluated angle that [`Nearby`] bridges by the
/// addition theorem \[rad\] (the series below then truncate below 1e-21).
const NEARBY: f64 = 0.25;

/// Angles that move little between calls (the stages of an integration): each tube's last
/// exactly evaluated angle a₀ and its sine and cosine are kept, and an angle within
/// [`NEARBY`] of a₀ is sin(a₀ + d) = sin a₀ cos d + cos a₀ sin d, cos(a₀ + d) = cos a₀ cos d −
/// sin a₀ sin d with d's sine and cosine from their Taylor series (to d¹³ and d¹⁴); farther, a
/// new exact evaluation becomes a₀. The result is within a few ulp of `libm::sincos` and
/// depends only on the sequence of calls.
pub(crate) struct Nearby<const N: usize> {
    at: [f64; N],
    sin: [f64; N],
    cos: [f64; N],
}

impl<const N: usize> Nearby<N> {
    /// No angle evaluated yet.
    pub(crate) fn new() -> Self {
        Nearby { at: [f64::NAN; N], sin: [0.0; N], cos: [1.0; N] }
    }
}

impl<const N: usize> Angles for Nearby<N> {
    #[inline(always)]
    fn sin_cos(&mut self, i: usize, a: f64) -> (f64, f64) {
        let d = a - self.at[i];
        // (false for the NaN of a first call, and for a NaN angle)
        if d.abs() < NEARBY {
            let x = d * d;
            let sd = d
                * (1.0
                    + x * (-1.0 / 6.0
                        + x * (1.0 / 120.0
                            + x * (-1.0 / 5040.0
                                + x * (1.0 / 362_880.0 + x * (-1.0 / 39_916_800.0 + x * (1.0 / 6_227_020_800.0)))))));
            let cd = 1.0
                + x * (-0.5
                    + x * (1.0 / 24.0
                        + x * (-1.0 / 720.0
                            + x * (1.0 / 40_320.0
                                + x * (-1.0 / 3_628_800.0
                                    + x * (1.0 / 479_001_600.0 + x * (-1.0 / 87_178_291_200.0)))))));
            let (s, c) = (self.sin[i], self.cos[i]);
            (s * cd + c * sd, c * cd - s * sd)
        } else {
            let (s, c) = libm::sincos(a);
            (self.at[i], self.sin[i], self.cos[i]) = (a, s, c);
            (s, c)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Nearby agrees with libm's sincos to a few ulp along a walk of small and large moves, and
    /// re-anchors after a large one.
    #[test]
    fn nearby_angles_match_sincos() {
        let mut near = Nearby::<2>::new();
        let mut a = [0.3, -40.0];
        let mut worst: f64 = 0.0;
        for k in 0..20_000u64 {
            let step = crate::math::random::unit(5, k) - 0.5;
            let i = (k % 2) as usize;
            a[i] += if k % 97 == 0 { 3.0 * step } else { 0.2 * step };
            let (s, c) = near.sin_cos(i, a[i]);
            let (se, ce) = libm::sincos(a[i]);
            worst = worst.max((s - se).abs()).max((c - ce).abs());
        }
        assert!(worst < 1e-15, "largest difference {worst:e}");
        let (s, c) = near.sin_cos(0, f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }
}
