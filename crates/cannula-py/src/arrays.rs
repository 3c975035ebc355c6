//! numpy arrays in and out. Inputs are float arrays (float64 or float32; anything else is a
//! `TypeError` naming the argument) or sequences numpy turns into floats; every value must be
//! finite. Outputs hand the `Vec` Rust filled to numpy without copying it.

use crate::errors::{type_error, value};
use numpy::{PyArray1, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// The values of `obj` (argument `arg`, in `unit`) as row-major floats and the array's shape.
pub fn floats(obj: &Bound<'_, PyAny>, arg: &str, unit: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = if let Ok(a) = obj.cast::<numpy::PyUntypedArray>() {
        let kind = a.dtype().kind();
        if kind != b'f' {
            return Err(type_error(arg, format!("expected an array of floats [{unit}], got dtype {}", a.dtype())));
        }
        np.call_method1("ascontiguousarray", (a, "float64"))?
    } else {
        np.call_method1("asarray", (obj, "float64"))
            .map_err(|_| type_error(arg, format!("expected numbers or an array of floats [{unit}]")))?
    };
    let arr = arr.cast_into::<PyArrayDyn<f64>>()?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    let data = ro.as_slice()?.to_vec();
    if let Some((k, v)) = data.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        let at = if shape.is_empty() { String::new() } else { index(k, &shape) };
        return Err(value(&format!("{arg}{at}"), v, &format!("must be finite [{unit}]")));
    }
    Ok((data, shape))
}

/// `[i, j]` of the row-major element `k` of an array of `shape`.
fn index(mut k: usize, shape: &[usize]) -> String {
    let mut idx = vec![0; shape.len()];
    for (d, n) in shape.iter().enumerate().rev() {
        idx[d] = k % n.max(&1);
        k /= n.max(&1);
    }
    format!("[{}]", idx.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", "))
}

/// A vector of three floats (a force \[N\], a moment [N·m]).
pub fn vector3(obj: &Bound<'_, PyAny>, arg: &str, unit: &str) -> PyResult<nalgebra::Vector3<f64>> {
    let (v, shape) = floats(obj, arg, unit)?;
    if shape != [3] {
        return Err(type_error(arg, format!("expected 3 values [{unit}], got shape {shape:?}")));
    }
    Ok(nalgebra::Vector3::new(v[0], v[1], v[2]))
}

/// `data` (row-major) as a numpy array of `shape`, without copying.
pub fn array<'py, T: numpy::Element>(py: Python<'py>, data: Vec<T>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    let flat = PyArray1::from_vec(py, data);
    if shape.len() == 1 {
        return Ok(flat.into_any());
    }
    Ok(flat.reshape(shape)?.into_any())
}

/// Vectors of three as an (N, 3) array.
pub fn rows3<'py>(py: Python<'py>, v: impl ExactSizeIterator<Item = [f64; 3]>) -> PyResult<Bound<'py, PyAny>> {
    let n = v.len();
    let data: Vec<f64> = v.flatten().collect();
    array(py, data, &[n, 3])
}

/// 3 × 3 matrices as an (N, 3, 3) array, each row-major (`m[k][i, j]`).
pub fn matrices3<'py>(
    py: Python<'py>,
    m: impl ExactSizeIterator<Item = nalgebra::Matrix3<f64>>,
) -> PyResult<Bound<'py, PyAny>> {
    let n = m.len();
    let mut data = Vec::with_capacity(9 * n);
    for r in m {
        for i in 0..3 {
            for j in 0..3 {
                data.push(r[(i, j)]);
            }
        }
    }
    array(py, data, &[n, 3, 3])
}

/// A matrix as a 2-D array (`a[i, j]` = `m[(i, j)]`).
pub fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> PyResult<Bound<'py, PyAny>> {
    let (r, c) = m.shape();
    let data: Vec<f64> = (0..r).flat_map(|i| (0..c).map(move |j| m[(i, j)])).collect();
    array(py, data, &[r, c])
}
