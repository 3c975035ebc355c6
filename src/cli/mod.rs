//! Pieces of the command-line front end that touch the outside world: files and standard output.

pub mod diff;
pub mod files;
pub mod loaded;
pub mod progress;
pub mod sample;
pub mod stdout;
pub mod viewer;
