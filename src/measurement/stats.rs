//! Summary statistics of error lists.

/// Summary statistics of a list of errors.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Stats {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// Maximum.
    pub max: f64,
}

/// Mean / median / max of `v` (NaN for an empty list).
pub fn stats(v: &[f64]) -> Stats {
    if v.is_empty() {
        return Stats { mean: f64::NAN, median: f64::NAN, max: f64::NAN };
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    let median = if n % 2 == 1 { s[n / 2] } else { 0.5 * (s[n / 2 - 1] + s[n / 2]) };
    Stats { mean: s.iter().sum::<f64>() / n as f64, median, max: s[n - 1] }
}
