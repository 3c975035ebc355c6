//! Actuator configurations from arrays: α \[rad\] and β \[m\] of shape (n,) for one configuration
//! or (N, n) for N of them (outermost tube first); a (n,) array is repeated over the other's N.

use crate::arrays::floats;
use crate::errors::value;
use cannula_core::Configuration;
use pyo3::prelude::*;

/// The configurations `alpha`, `beta` give for a robot of `n` tubes, and whether they were a
/// single one (both (n,)).
pub fn configurations(
    alpha: &Bound<'_, PyAny>,
    beta: &Bound<'_, PyAny>,
    n: usize,
) -> PyResult<(Vec<Configuration>, bool)> {
    let (a, sa) = floats(alpha, "alpha", "rad")?;
    let (b, sb) = floats(beta, "beta", "m")?;
    let rows = |s: &[usize], arg: &str| -> PyResult<Option<usize>> {
        match s {
            [k] if *k == n => Ok(None),
            [m, k] if *k == n => Ok(Some(*m)),
            _ => Err(value(
                &format!("{arg}.shape"),
                format!("{s:?}"),
                &format!("expected ({n},) or (N, {n}) for this robot of {n} tubes"),
            )),
        }
    };
    let (ra, rb) = (rows(&sa, "alpha")?, rows(&sb, "beta")?);
    let count = match (ra, rb) {
        (Some(x), Some(y)) if x != y => {
            return Err(value("beta.shape", format!("{sb:?}"), &format!("alpha has {x} rows, beta {y}")))
        }
        (Some(x), _) | (_, Some(x)) => x,
        (None, None) => 1,
    };
    let pick = |v: &[f64], r: Option<usize>, k: usize| -> Vec<f64> {
        let row = if r.is_some() { k } else { 0 };
        v[row * n..(row + 1) * n].to_vec()
    };
    let cfgs = (0..count).map(|k| Configuration { alpha: pick(&a, ra, k), beta: pick(&b, rb, k) }).collect();
    Ok((cfgs, ra.is_none() && rb.is_none()))
}

/// A model by its name as scenes and JSON spell it.
pub fn model(name: &str) -> PyResult<cannula_core::ModelKind> {
    cannula_core::ModelKind::ALL.into_iter().find(|m| m.name() == name).ok_or_else(|| {
        let names: Vec<&str> = cannula_core::ModelKind::ALL.iter().map(|m| m.name()).collect();
        value("model", format!("{name:?}"), &format!("unknown model ({})", names.join(", ")))
    })
}
