//! The piecewise layout of tube sections along the backbone: where each tube is present and
//! curved, and its precurvature there. Every breakpoint of a tube's precurvature (its curve's
//! start, the ends of smoothed windows, a linear table's knots) and every stiffness step is a
//! segment boundary, so the integrators never step across a kink.

use super::configuration::Configuration;
use super::robot::{Robot, MAX_TUBES};
use crate::tolerance::LENGTH_EPS;
use nalgebra::{Vector2, Vector3};

/// One stretch of backbone on which the set of present and of curved tubes is constant. Per-tube
/// fields are indexed by tube (0 = outermost); entries past the robot's tubes are absent, straight
/// and zero.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Start arc length \[m\].
    pub s0: f64,
    /// End arc length \[m\].
    pub s1: f64,
    /// Tube i occupies this stretch.
    pub present: [bool; MAX_TUBES],
    /// Tube i is in its curved part here (implies present).
    pub curved: [bool; MAX_TUBES],
    /// Tube i's bending precurvature (u*_x, u*_y) in its material frame on this stretch [1/m]
    /// (0 where straight or absent), from [`crate::Tube::precurvature_at`] at the stretch's
    /// midpoint (where it varies along the stretch, its value there).
    pub precurvature: [Vector2<f64>; MAX_TUBES],
    /// Tube i's torsional precurvature u*_z at the midpoint [1/m].
    pub twist: [f64; MAX_TUBES],
    /// Tube i's precurvature varies along this stretch (a table, a smoothed end): the
    /// integrators evaluate it at every stage instead of using the midpoint value.
    pub varying: [bool; MAX_TUBES],
    /// Tube i's (EI, GJ) on this stretch [N·m²] (its stiffness steps are segment boundaries).
    pub stiffness: [(f64, f64); MAX_TUBES],
}

impl Segment {
    /// The stretch [s0, s1] \[m\] with no tube present and unit stiffnesses (the tubes are then
    /// filled in one by one).
    pub fn empty(s0: f64, s1: f64) -> Segment {
        Segment {
            s0,
            s1,
            present: [false; MAX_TUBES],
            curved: [false; MAX_TUBES],
            precurvature: [Vector2::zeros(); MAX_TUBES],
            twist: [0.0; MAX_TUBES],
            varying: [false; MAX_TUBES],
            stiffness: [(1.0, 1.0); MAX_TUBES],
        }
    }
}

/// The segments of a configuration, from s = 0 to the distal tip of the longest tube.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Segments in ascending s, contiguous.
    pub segments: Vec<Segment>,
    /// Tip arc length of each tube \[m\].
    pub tips: Vec<f64>,
    /// Arc length where each tube's curve starts \[m\] (may be < 0).
    pub curve_starts: Vec<f64>,
}

impl Layout {
    /// Total backbone length \[m\].
    pub fn length(&self) -> f64 {
        self.segments.last().map(|s| s.s1).unwrap_or(0.0)
    }

    /// Index of the outermost tube present on segment `k`.
    pub fn outermost(&self, k: usize) -> usize {
        self.segments[k].present.iter().position(|&p| p).unwrap_or(0)
    }

    /// Splits the backbone of a validated configuration into segments of constant tube sets.
    pub fn new(robot: &Robot, cfg: &Configuration) -> Layout {
        let n = robot.len();
        let tubes = robot.tubes();
        let tips: Vec<f64> = (0..n).map(|i| cfg.beta[i] + tubes[i].length()).collect();
        let curve_starts: Vec<f64> = (0..n).map(|i| cfg.beta[i] + tubes[i].straight_length).collect();
        let end = tips.iter().cloned().fold(0.0, f64::max);
        // The profiles of all but plain arcs: they cut the backbone, may vary along a segment,
        // and give the precurvature there without being built again (with a table) per segment.
        let profiles = robot.profiles();
        let mut cuts: Vec<f64> = vec![0.0, end];
        for i in 0..n {
            let steps = tubes[i].stiffness_steps.iter().map(|s| s.from);
            let extra = profiles[i].iter().flat_map(|p| p.breakpoints()).chain(steps).map(|b| cfg.beta[i] + b);
            for b in [tips[i], curve_starts[i]].into_iter().chain(extra) {
                if b > 0.0 && b < end {
                    cuts.push(b);
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|a, b| (*a - *b).abs() < LENGTH_EPS);
        let mut segments = Vec::with_capacity(cuts.len() - 1);
        for w in cuts.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            let mut seg = Segment::empty(w[0], w[1]);
            for i in 0..n {
                let sigma = mid - cfg.beta[i];
                seg.present[i] = mid < tips[i];
                seg.stiffness[i] = tubes[i].stiffness_at(sigma);
                if !seg.present[i] {
                    continue;
                }
                let value = profiles[i].as_ref().map_or_else(|| tubes[i].precurvature_at(sigma), |p| p.at(sigma).0);
                seg.varying[i] =
                    profiles[i].as_ref().is_some_and(|p| !p.uniform_on(w[0] - cfg.beta[i], w[1] - cfg.beta[i]));
                seg.curved[i] = seg.varying[i] || value != Vector3::zeros();
                (seg.precurvature[i], seg.twist[i]) = (value.xy(), value.z);
            }
            segments.push(seg);
        }
        Layout { segments, tips, curve_starts }
    }
}
