//! Non-negative least squares for the few generators of a cone of active limits: the point of
//! the cone nearest a vector.

use nalgebra::{DMatrix, DVector};

/// Most generators [`nnls`] takes (it visits every subset of them).
pub(crate) const MAX_GENERATORS: usize = 16;

/// min |b − A x| over x ≥ 0 (A: m × k, k ≤ [`MAX_GENERATORS`]): the x and the residual norm.
/// Exact by enumeration: some minimiser is supported on linearly independent columns
/// (Carathéodory), so the least-squares solution on every independent subset of columns whose
/// entries are all ≥ 0 is a candidate, and the best one is the answer. `None` past
/// [`MAX_GENERATORS`].
pub(crate) fn nnls(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<(DVector<f64>, f64)> {
    let k = a.ncols();
    if k > MAX_GENERATORS {
        return None;
    }
    let mut best = (DVector::zeros(k), b.norm());
    for mask in 1u32..(1 << k) {
        let cols: Vec<usize> = (0..k).filter(|&j| mask >> j & 1 == 1).collect();
        if cols.len() > a.nrows() {
            continue;
        }
        let sub = a.select_columns(&cols);
        let svd = sub.clone().svd(true, true);
        let largest = svd.singular_values.max();
        if svd.singular_values.min() <= 1e-12 * largest {
            continue;
        }
        // One step of iterative refinement: nalgebra's SVD leaves ~1e-11 of relative error.
        let Ok(mut s) = svd.solve(b, 0.0) else { continue };
        let Ok(ds) = svd.solve(&(b - &sub * &s), 0.0) else { continue };
        s += ds;
        // A coefficient negative by rounding only (a vector on a face) counts as zero.
        let round = 1e-12 * s.amax();
        if s.iter().any(|&v| v < -round) {
            continue;
        }
        s.apply(|v| *v = v.max(0.0));
        let r = (b - &sub * &s).norm();
        if r < best.1 {
            let mut x = DVector::zeros(k);
            for (i, &j) in cols.iter().enumerate() {
                x[j] = s[i];
            }
            best = (x, r);
        }
    }
    Some(best)
}

#[cfg(test)]
mod tests {
    use super::nnls;
    use nalgebra::{DMatrix, DVector};

    /// Random cones (2–6 generators in 3–8 dimensions, some with a dependent generator) and
    /// vectors: the answer satisfies the optimality conditions of this convex problem (x ≥ 0;
    /// the gradient w = Aᵀ(b − Ax) ≤ 0 to rounding, and 0 where x > 0), and a vector inside the
    /// cone is at distance 0.
    #[test]
    fn nnls_meets_the_optimality_conditions() {
        let mut count = 0;
        let mut draw = || {
            count += 1;
            2.0 * crate::math::random::unit(25, count) - 1.0
        };
        for case in 0..4000 {
            let m = 3 + case % 6;
            let k = 2 + case % 5;
            let mut a = DMatrix::from_fn(m, k, |_, _| draw());
            if case % 7 == 0 {
                let c = a.column(0) * 2.0 + a.column(1);
                a.set_column(k - 1, &c);
            }
            let b = DVector::from_fn(m, |_, _| draw());
            let (x, r) = nnls(&a, &b).unwrap();
            assert!(x.iter().all(|&v| v >= 0.0), "case {case}: {x}");
            assert!(((&b - &a * &x).norm() - r).abs() < 1e-14);
            let w = a.transpose() * (&b - &a * &x);
            for j in 0..k {
                assert!(w[j] < 1e-12, "case {case}: w[{j}] = {}", w[j]);
                assert!(x[j] == 0.0 || w[j].abs() < 1e-12, "case {case}: x[{j}] = {}, w = {}", x[j], w[j]);
            }
            let inside = &a * DVector::from_fn(k, |_, _| draw().abs());
            assert!(nnls(&a, &inside).unwrap().1 < 1e-12 * inside.norm(), "case {case}");
        }
        assert!(nnls(&DMatrix::zeros(3, 17), &DVector::zeros(3)).is_none());
    }
}
