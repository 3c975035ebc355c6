//! Scenes: the TOML format ([`mod@file`]), its validation into a [`Scene`] ([`mod@parse`]), writing
//! calibrated scenes back ([`mod@write`]), the scenes shipped in the binary ([`mod@embedded`]), and
//! running a scene through the solver core ([`mod@run`]). No file-system access here: the caller
//! reads files and passes their text.

mod curvature_table;
pub mod embedded;
mod error;
pub mod file;
pub mod loaded;
pub mod parameters;
pub mod parse;
pub mod run;
pub mod targets;
pub mod write;

pub use curvature_table::FileReader;
pub use embedded::{embedded, DEFAULT, EMBEDDED};
pub use error::SceneError;
pub use parse::{parse, parse_with};
pub use run::{plan, run, run_streaming, Plan, Run, RunSummary, SnapReport, StepResult, StepSink};

use crate::measurement::input_model::InputModel;
use crate::measurement::markers::{ColumnMap, RowSelection};
use crate::units::Unit;
use cannula_core::models::loaded::{LoadedInput, Loads};
use cannula_core::{Configuration, ModelKind, Robot, SolveOptions};

/// What the scene actuates.
#[derive(Debug, Clone, PartialEq)]
pub enum Actuation {
    /// One configuration.
    Single(Configuration),
    /// A list of configurations (solved in order, following the branch).
    List(Vec<Configuration>),
    /// A sweep of one input.
    Sweep {
        /// Configuration holding every other input.
        base: Configuration,
        /// The swept input (an actuator, or the scale of the scene's loads).
        input: LoadedInput,
        /// Input values in sweep order (SI: rad or m).
        values: Vec<f64>,
        /// Timeline-friendly name, e.g. `alpha_inner`.
        name: String,
        /// Display unit of the input (as the scene file wrote it: deg, rad, mm, m, scale).
        unit: Unit,
    },
}

impl Actuation {
    /// Every configuration in order.
    pub fn configurations(&self) -> Vec<Configuration> {
        match self {
            Actuation::Single(c) => vec![c.clone()],
            Actuation::List(l) => l.clone(),
            Actuation::Sweep { base, input, values, .. } => {
                values.iter().map(|&v| input.configuration(base, v)).collect()
            }
        }
    }
}

/// Where the scene's measured markers come from.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSource {
    /// Path as written in the scene (relative to the scene file).
    pub file: String,
    /// Column mapping.
    pub columns: ColumnMap,
    /// Optional row selection, e.g. `"0..870"` or `"0,5,10"`.
    pub rows: Option<String>,
    /// Rows (indices into the selected rows) to fit the reported registration on; default:
    /// every ~10th row, tested on the row 5 later.
    pub registration_rows: Option<RowSelection>,
    /// Rows (of the selection) `fit` trains on; default: every ~10th row.
    pub train_rows: Option<RowSelection>,
    /// Rows (of the selection) `fit` tests on; default: the row 5 after each training row.
    pub test_rows: Option<RowSelection>,
    /// A fixed registration of the model frame onto the measurement frame: the markers are
    /// mapped into the model frame with its inverse as soon as they are read.
    pub registration: Option<crate::measurement::registration::Rigid>,
    /// Input model applied to the marker rows (offsets, direction-dependent lag).
    pub input: InputModel,
}

/// A validated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// Where s = 0 is and why.
    pub arc_length_origin: String,
    /// The robot.
    pub robot: Robot,
    /// Models to run.
    pub models: Vec<ModelKind>,
    /// Solver options.
    pub options: SolveOptions,
    /// Actuation.
    pub actuation: Actuation,
    /// Measured markers, if any.
    pub markers: Option<MarkerSource>,
    /// External loads (`[loads]`), if any: the bending-and-torsion model is then solved loaded.
    pub loads: Option<Loads>,
    /// Spacing of drawn material frames \[m\].
    pub frame_spacing: f64,
    /// Fixed recording id, if given.
    pub recording_id: Option<String>,
    /// Tip targets for `cannula reach` (`[targets]`), if any.
    pub targets: Option<targets::Targets>,
    /// How much work the scene may ask for.
    pub limits: Limits,
    /// The file's keys and values as written (for comparisons of runs: [`parameters`]).
    pub parameters: Vec<(String, String)>,
}

impl Scene {
    /// The loads at a step: the scene's loads, scaled by the swept value of a load sweep.
    pub fn loads_at(&self, input_value: Option<f64>) -> Option<Loads> {
        let loads = self.loads.as_ref()?;
        match (&self.actuation, input_value) {
            (Actuation::Sweep { input, base, .. }, Some(v)) => Some(input.apply(base, loads, v).1),
            _ => Some(loads.clone()),
        }
    }

    /// The scene with only its first `n` configurations (list entries or sweep values).
    pub fn truncated(&self, n: usize) -> Scene {
        let actuation = match &self.actuation {
            Actuation::List(l) => Actuation::List(l.iter().take(n.max(1)).cloned().collect()),
            Actuation::Sweep { base, input, values, name, unit } => Actuation::Sweep {
                base: base.clone(),
                input: *input,
                values: values.iter().take(n.max(1)).copied().collect(),
                name: name.clone(),
                unit: *unit,
            },
            single => single.clone(),
        };
        Scene { actuation, ..self.clone() }
    }
}

/// How much work a scene may ask for, checked before anything is solved or allocated; a scene
/// raises them in its `[limits]` section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Configurations of a list, values of a sweep (up and back), or selected marker rows.
    pub max_configurations: usize,
    /// Nodes of one backbone: the longest tube divided by `models.max_step_mm`.
    pub max_nodes_per_shape: usize,
    /// Turns of precurvature of one tube, κ × curved length / 2π.
    pub max_bending_turns: f64,
    /// Largest dimensionless load on the softest tube, with L its length in front of the plate at
    /// β = 0: F L²/EI (tip force), M L/EI (tip moment), w L³/EI (all weights together).
    pub max_load_number: f64,
    /// Knots of one tube's curvature table (each is an integration breakpoint).
    pub max_table_knots: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_configurations: 10_000,
            max_nodes_per_shape: 20_000,
            max_bending_turns: 10.0,
            max_load_number: 100.0,
            max_table_knots: 1_000,
        }
    }
}
