//! Jacobi's conjugate-point test behind the plate, shared by the unloaded and the loaded pass:
//! between the plate (s = 0) and its actuator (s = β_i ≤ 0) tube i is a straight transmission whose
//! Jacobi field continues linearly, so the test goes on there until the last actuator.

/// Arc lengths sampled behind the plate.
const SAMPLES: usize = 16;

/// The smallest `det_at(t)` at t = β_min q / 16, q = 1 … 16 (β_min: the actuator farthest behind
/// the plate \[m\]); `det_at` evaluates the conjugate-point determinant there, each tube's row
/// stopping at its own actuator (t clamped to β_i). +∞ when every actuator is at the plate.
pub(crate) fn min_behind_the_plate(beta: &[f64], mut det_at: impl FnMut(f64) -> f64) -> f64 {
    let lowest = beta.iter().cloned().fold(0.0, f64::min);
    (1..=SAMPLES).map(|q| det_at(lowest * q as f64 / SAMPLES as f64)).fold(f64::INFINITY, f64::min)
}
