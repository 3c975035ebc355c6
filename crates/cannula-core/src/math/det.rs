//! Determinants of small matrices without allocation.

/// Largest order the conjugate-point tests need: the loaded conjugate-point matrix of 8 tubes (3 + 8).
pub const MAX_ORDER: usize = 11;

/// Determinant of the row-major n×n matrix in `a[..n²]` (n ≤ [`MAX_ORDER`]): orders up to 3
/// (the unloaded conjugate-point test of up to three tubes, at every node) by cofactor
/// expansion, larger ones by Gaussian elimination with partial pivoting, overwriting `a`. NaN if
/// an entry is NaN.
pub fn det_in_place(n: usize, a: &mut [f64]) -> f64 {
    match n {
        0 => return 1.0,
        1 => return a[0],
        2 => return a[0] * a[3] - a[1] * a[2],
        3 => {
            return a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6])
                + a[2] * (a[3] * a[7] - a[4] * a[6])
        }
        _ => {}
    }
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

    /// Every order to 6, the cofactor and the elimination paths, against nalgebra's LU on
    /// pseudo-random matrices (entries in −1..1, scaled), and NaN anywhere gives NaN.
    #[test]
    fn every_order_matches_nalgebra() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut draw = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in 1..=6 {
            for scale in [1e-6, 1.0, 1e4] {
                for _ in 0..50 {
                    let m: Vec<f64> = (0..n * n).map(|_| scale * draw()).collect();
                    let want = nalgebra::DMatrix::from_row_slice(n, n, &m).determinant();
                    let got = det_in_place(n, &mut m.clone());
                    let size = scale.powi(n as i32);
                    assert!((got - want).abs() <= 1e-12 * size, "order {n}: {got:e} vs {want:e}");
                }
                for k in 0..n * n {
                    let mut m: Vec<f64> = (0..n * n).map(|_| draw()).collect();
                    m[k] = f64::NAN;
                    assert!(det_in_place(n, &mut m).is_nan(), "order {n}, NaN at {k}");
                }
            }
        }
    }

    #[test]
    fn matches_nalgebra_and_handles_nan() {
        let m = [2.0, -1.0, 0.5, 1.0, 3.0, -2.0, 0.25, 4.0, 1.0];
        let want = nalgebra::Matrix3::from_row_slice(&m).determinant();
        assert!((det_in_place(3, &mut m.clone()) - want).abs() < 1e-12);
        assert!(det_in_place(2, &mut [f64::NAN, 1.0, 1.0, 1.0]).is_nan());
    }
}
