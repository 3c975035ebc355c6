//! `cannula.Scene`: a scene file (TOML) as the command line reads it, and the command line's
//! outputs from Python: the JSON report, the Rerun recording, the Parquet study shard.

use crate::errors::{from_cli, value};
use crate::robot::PyRobot;
use cannula::cli::files::DEFAULT_MAX_FILE_MIB;
use cannula::cli::loaded::{self, Loaded};
use cannula::cli::render::RenderArgs;
use cannula::cli::sample::SampleArgs;
use cannula::cli::Format;
use pyo3::prelude::*;
use std::path::PathBuf;

/// A validated scene: its robot, models, actuation, loads and markers. From a file
/// (``Scene.load(path)``; tables and markers it names are read relative to it), from TOML text
/// (``Scene.from_toml(text, directory=None)``) or embedded in the package (``Scene.load(name)``,
/// ``cannula.scene_names()``). Errors are the command line's: ``ValueError`` naming the key and
/// the value in the file's unit, ``OSError`` for files.
#[pyclass(module = "cannula", name = "Scene", frozen)]
pub struct PyScene {
    loaded: Loaded,
}

#[pymethods]
impl PyScene {
    /// A scene file, or an embedded scene by name (``None``: the default scene). Files larger
    /// than ``max_file_mib`` MiB are refused.
    #[staticmethod]
    #[pyo3(signature = (path = None, *, max_file_mib = DEFAULT_MAX_FILE_MIB))]
    fn load(path: Option<PathBuf>, max_file_mib: u64) -> PyResult<PyScene> {
        let arg = path.map(|p| p.to_string_lossy().into_owned());
        Ok(PyScene { loaded: loaded::load(arg.as_deref(), max_file_mib).map_err(from_cli)? })
    }

    /// A scene from TOML text; files it names are read relative to ``directory`` (default: the
    /// current directory).
    #[staticmethod]
    #[pyo3(signature = (text, directory = None, *, max_file_mib = DEFAULT_MAX_FILE_MIB))]
    fn from_toml(text: String, directory: Option<PathBuf>, max_file_mib: u64) -> PyResult<PyScene> {
        let l = loaded::from_text(text, "<string>".into(), directory, max_file_mib).map_err(from_cli)?;
        Ok(PyScene { loaded: Loaded { text: None, ..l } })
    }

    /// The scene's name.
    #[getter]
    fn name(&self) -> &str {
        &self.loaded.scene.name
    }

    /// The scene's robot with its solver options.
    #[getter]
    fn robot(&self) -> PyRobot {
        PyRobot { robot: self.loaded.scene.robot.clone(), options: self.loaded.scene.options }
    }

    /// The models the scene runs (names).
    #[getter]
    fn models(&self) -> Vec<&'static str> {
        self.loaded.scene.models.iter().map(|m| m.name()).collect()
    }

    /// The scene's configurations as arrays ``(alpha (N, n) [rad], beta (N, n) [m])``.
    fn configurations<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let cfgs = self.loaded.scene.actuation.configurations();
        let n = self.loaded.scene.robot.len();
        let a = cfgs.iter().flat_map(|c| c.alpha.iter().copied()).collect();
        let b = cfgs.iter().flat_map(|c| c.beta.iter().copied()).collect();
        Ok((crate::arrays::array(py, a, &[cfgs.len(), n])?, crate::arrays::array(py, b, &[cfgs.len(), n])?))
    }

    /// The text of ``cannula solve SCENE --format json [--shape]``: every step, model and
    /// equilibrium with stability and convergence, the snaps, the design check (parse it with
    /// ``json.loads``; ``Scene.report`` does).
    #[pyo3(signature = (*, shape = false))]
    fn report_json(&self, py: Python<'_>, shape: bool) -> PyResult<String> {
        let l = &self.loaded;
        py.detach(|| cannula::cli::solve::report_text(l, Format::Json, shape)).map_err(from_cli)
    }

    /// ``report_json`` parsed: a dict in the schema of ``cannula solve --format json``.
    #[pyo3(signature = (*, shape = false))]
    fn report<'py>(&self, py: Python<'py>, shape: bool) -> PyResult<Bound<'py, PyAny>> {
        let text = self.report_json(py, shape)?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// The recording of ``cannula render``: to the .rrd file ``output`` (written atomically;
    /// default ``<name>.rrd``), or streamed to a viewer (``spawn=True``, or ``connect`` with its
    /// URL, e.g. ``rerun+http://127.0.0.1:9876/proxy``). ``until_step`` renders steps 0..=K only.
    #[pyo3(signature = (output = None, *, spawn = false, connect = None, until_step = None, recording_id = None))]
    fn render(
        &self,
        py: Python<'_>,
        output: Option<PathBuf>,
        spawn: bool,
        connect: Option<String>,
        until_step: Option<usize>,
        recording_id: Option<String>,
    ) -> PyResult<()> {
        if output.is_some() && (spawn || connect.is_some()) {
            return Err(value("output", "given", "write a file or stream to a viewer, not both"));
        }
        let connect = connect
            .map(|u| cannula::cli::viewer::parse_url(&u))
            .transpose()
            .map_err(|e| value("connect", "url", &e))?;
        let args = RenderArgs { scene: None, output, spawn, connect, until_step, recording_id };
        let l = &self.loaded;
        py.detach(|| cannula::cli::render::exec(l, args)).map_err(from_cli)
    }

    /// ``cannula sample``: one shard of a study of the scene's robot written as Parquet to
    /// ``output`` (atomically). ``count`` random rows (default 10000) or a ``grid`` per axis;
    /// ``shard=(k, n)``; ``alpha_deg=(lo, hi)`` [deg]; ``beta_span_mm`` [mm]; ``design`` a list
    /// of ``"kappa_per_m:<tube>=lo..hi"`` / ``"curved_length_mm:<tube>=lo..hi"``; ``accuracy_m``
    /// [m]; ``recording`` an .rrd of the tips. Same rows, bit for bit, as the command line.
    #[pyo3(signature = (output, *, count = None, grid = None, seed = 1, shard = (0, 1), alpha_deg = (-180.0, 180.0),
        beta_span_mm = 0.0, design = Vec::new(), equilibria = false, snap_check = false, accuracy_m = 1e-9, recording = None))]
    #[allow(clippy::too_many_arguments)]
    fn sample(
        &self,
        py: Python<'_>,
        output: PathBuf,
        count: Option<u64>,
        grid: Option<usize>,
        seed: u64,
        shard: (u64, u64),
        alpha_deg: (f64, f64),
        beta_span_mm: f64,
        design: Vec<String>,
        equilibria: bool,
        snap_check: bool,
        accuracy_m: f64,
        recording: Option<PathBuf>,
    ) -> PyResult<PathBuf> {
        if count.is_some() && grid.is_some() {
            return Err(value("count", "given", "give count or grid, not both"));
        }
        let args = SampleArgs {
            scene: self.loaded.origin.clone(),
            count,
            grid,
            seed,
            shard: format!("{}/{}", shard.0, shard.1),
            alpha_deg: format!("{}..{}", alpha_deg.0, alpha_deg.1),
            beta_span_mm,
            design,
            equilibria,
            snap_check,
            accuracy_m,
            output: Some(output.clone()),
            recording,
        };
        let l = &self.loaded;
        py.detach(|| cannula::cli::sample::run(l, &args)).map_err(from_cli)?;
        Ok(output)
    }

    fn __repr__(&self) -> String {
        format!("Scene({:?} from {})", self.loaded.scene.name, self.loaded.origin)
    }
}

/// The colour (r, g, b) the recordings give tube ``i`` (0 = outermost).
#[pyfunction]
pub fn tube_color(i: usize) -> (u8, u8, u8) {
    let [r, g, b] = cannula::recording::style::tube_color(i);
    (r, g, b)
}

/// The colour (r, g, b) the recordings give a model (by name).
#[pyfunction]
pub fn model_color(model: &str) -> PyResult<(u8, u8, u8)> {
    let [r, g, b] = cannula::recording::style::model_color(crate::configs::model(model)?);
    Ok((r, g, b))
}

/// The names of the scenes embedded in the package.
#[pyfunction]
pub fn scene_names() -> Vec<&'static str> {
    cannula::scene::EMBEDDED.iter().map(|(n, _)| *n).collect()
}
