//! An unloaded bending-and-torsion problem ready to shoot: robot, configuration, layout and the
//! constants of every section.

use crate::error::Result;
use crate::robot::{Configuration, Layout, Robot};
use crate::section::{sections, Section};

/// A validated configuration of a robot, laid out in sections.
pub struct Problem<'a> {
    /// The robot.
    pub robot: &'a Robot,
    /// The configuration.
    pub cfg: &'a Configuration,
    /// Its layout.
    pub layout: Layout,
    /// Constants of each segment of the layout.
    pub sections: Vec<Section>,
    /// Each tube's plate lever λ_i \[m\]: α_i = ψ_i(0) + λ_i q_i(0) (= β_i for uniform tubes; see
    /// [`crate::Tube::plate_lever`]).
    pub levers: Vec<f64>,
}

impl<'a> Problem<'a> {
    /// Validates and lays out a configuration.
    pub fn new(robot: &'a Robot, cfg: &'a Configuration) -> Result<Problem<'a>> {
        cfg.validate(robot)?;
        let layout = cfg.layout(robot);
        let sections = sections(robot, &cfg.beta, &layout);
        let levers = robot.tubes().iter().zip(&cfg.beta).map(|(t, &b)| t.plate_lever(b, b)).collect();
        Ok(Problem { robot, cfg, layout, sections, levers })
    }
}
