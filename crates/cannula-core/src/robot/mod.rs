//! What the robot is and how it is actuated: tubes, the robot they form, configurations and the
//! layout of tube sections along the backbone.

mod configuration;
mod layout;
mod precurvature;
#[allow(clippy::module_inception)]
mod robot;
mod stiffness;
mod tube;

pub use configuration::Configuration;
pub use layout::{Layout, Segment};
pub(crate) use precurvature::GAUSS4;
pub use precurvature::{CurvatureTable, Curve, Interpolation, Profile, TableError};
pub use robot::{Robot, MAX_TUBES};
pub use stiffness::StiffnessStep;
pub use tube::{Geometry, Material, Tube};
