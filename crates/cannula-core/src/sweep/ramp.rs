//! The input values of a sweep.

/// How many values [`ramp`] gives (as a float, so that absurd inputs can be refused before
/// anything is allocated; NaN for non-finite inputs).
pub fn ramp_len(from: f64, to: f64, step: f64, back: bool) -> f64 {
    let n = intervals(from, to, step);
    if back {
        2.0 * n + 1.0
    } else {
        n + 1.0
    }
}

fn intervals(from: f64, to: f64, step: f64) -> f64 {
    ((to - from) / step).abs().round().max(1.0)
}

/// Values from `from` to `to` in steps of `step`, and back again if `back` (the end point is
/// always included). Check [`ramp_len`] first: the values are allocated.
pub fn ramp(from: f64, to: f64, step: f64, back: bool) -> Vec<f64> {
    let n = intervals(from, to, step) as usize;
    let mut v: Vec<f64> = (0..=n).map(|k| from + (to - from) * k as f64 / n as f64).collect();
    if back {
        let rev: Vec<f64> = v.iter().rev().skip(1).cloned().collect();
        v.extend(rev);
    }
    v
}
