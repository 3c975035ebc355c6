//! Every equilibrium of the bending-and-torsion model: Newton from a grid of relative tip
//! angles inside the twist bound, on a coarse step first, every distinct root polished.

use super::shooting::{Integrator, ShootingSolver};
use crate::equilibrium::Equilibrium;
use crate::math::max_abs_diff;
use crate::problem::Problem;
use crate::robot::{Configuration, Layout, Robot};
use crate::tolerance::{NEAR_CANDIDATE, SAME_EQUILIBRIUM, SEARCH_TOLERANCE};

/// Newton iterations allowed per start of the equilibrium search.
pub const SEARCH_ITERATIONS: usize = 20;

/// Integration step of the equilibrium search before polishing \[m\], per integrator: RK4 2 mm,
/// RK6 and RK8 10 mm (each puts the coarse roots within about 1e-6 rad of the fine ones, far inside the
/// basins).
pub fn search_step(integrator: Integrator) -> f64 {
    match integrator {
        Integrator::Rk4 => 2e-3,
        Integrator::Rk6 | Integrator::Rk8 => 1e-2,
    }
}

/// Where to look for equilibria: a grid of relative tip-angle offsets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchRange {
    /// Grid points per 2π of relative tip angle.
    pub per_turn: usize,
    /// Half-width of the window around ψ_tip,i − ψ_tip,1 = α_i − α_1 \[rad\]; `None` uses the
    /// twist bound (the largest relative twist the robot's curvatures can drive) plus π.
    pub half_width: Option<f64>,
    /// Cap on the number of Newton starts (the grid is thinned to respect it).
    pub max_starts: usize,
}

impl Default for SearchRange {
    fn default() -> Self {
        SearchRange { per_turn: 12, half_width: None, max_starts: 1024 }
    }
}

/// Bound on how far a tube's tip angle can lie from its actuator angle [rad]: torque at s is at
/// most EI_i κ_i κ_max times the curved length beyond s, so the twist is bounded by
/// (EI/GJ)_i κ_i κ_max (ℓ_i²/2 + ℓ_i D_i), ℓ_i the curved length in the robot, D_i its
/// straight length up to the curve.
pub fn twist_bound(robot: &Robot, layout: &Layout, cfg: &Configuration, i: usize) -> f64 {
    let t = &robot.tubes()[i];
    let kmax = robot.tubes().iter().map(|x| x.max_precurvature()).fold(0.0, f64::max);
    let start = layout.curve_starts[i].max(0.0);
    let ell = (layout.tips[i] - start).max(0.0);
    let d = start - cfg.beta[i];
    t.max_stiffness_ratio() * t.max_precurvature() * kmax * (0.5 * ell * ell + ell * d)
}

impl ShootingSolver {
    /// The stable equilibrium of the search at `prob` nearest `near` in tip angles (max-norm), or
    /// without `near` the lowest-energy stable one; `None` if the search finds no stable state.
    pub fn nearest_stable(&self, prob: &Problem, range: &SearchRange, near: Option<&[f64]>) -> Option<Equilibrium> {
        let (found, _) = self.equilibria(prob, range);
        let stable = found.into_iter().filter(|e| e.stability.stable);
        match near {
            Some(x) => stable.min_by(|a, b| max_abs_diff(&a.tip_angles, x).total_cmp(&max_abs_diff(&b.tip_angles, x))),
            None => stable.min_by(|a, b| a.energy.total_cmp(&b.energy)),
        }
    }

    /// Every equilibrium found from a grid of starts (see [`SearchRange`]); converged ones only,
    /// deduplicated, sorted by energy. Unconverged starts are counted in the second value.
    pub fn equilibria(&self, prob: &Problem, range: &SearchRange) -> (Vec<Equilibrium>, usize) {
        let n = prob.robot.len();
        let cfg = prob.cfg;
        let mut axes: Vec<Vec<f64>> = Vec::new();
        let step = 2.0 * std::f64::consts::PI / range.per_turn.max(1) as f64;
        for i in 1..n {
            let w = range.half_width.unwrap_or_else(|| {
                twist_bound(prob.robot, &prob.layout, cfg, i)
                    + twist_bound(prob.robot, &prob.layout, cfg, 0)
                    + std::f64::consts::PI
            });
            // Clamped before allocating: the grid is thinned to `max_starts` below anyway.
            let count = (2.0 * w / step).ceil().clamp(1.0, range.max_starts.max(1) as f64) as usize;
            axes.push((0..=count).map(|k| -w + 2.0 * w * k as f64 / count as f64).collect());
        }
        // Thin the grid to respect max_starts.
        let total: usize = axes.iter().map(|a| a.len()).product();
        if total > range.max_starts && n > 1 {
            let per = (range.max_starts as f64).powf(1.0 / (n - 1) as f64).floor().max(2.0) as usize;
            for a in axes.iter_mut() {
                if a.len() > per {
                    let (lo, hi) = (a[0], a[a.len() - 1]);
                    *a = (0..per).map(|k| lo + (hi - lo) * k as f64 / (per - 1) as f64).collect();
                }
            }
        }
        let mut found: Vec<Equilibrium> = Vec::new();
        let mut failed = 0;
        // Starts outside every basin wander; a start in one converges within a few iterations.
        // The search runs on a coarser grid (its roots differ from the fine ones by far less
        // than the basins' size) and every distinct candidate is then polished at `max_step`.
        let search = ShootingSolver {
            max_iterations: self.max_iterations.min(SEARCH_ITERATIONS),
            max_step: self.max_step.max(search_step(self.integrator)),
            tolerance: self.tolerance.max(SEARCH_TOLERANCE),
            integrator: self.integrator,
        };
        let mut candidates: Vec<Vec<f64>> = Vec::new();
        let mut idx = vec![0usize; n.saturating_sub(1)];
        // Offsets around the torsionally rigid tip angles (α plus any built-in twist).
        let rigid = super::rigid_guess(prob.robot, cfg);
        loop {
            let mut guess = rigid.clone();
            for i in 1..n {
                guess[i] = rigid[0] + (rigid[i] - rigid[0]) + axes[i - 1][idx[i - 1]];
            }
            let (x, conv, _) = search.newton_shots(prob, &guess, super::shooting::Pass::Newton, &candidates);
            if candidates.iter().any(|k| max_abs_diff(k, &x) < NEAR_CANDIDATE) {
                // Heading for a candidate already found.
            } else if !conv.converged {
                failed += 1;
            } else {
                candidates.push(x);
            }
            // Next grid point.
            let mut d = 0;
            loop {
                if d == idx.len() {
                    for c in &candidates {
                        let (x, conv) = self.newton(prob, c);
                        if !conv.converged {
                            failed += 1;
                        } else if !found.iter().any(|e| max_abs_diff(&e.tip_angles, &x) < SAME_EQUILIBRIUM) {
                            found.push(self.equilibrium(prob, &x, conv));
                        }
                    }
                    found.sort_by(|a, b| a.energy.total_cmp(&b.energy));
                    return (found, failed);
                }
                idx[d] += 1;
                if idx[d] < axes[d].len() {
                    break;
                }
                idx[d] = 0;
                d += 1;
            }
        }
    }
}
