//! Typed errors of the solver core. Fields are named structurally ([`Field`]) with their value in
//! SI units, so a caller that reads its own file format can name its own key and unit.

use thiserror::Error;

/// A tube quantity that validation can reject.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TubeQuantity {
    /// Outer diameter \[m\].
    OuterDiameter,
    /// Inner diameter \[m\].
    InnerDiameter,
    /// Straight length \[m\].
    StraightLength,
    /// Curved length \[m\].
    CurvedLength,
    /// Straight + curved length \[m\].
    Length,
    /// Precurvature κ [1/m].
    Precurvature,
    /// Precurvature direction δ \[rad\].
    PrecurvatureAngle,
    /// Torsional precurvature u*_z [1/m].
    PrecurvatureTorsion,
    /// Width of the smoothed curve ends \[m\].
    OnsetWidth,
    /// The last knot of the curvature table \[m\] from the curve's start.
    CurvatureTable,
    /// Where stiffness step k starts \[m\] from the proximal end.
    StiffnessStepFrom(usize),
    /// EI of stiffness step k [N·m²].
    StiffnessStepBending(usize),
    /// GJ of stiffness step k [N·m²].
    StiffnessStepTorsional(usize),
    /// Bending stiffness EI [N·m²].
    BendingStiffness,
    /// Torsional stiffness GJ [N·m²].
    TorsionalStiffness,
}

impl TubeQuantity {
    /// Name and SI unit, e.g. `("outer_diameter", "m")`.
    pub fn name_and_unit(self) -> (&'static str, &'static str) {
        match self {
            TubeQuantity::OuterDiameter => ("outer_diameter", "m"),
            TubeQuantity::InnerDiameter => ("inner_diameter", "m"),
            TubeQuantity::StraightLength => ("straight_length", "m"),
            TubeQuantity::CurvedLength => ("curved_length", "m"),
            TubeQuantity::Length => ("length", "m"),
            TubeQuantity::Precurvature => ("precurvature", "1/m"),
            TubeQuantity::PrecurvatureAngle => ("precurvature_angle", "rad"),
            TubeQuantity::PrecurvatureTorsion => ("precurvature_torsion", "1/m"),
            TubeQuantity::OnsetWidth => ("onset_width", "m"),
            TubeQuantity::CurvatureTable => ("curvature_table", "m"),
            TubeQuantity::StiffnessStepFrom(_) => ("stiffness_steps.from", "m"),
            TubeQuantity::StiffnessStepBending(_) => ("stiffness_steps.bending", "N·m²"),
            TubeQuantity::StiffnessStepTorsional(_) => ("stiffness_steps.torsional", "N·m²"),
            TubeQuantity::BendingStiffness => ("bending_stiffness", "N·m²"),
            TubeQuantity::TorsionalStiffness => ("torsional_stiffness", "N·m²"),
        }
    }
}

/// Which input a validation error is about.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Field {
    /// The list of tubes (count, nesting of the whole set).
    Tubes,
    /// One quantity of tube `index` (outermost first).
    Tube {
        /// 0-based index, outermost first.
        index: usize,
        /// The tube's name.
        name: String,
        /// The quantity.
        quantity: TubeQuantity,
    },
    /// The rotation α of tube `index` \[rad\] (`None`: the whole vector, e.g. its length).
    Alpha(Option<usize>),
    /// The actuator position β of tube `index` \[m\] (`None`: the whole vector).
    Beta(Option<usize>),
    /// A solver or study setting, by name (e.g. `max_step`) \[SI\].
    Setting(&'static str),
    /// An external load: `tip_force` \[N\], `tip_moment` [N·m] or `distributed` [N/m] (tube
    /// `tube`, outermost first), component `axis` (0 = x, world frame).
    Load {
        /// Which load.
        load: LoadQuantity,
        /// World-frame component (0 = x, 1 = y, 2 = z).
        axis: usize,
    },
}

/// An external load that validation can reject.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadQuantity {
    /// The force at the distal tip \[N\].
    TipForce,
    /// The moment at the distal tip [N·m].
    TipMoment,
    /// The force per length carried by tube `0` [N/m].
    Distributed(usize),
}

impl LoadQuantity {
    /// Name and SI unit, e.g. `("tip_force", "N")`.
    pub fn name_and_unit(self) -> (&'static str, &'static str) {
        match self {
            LoadQuantity::TipForce => ("tip_force", "N"),
            LoadQuantity::TipMoment => ("tip_moment", "N·m"),
            LoadQuantity::Distributed(_) => ("distributed", "N/m"),
        }
    }
}

impl std::fmt::Display for Field {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Field::Tubes => write!(f, "tubes"),
            Field::Tube { index, name, quantity } => {
                let (q, unit) = quantity.name_and_unit();
                write!(f, "tubes[{index}] ({name}).{q} [{unit}]")
            }
            Field::Alpha(None) => write!(f, "alpha [rad]"),
            Field::Alpha(Some(i)) => write!(f, "alpha[{i}] [rad]"),
            Field::Beta(None) => write!(f, "beta [m]"),
            Field::Beta(Some(i)) => write!(f, "beta[{i}] [m]"),
            Field::Setting(s) => write!(f, "{s}"),
            Field::Load { load, axis } => {
                let (q, unit) = load.name_and_unit();
                let c = ["x", "y", "z"].get(*axis).copied().unwrap_or("?");
                match load {
                    LoadQuantity::Distributed(t) => write!(f, "loads.{q}[{t}].{c} [{unit}]"),
                    _ => write!(f, "loads.{q}.{c} [{unit}]"),
                }
            }
        }
    }
}

/// Everything the core can refuse or fail at.
#[derive(Debug, Error)]
pub enum Error {
    /// An input is out of its valid range. `value` is the offending value in SI units (NaN
    /// where the field is not a single number, e.g. a vector of the wrong length).
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// The offending input.
        field: Field,
        /// Its value \[SI\].
        value: f64,
        /// Why it is rejected (no numbers in SI: the caller shows `value` in its own units).
        reason: String,
    },
    /// A model cannot be applied to this robot (e.g. the closed form needs exactly two tubes).
    #[error("model {model} not applicable: {reason}")]
    NotApplicable {
        /// Model or method name.
        model: &'static str,
        /// Reason.
        reason: String,
    },
    /// No stable equilibrium to start from at a configuration (before any continuation).
    #[error("no stable equilibrium to start from: {reason}")]
    NoStableStart {
        /// What was tried.
        reason: String,
    },
    /// A continuation (sweep) could not follow or re-find a stable branch.
    #[error("continuation failed at input value {at}: {reason}")]
    Continuation {
        /// Input value where it failed [rad or m].
        at: f64,
        /// What happened.
        reason: String,
    },
    /// Configuration `index` of a batch (0-based) is invalid.
    #[error("configuration {index}: {source}")]
    Configuration {
        /// 0-based position in the list.
        index: usize,
        /// Why.
        source: Box<Error>,
    },
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(field: Field, value: f64, reason: impl Into<String>) -> Self {
        Error::Invalid { field, value, reason: reason.into() }
    }
}

/// Core result type.
pub type Result<T> = std::result::Result<T, Error>;
