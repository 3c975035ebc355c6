//! Determinants of small matrices without allocation.

/// Largest order the conjugate-point tests need: the loaded conjugate-point matrix of 8 tubes (3 + 8).
pub const MAX_ORDER: usize = 11;

/// Determinant of the row-major n×n matrix in `a[..n²]` (n ≤ [`MAX_ORDER`]) by Gaussian
/// elimination with partial pivoting, overwriting it. NaN if an entry is NaN.
pub fn det_in_place(n: usize, a: &mut [f64]) -> f64 {
    if a[..n * n].iter().any(|x| x.is_nan()) {
        return f64::NAN;
    }
    let mut det = 1.0;
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs())).unwrap_or(c);
        if a[p * n + c] == 0.0 {
            return 0.0;
        }
        if p != c {
            for k in 0..n {
                a.swap(p * n + k, c * n + k);
            }
            det = -det;
        }
        det *= a[c * n + c];
        for r in c + 1..n {
            let f = a[r * n + c] / a[c * n + c];
            for k in c..n {
                a[r * n + k] -= f * a[c * n + k];
            }
        }
    }
    det
}

#[cfg(test)]
mod tests {
    use super::det_in_place;

    #[test]
    fn matches_nalgebra_and_handles_nan() {
        let m = [2.0, -1.0, 0.5, 1.0, 3.0, -2.0, 0.25, 4.0, 1.0];
        let want = nalgebra::Matrix3::from_row_slice(&m).determinant();
        assert!((det_in_place(3, &mut m.clone()) - want).abs() < 1e-12);
        assert!(det_in_place(2, &mut [f64::NAN, 1.0, 1.0, 1.0]).is_nan());
    }
}
