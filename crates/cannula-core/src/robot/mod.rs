//! What the robot is and how it is actuated: tubes, the robot they form, configurations and the
//! layout of tube sections along the backbone.

pub mod configuration;
pub mod layout;
#[allow(clippy::module_inception)]
pub mod robot;
pub mod tube;

pub use configuration::Configuration;
pub use layout::{Layout, Segment};
pub use robot::{Robot, MAX_TUBES};
pub use tube::{Material, Tube};
