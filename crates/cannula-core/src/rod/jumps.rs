//! Section boundaries in the rod pass: where a stiffness step carries the torque over, and
//! where a β_j shift moves one of tube j's section ends (its β column's jump).

use super::rates::{Piece, SectionLoad};
use super::slots::Slots;
use crate::math::rotation::Exact;
use crate::models::loaded::Loads;
use crate::problem::Problem;
use crate::robot::Segment;
use crate::section::Section;
use crate::tolerance::LENGTH_EPS;
use nalgebra::Vector2;

/// Tube j has a section end at the boundary `at_boundary` accepts: its tip, its curve's start
/// or a stiffness step (where the right-hand side jumps; its other breakpoints keep it continuous).
pub(crate) fn moves_with(prob: &Problem, j: usize, at_boundary: impl Fn(f64) -> bool) -> bool {
    let beta = prob.cfg.beta[j];
    at_boundary(prob.layout.tips[j])
        || at_boundary(prob.layout.curve_starts[j])
        || prob.robot.tubes()[j].stiffness_steps.iter().any(|s| at_boundary(beta + s.from))
}

/// At a stiffness step the torque GJ q carries over, not the strain q: q (in the state and in
/// every column) is multiplied by the torque ratios GJ_above/GJ_below.
pub(crate) fn carry_torque<const N: usize, const D: usize>(y: &mut [f64; D], at: Slots, ratios: &[f64; N]) {
    for o in std::iter::once(0).chain((0..at.cols).map(|c| at.col(c))) {
        for i in 0..N {
            y[o + N + i] *= ratios[i];
        }
    }
}

/// The boundary between two sections and what carried the state across it.
pub(crate) struct Boundary<'a, const N: usize, const D: usize> {
    /// Segment above (distal; `None` beyond the distal tip) and below (`None`: the straight
    /// transmissions behind the plate).
    pub(crate) segments: (Option<usize>, Option<usize>),
    /// Its arc length \[m\].
    pub(crate) s: f64,
    /// The state just above and the torque ratios that carried it below, at a stiffness step.
    pub(crate) carried: Option<(&'a [f64; D], [f64; N])>,
}

/// At `boundary`, in state `y` (just below it), adds to each β_j column (`first_beta + j`) the
/// jump J f_above(y⁺) − f_moved(y) per unit δβ_j for every tube j with a section end there
/// ([`moves_with`]); `f_moved` is the right-hand side of the section above with tube j as it is
/// below (what fills the gap once the end has moved), J scales q by the torque ratios where a
/// stiffness step carried the state over (else J = I and y⁺ = y). A boundary at the plate moves
/// only distally: a one-sided derivative.
pub(crate) fn add_beta_jumps<const N: usize, const D: usize>(
    prob: &Problem,
    (loads, section_loads): (Option<&Loads>, &[SectionLoad]),
    boundary: &Boundary<N, D>,
    y: &mut [f64; D],
    (at, first_beta): (Slots, usize),
) {
    let layout = &prob.layout;
    let (above, below) = boundary.segments;
    let s_b = boundary.s;
    let at_boundary = |b: f64| (b - s_b).abs() <= LENGTH_EPS;
    // The differentiable part of the right-hand side of `piece` at s_b.
    let rates = |piece: Option<Piece>, y: &[f64; D]| -> [f64; D] {
        let mut dy = [0.0; D];
        if let Some(p) = piece {
            let (l, _) = p.local::<N>(s_b, y, at, (false, at.loaded), &mut Exact);
            p.rates::<N>(&l, y, &mut dy[..], (at, at.loaded, at.loaded));
        }
        dy
    };
    for j in 0..N {
        if !moves_with(prob, j, at_boundary) {
            continue;
        }
        let mut seg = match above {
            Some(k) => layout.segments[k].clone(),
            None => Segment::empty(s_b, s_b),
        };
        match below {
            Some(k) => {
                let b = &layout.segments[k];
                (seg.present[j], seg.curved[j], seg.precurvature[j], seg.twist[j], seg.varying[j]) =
                    (b.present[j], b.curved[j], b.precurvature[j], b.twist[j], b.varying[j]);
                seg.stiffness[j] = b.stiffness[j];
            }
            None => {
                (seg.present[j], seg.curved[j], seg.precurvature[j], seg.twist[j], seg.varying[j]) =
                    (true, false, Vector2::zeros(), 0.0, false);
                let t = &prob.robot.tubes()[j];
                seg.stiffness[j] = t.stiffness_at(-prob.cfg.beta[j]);
            }
        }
        let moved = Section::new(prob.robot, &prob.cfg.beta, &seg);
        let load = loads.map(|l| SectionLoad::new(&moved, N, l)).unwrap_or_default();
        let f_moved = rates(Some(Piece { section: &moved, load }), y);
        let (y_plus, ratio) = boundary.carried.unwrap_or((&*y, [1.0; N]));
        let above_piece = above
            .map(|k| Piece { section: &prob.sections[k], load: section_loads.get(k).copied().unwrap_or_default() });
        let mut f_above = rates(above_piece, y_plus);
        for i in 0..N {
            f_above[N + i] *= ratio[i];
        }
        let o = at.col(first_beta + j);
        for c in 0..at.col_len {
            let b = at.base_of(c);
            y[o + c] += f_above[b] - f_moved[b];
        }
    }
}
