//! The robot: a validated set of nested tubes, outermost first.

use super::tube::Tube;
use crate::error::{Error, Field, Result, TubeQuantity};

/// Largest number of tubes a robot may have (fixed-size state in the hot loops).
pub const MAX_TUBES: usize = 8;

/// A validated set of nested tubes, outermost first.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    tubes: Vec<Tube>,
}

impl Robot {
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
