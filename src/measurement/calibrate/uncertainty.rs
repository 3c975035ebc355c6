//! How well the rows determine a calibration's parameters: standard errors from s²(JᵀJ)⁻¹ at the
//! solution (delta method through each parameter's admissible map), parameters pinned at the edge
//! of their range, and the identifiability warnings (a standard error above the value, a pair
//! correlated beyond [`MAX_CORRELATION`], a singular JᵀJ).

use super::param::Param;
use nalgebra::{DMatrix, DVector};

/// Correlations beyond this are reported: the two parameters trade off against each other.
pub const MAX_CORRELATION: f64 = 0.95;

/// The uncertainty of a fit's parameters.
pub(super) struct Uncertainty {
    /// Standard error of each value (NaN where pinned or JᵀJ is singular), in its unit.
    pub(super) std_error: Vec<f64>,
    /// Pinned parameters and identifiability warnings, in words.
    pub(super) warnings: Vec<String>,
}

/// The uncertainty at the solution of a least-squares fit: residuals `r` and Jacobian `j` in the
/// free variables, `mapped` (value, dvalue/du) of each parameter, `nominal` its start, `names`
/// with units, and `fixed_unknowns` solved inside the loop (the registration's 6) that also use up
/// degrees of freedom.
pub(super) fn uncertainty(
    params: &[Param],
    names: &[String],
    (mapped, nominal): (&[(f64, f64)], &[f64]),
    (r, j): (&DVector<f64>, &DMatrix<f64>),
    fixed_unknowns: usize,
) -> Uncertainty {
    let n = params.len();
    let dof = (r.len() as f64 - n as f64 - fixed_unknowns as f64).max(1.0);
    let s2 = r.norm_squared() / dof;
    // A parameter pinned at the edge of its admissible range (ν → 0 or 0.5, a positive quantity
    // → 0) has no sensitivity left: it is reported as such and left out of the covariance.
    let pinned: Vec<bool> = params
        .iter()
        .zip(mapped)
        .zip(nominal)
        .map(|((p, (v, _)), v0)| match p {
            Param::Poisson => *v < 1e-6 || *v > 0.5 - 1e-6,
            Param::Curvature(_) | Param::Stiffness(_) | Param::EffectiveRatio | Param::CurvedLength(_) => {
                *v < 1e-6 * v0
            }
            // A play or drag limit driven to 0 (below 1e-9 rad or 1 nm; its map's slope vanishes there).
            Param::AlphaPlay(_) | Param::AlphaDrag(_) | Param::BetaPlay(_) => *v < 1e-9,
            _ => false,
        })
        .collect();
    let free: Vec<usize> = (0..n).filter(|&c| !pinned[c]).collect();
    let jf = DMatrix::from_fn(j.nrows(), free.len(), |r, c| j[(r, free[c])]);
    let cov_free = (jf.transpose() * &jf).try_inverse().map(|m| m * s2);
    let cov = cov_free.map(|cf| {
        let mut c = DMatrix::from_element(n, n, f64::NAN);
        for (a, &fa) in free.iter().enumerate() {
            for (b, &fb) in free.iter().enumerate() {
                c[(fa, fb)] = cf[(a, b)];
            }
        }
        c
    });
    let std_error: Vec<f64> = (0..n)
        .map(|c| match &cov {
            Some(m) if !pinned[c] => m[(c, c)].max(0.0).sqrt() * mapped[c].1.abs(),
            _ => f64::NAN,
        })
        .collect();
    let values: Vec<f64> = mapped.iter().map(|m| m.0).collect();
    let mut warnings: Vec<String> = (0..n)
        .filter(|&c| pinned[c])
        .map(|c| {
            format!(
                "{} = {:.3e} is pinned at the edge of its admissible range: the rows push it beyond (for ν: fit the effective `ratio` to see where)",
                names[c], values[c]
            )
        })
        .collect();
    warnings.extend(identifiability(names, &values, &std_error, cov.as_ref(), &pinned));
    Uncertainty { std_error, warnings }
}

/// The identifiability warnings of a fit.
fn identifiability(
    names: &[String],
    values: &[f64],
    se: &[f64],
    cov: Option<&DMatrix<f64>>,
    pinned: &[bool],
) -> Vec<String> {
    let mut w = Vec::new();
    if cov.is_none() {
        w.push(
            "JᵀJ is singular at the solution: some combination of the parameters is not determined by these rows (no standard errors); drop one of the parameters that trade off".into(),
        );
        return w;
    }
    for k in (0..names.len()).filter(|&k| !pinned[k]) {
        if se[k].is_nan() || se[k] > values[k].abs() {
            w.push(format!(
                "{}: standard error {:.3e} exceeds the value {:.3e}: not determined by these rows (drop it or add rows that excite it)",
                names[k], se[k], values[k]
            ));
        }
    }
    if let Some(c) = cov {
        for a in (0..names.len()).filter(|&k| !pinned[k]) {
            for b in (a + 1..names.len()).filter(|&k| !pinned[k]) {
                let rho = c[(a, b)] / (c[(a, a)] * c[(b, b)]).sqrt();
                if rho.abs() > MAX_CORRELATION {
                    w.push(format!(
                        "{} and {} correlate at {rho:.3}: the rows do not tell them apart",
                        names[a], names[b]
                    ));
                }
            }
        }
    }
    w
}
