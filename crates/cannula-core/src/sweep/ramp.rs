//! The input values of a sweep.

/// Values from `from` to `to` in steps of `step`, and back again if `back` (the end point is
/// always included).
pub fn ramp(from: f64, to: f64, step: f64, back: bool) -> Vec<f64> {
    let n = ((to - from) / step).abs().round().max(1.0) as usize;
    let mut v: Vec<f64> = (0..=n).map(|k| from + (to - from) * k as f64 / n as f64).collect();
    if back {
        let rev: Vec<f64> = v.iter().rev().skip(1).cloned().collect();
        v.extend(rev);
    }
    v
}
