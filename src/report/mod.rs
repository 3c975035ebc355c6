//! Machine- and human-readable results of a run: the JSON [`schema`], [`build`]ing it from a
//! run (with the two-tube [`design`] check), and its [`csv`] and [`table`] renderings.

pub mod build;
pub mod csv;
pub mod design;
pub mod schema;
pub mod table;

pub use build::{attach_shapes, report};
pub use csv::csv;
pub use schema::{Report, SCHEMA_VERSION};
pub use table::table;
