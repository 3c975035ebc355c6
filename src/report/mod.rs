//! Machine- and human-readable results of a run: the JSON [`schema`], [`build`]ing it from a
//! run (with the two-tube [`design`] check), and its [`json`], [`csv`] and [`table`] renderings,
//! each written step by step.

pub mod build;
pub mod csv;
pub mod design;
pub mod fit;
pub mod json;
pub mod markdown;
pub mod parquet;
pub mod schema;
pub mod table;

pub use build::{report, ReportBuilder};
pub use csv::Columns;
pub use json::JsonStream;
pub use markdown::Digest;
pub use schema::{Report, SCHEMA_VERSION};
