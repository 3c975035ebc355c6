//! The robot: a validated set of nested tubes, outermost first.

use super::precurvature::Profile;
use super::tube::Tube;
use crate::error::{Error, Field, Result, TubeQuantity};

/// Largest number of tubes a robot may have (fixed-size state in the hot loops).
pub const MAX_TUBES: usize = 8;

/// A validated set of nested tubes, outermost first.
///
/// ```
/// use cannula_core::{Geometry, Material, Robot, Tube};
///
/// let nitinol = Material { youngs_modulus: 60e9, poisson_ratio: 0.3, shear_modulus: None }; // [Pa]
/// let outer = Geometry {
///     outer_diameter: 2.4e-3, // [m]
///     inner_diameter: 2.0e-3, // [m]
///     straight_length: 0.10,  // [m]
///     curved_length: 0.05,    // [m]
///     precurvature: 8.0,      // [1/m]
/// };
/// let inner = Geometry { outer_diameter: 1.9e-3, inner_diameter: 1.5e-3, precurvature: 11.0, ..outer };
/// let robot = Robot::new(vec![Tube::new("outer", outer, nitinol), Tube::new("inner", inner, nitinol)])?;
/// assert_eq!(robot.len(), 2);
/// // Tubes are listed outermost first: the other way round they do not nest.
/// let swapped = Robot::new(vec![Tube::new("inner", inner, nitinol), Tube::new("outer", outer, nitinol)]);
/// assert!(swapped.unwrap_err().to_string().contains("does not fit inside"));
/// # Ok::<(), cannula_core::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    tubes: Vec<Tube>,
}

impl Robot {
    /// Each tube's precurvature profile where it is not a plain arc (None for plain arcs, whose
    /// sections keep constants): what the layout cuts at and the rigid-twist models integrate.
    pub(crate) fn profiles(&self) -> Vec<Option<Profile>> {
        self.tubes().iter().map(|t| (!t.is_plain_arc()).then(|| t.profile())).collect()
    }

    /// Validates each tube and the nesting (tube i+1 fits inside tube i: OD_{i+1} ≤ ID_i).
    pub fn new(tubes: Vec<Tube>) -> Result<Robot> {
        if tubes.is_empty() || tubes.len() > MAX_TUBES {
            return Err(Error::invalid(
                Field::Tubes,
                tubes.len() as f64,
                format!("a robot has 1 to {MAX_TUBES} tubes"),
            ));
        }
        for (i, t) in tubes.iter().enumerate() {
            t.validate(i)?;
        }
        for i in 1..tubes.len() {
            if tubes[i].outer_diameter > tubes[i - 1].inner_diameter {
                return Err(Error::invalid(
                    Field::Tube { index: i, name: tubes[i].name.clone(), quantity: TubeQuantity::OuterDiameter },
                    tubes[i].outer_diameter,
                    format!(
                        "does not fit inside tube {} ({}), whose inner diameter is smaller (tubes are listed outermost first)",
                        i - 1,
                        tubes[i - 1].name
                    ),
                ));
            }
        }
        Ok(Robot { tubes })
    }

    /// The tubes, outermost first.
    pub fn tubes(&self) -> &[Tube] {
        &self.tubes
    }

    /// Number of tubes.
    pub fn len(&self) -> usize {
        self.tubes.len()
    }

    /// Always false: a robot has at least one tube.
    pub fn is_empty(&self) -> bool {
        false
    }
}
