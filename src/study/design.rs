//! Design parameters a study varies: a tube's precurvature or curved length.

use cannula_core::{Robot, Tube};

/// A design parameter of one tube (index, outermost first).
#[derive(Debug, Clone, PartialEq)]
pub enum DesignParam {
    /// Precurvature κ [1/m].
    Precurvature(usize),
    /// Curved length \[m\].
    CurvedLength(usize),
}

/// A design parameter and its range \[SI\].
#[derive(Debug, Clone, PartialEq)]
pub struct DesignAxis {
    /// The parameter.
    pub param: DesignParam,
    /// Column name in the results, with its unit (e.g. `kappa_per_m_inner`).
    pub column: String,
    /// Lower end \[SI\].
    pub lo: f64,
    /// Upper end \[SI\].
    pub hi: f64,
}

/// `robot` with the design values set (validated as a robot).
pub fn apply(robot: &Robot, axes: &[DesignAxis], values: &[f64]) -> cannula_core::Result<Robot> {
    if axes.is_empty() {
        return Ok(robot.clone());
    }
    let mut tubes: Vec<Tube> = robot.tubes().to_vec();
    for (a, &v) in axes.iter().zip(values) {
        match a.param {
            DesignParam::Precurvature(i) => tubes[i].precurvature = v,
            DesignParam::CurvedLength(i) => tubes[i].curved_length = v,
        }
    }
    Robot::new(tubes)
}
