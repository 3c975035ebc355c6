//! The Python module `cannula._cannula` (PyO3): the solver core and the command line's scene,
//! recording and study outputs, with numpy arrays in SI units. The Python package `cannula`
//! (`python/cannula`) re-exports it and adds the Rerun logging into a user's own recording and
//! the Dask study.

mod arrays;
mod configs;
mod errors;
mod follower;
mod loaded_batch;
mod reach;
mod robot;
mod scene;
mod solution;
mod tube;

use pyo3::prelude::*;

/// Names of the `follow` codes of a batch row: how a row's solution relates to the previous
/// row's.
pub const FOLLOW: [&str; 4] = ["started", "continued", "restarted", "lost"];

#[pymodule]
fn _cannula(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FOLLOW", FOLLOW.to_vec())?;
    m.add("MODELS", cannula_core::ModelKind::ALL.iter().map(|k| k.name()).collect::<Vec<_>>())?;
    m.add_class::<tube::PyTube>()?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<solution::PyEquilibrium>()?;
    m.add_class::<follower::PyFollower>()?;
    m.add_class::<follower::TipResult>()?;
    m.add_class::<scene::PyScene>()?;
    m.add_function(wrap_pyfunction!(scene::scene_names, m)?)?;
    m.add_function(wrap_pyfunction!(scene::tube_color, m)?)?;
    m.add_function(wrap_pyfunction!(scene::model_color, m)?)?;
    m.add_function(wrap_pyfunction!(_panic, m)?)?;
    Ok(())
}

/// Panics in Rust (for the test that a panic becomes a Python exception and the interpreter
/// lives on).
#[pyfunction]
fn _panic() {
    panic!("a deliberate panic");
}
