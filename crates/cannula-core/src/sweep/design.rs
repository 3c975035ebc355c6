//! A design check for any number of tubes: a full turn of one tube and back.

use super::continuation::Continuation;
use super::input::Input;
use super::ramp::ramp;
use crate::error::Result;
use crate::robot::{Configuration, Robot};

/// Design check for any number of tubes: rotates tube `i` through a full turn (and back) from
/// `cfg` and reports the smallest stability measure det ∂α/∂ψ_tip met on the branch (including
/// the states at folds, where it tends to 0) and the number of snaps.
pub fn rotation_check(
    c: &Continuation,
    robot: &Robot,
    cfg: &Configuration,
    i: usize,
    steps: usize,
) -> Result<(f64, usize)> {
    let input = Input::Alpha(i);
    let a0 = cfg.alpha[i];
    let values = ramp(a0, a0 + 2.0 * std::f64::consts::PI, 2.0 * std::f64::consts::PI / steps as f64, true);
    let start = c.start(robot, cfg)?;
    let sw = c.sweep(robot, cfg, input, &values, start)?;
    // The states at the folds (just before each snap) belong to the branch too.
    let min = sw
        .steps
        .iter()
        .map(|s| &s.equilibrium)
        .chain(sw.snaps.iter().map(|s| &s.before))
        .map(|e| e.stability.min_measure)
        .fold(f64::INFINITY, f64::min);
    Ok((min, sw.snaps.len()))
}
