//! Scalar root finding: Brent's method on a bracket, and sign-change scanning of a grid.

/// Outcome of a bracketed scalar root search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// The root estimate.
    pub x: f64,
    /// f(x) at the estimate.
    pub residual: f64,
    /// Function evaluations spent.
    pub iterations: usize,
}

/// Brent's method for f(x) = 0 on [a, b] with f(a)·f(b) ≤ 0, to |Δx| ≤ `xtol`.
///
/// Returns `None` if the bracket does not change sign or an evaluation is not finite.
pub fn brent(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, xtol: f64, max_iter: usize) -> Option<Root> {
    let (fa, fb) = (f(a), f(b));
    brent_bracketed(f, (a, fa), (b, fb), xtol, max_iter)
}

/// [`brent`] from a bracket whose values are known: (a, f(a)) and (b, f(b)).
pub fn brent_bracketed(
    mut f: impl FnMut(f64) -> f64,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    xtol: f64,
    max_iter: usize,
) -> Option<Root> {
    if !fa.is_finite() || !fb.is_finite() || fa * fb > 0.0 {
        return None;
    }
    if fa == 0.0 {
        return Some(Root { x: a, residual: 0.0, iterations: 2 });
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for it in 0..max_iter {
        if fb * fc > 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol || fb == 0.0 {
            return Some(Root { x: b, residual: fb, iterations: it + 2 });
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < (3.0 * xm * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(xm) };
        fb = f(b);
        if !fb.is_finite() {
            return None;
        }
    }
    Some(Root { x: b, residual: fb, iterations: max_iter + 2 })
}

/// Every root of f on [lo, hi] found by sampling `samples` + 1 equally spaced points, then Brent
/// on each sign change. Roots closer together than the grid spacing (or tangential roots) can be
/// missed; callers choose `samples` accordingly. Results are sorted ascending.
pub fn all_roots(mut f: impl FnMut(f64) -> f64, lo: f64, hi: f64, samples: usize, xtol: f64) -> Vec<Root> {
    let n = samples.max(1);
    let xs: Vec<f64> = (0..=n).map(|k| lo + (hi - lo) * k as f64 / n as f64).collect();
    let fs: Vec<f64> = xs.iter().map(|&x| f(x)).collect();
    let mut out: Vec<Root> = Vec::new();
    for k in 0..n {
        let (fa, fb) = (fs[k], fs[k + 1]);
        if !fa.is_finite() || !fb.is_finite() {
            continue;
        }
        if fa == 0.0 {
            out.push(Root { x: xs[k], residual: 0.0, iterations: 0 });
        } else if fa * fb < 0.0 {
            if let Some(r) = brent(&mut f, xs[k], xs[k + 1], xtol, 200) {
                out.push(r);
            }
        }
    }
    if fs[n] == 0.0 {
        out.push(Root { x: xs[n], residual: 0.0, iterations: 0 });
    }
    out
}
