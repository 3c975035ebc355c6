//! Levenberg–Marquardt from one start on the analytic tip Jacobian of the loaded model, each
//! step projected into the limits, solved warm from the sensitivity's prediction and accepted
//! only on the same stable branch with the margin.

use super::starts::Start;
use super::{unreached, Limits, Reach, Reached, Target};
use crate::error::Result;
use crate::models::loaded::{LoadedEquilibrium, Loads};
use crate::problem::Problem;
use crate::robot::{Configuration, Robot};
use crate::tolerance::BRANCH_JUMP;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Marquardt's damping at the start, its bounds, and the tries per iteration.
const LAMBDA_START: f64 = 1e-3;
const LAMBDA_MIN: f64 = 1e-12;
const LAMBDA_MAX: f64 = 1e8;
const TRIES: usize = 12;

/// The tip's tangent (the frame's third column).
fn tangent(e: &LoadedEquilibrium) -> Vector3<f64> {
    e.equilibrium.shape.tip_frame().column(2).into_owned()
}

/// Residual r (position [m], then the weighted tangent error) and its Jacobian ∂r/∂(α, β).
fn residual(e: &LoadedEquilibrium, target: &Target) -> (DVector<f64>, DMatrix<f64>) {
    let n = e.equilibrium.tip_angles.len();
    let s = &e.sensitivity;
    let rows = if target.direction.is_some() { 6 } else { 3 };
    let mut r = DVector::zeros(rows);
    let mut j = DMatrix::zeros(rows, 2 * n);
    let p = e.equilibrium.shape.tip_position() - target.position;
    r.rows_mut(0, 3).copy_from(&p);
    j.view_mut((0, 0), (3, n)).copy_from(&s.alpha.rows(0, 3));
    j.view_mut((0, n), (3, n)).copy_from(&s.beta.rows(0, 3));
    if let Some(d) = target.direction {
        let t = tangent(e);
        r.rows_mut(3, 3).copy_from(&(target.weight * (t - d)));
        // δt = ω × t = −[t]× ω for a small rotation ω of the tip frame.
        let cross = -target.weight * Matrix3::new(0.0, -t.z, t.y, t.z, 0.0, -t.x, -t.y, t.x, 0.0);
        let wa = cross * s.alpha.rows(3, 3);
        let wb = cross * s.beta.rows(3, 3);
        j.view_mut((3, 0), (3, n)).copy_from(&wa);
        j.view_mut((3, n), (3, n)).copy_from(&wb);
    }
    (r, j)
}

/// ½|r|² of an answer (for choosing between starts).
pub fn cost(r: &Reached, target: &Target) -> f64 {
    0.5 * residual(&r.equilibrium, target).0.norm_squared()
}

/// Whether `e` is on a stable branch with the margin and converged.
fn acceptable(reach: &Reach, e: &LoadedEquilibrium) -> bool {
    let s = &e.equilibrium;
    s.convergence.converged && s.stability.stable && s.stability.min_measure >= reach.margin
}

fn reached(reach: &Reach, e: &LoadedEquilibrium, target: &Target) -> (f64, f64, bool) {
    let err = (e.equilibrium.shape.tip_position() - target.position).norm();
    let dir = target.direction.map_or(0.0, |d| tangent(e).angle(&d));
    (err, dir, err <= reach.tolerance && dir <= reach.direction_tolerance)
}

/// An accepted step: the actuators, the equilibrium, its residual and Jacobian.
type Better = (Configuration, LoadedEquilibrium, DVector<f64>, DMatrix<f64>);

/// Which actuators a step holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Hold {
    /// The β that sit on a kink of the tip ([`at_kink`]).
    Kinks,
    /// None: a β on a kink may step off it.
    Nothing,
    /// Every β (α steps only: the tip is smooth in α).
    Beta,
}

/// The damped Gauss–Newton step from `cfg` for normal matrix `a`, gradient `g` and damping
/// `lambda`, shortened to the largest step and projected into the limits. An actuator whose
/// step the limits cut moves where the projection puts it (onto the limit) and the step is solved
/// again for the others with that displacement (an active set), so that a robot reaches its
/// limits and slides along them; `hold` holds more (the tip has kinks in β where section ends of
/// two tubes cross). `None` if no step exists.
#[allow(clippy::too_many_arguments)]
fn step(
    reach: &Reach,
    robot: &Robot,
    limits: &Limits,
    cfg: &Configuration,
    a: &DMatrix<f64>,
    g: &DVector<f64>,
    lambda: f64,
    scale: f64,
    hold: Hold,
) -> Option<Configuration> {
    let n = cfg.alpha.len();
    let kinks = at_kink(robot, &cfg.beta);
    // The displacement of each held β [m]: 0 where `hold` holds it, the projection's where the
    // limits cut its step (it moves onto the limit); `None` where it is free.
    let mut held: Vec<Option<f64>> = (0..n)
        .map(|i| match hold {
            Hold::Kinks => kinks[i].then_some(0.0),
            Hold::Nothing => None,
            Hold::Beta => Some(0.0),
        })
        .collect();
    for _ in 0..=n {
        let mut m = a.clone();
        let mut rhs = -g;
        for k in 0..2 * n {
            m[(k, k)] += lambda * a[(k, k)] + 1e-14 * scale;
        }
        for (i, delta) in held.iter().enumerate().filter_map(|(i, h)| h.map(|d| (i, d))) {
            let k = n + i;
            rhs -= m.column(k) * delta;
            m.row_mut(k).fill(0.0);
            m.column_mut(k).fill(0.0);
            m[(k, k)] = 1.0;
            rhs[k] = delta;
        }
        let d = m.lu().solve(&rhs)?;
        // Keep each step small enough to stay on the branch the warm start follows (the held
        // displacements come from a step already that small).
        let sa = d.rows(0, n).amax() / reach.max_step.0;
        let sb = (0..n).filter(|&i| held[i].is_none()).map(|i| d[n + i].abs()).fold(0.0, f64::max) / reach.max_step.1;
        let shrink = 1.0 / sa.max(sb).max(1.0);
        let mut next = Configuration {
            alpha: (0..n).map(|i| cfg.alpha[i] + shrink * d[i]).collect(),
            beta: (0..n).map(|i| cfg.beta[i] + held[i].unwrap_or(shrink * d[n + i])).collect(),
        };
        let wanted = next.beta.clone();
        if !limits.project(robot, &mut next.beta) {
            return None;
        }
        let cut: Vec<usize> =
            (0..n).filter(|&i| held[i].is_none() && (next.beta[i] - wanted[i]).abs() > 1e-12).collect();
        if cut.is_empty() {
            return Some(next);
        }
        for i in cut {
            held[i] = Some(next.beta[i] - cfg.beta[i]);
        }
    }
    None
}

/// Distance within which a β sits on a kink of the tip \[m\].
const KINK: f64 = 1e-7;

/// Which β sit (within [`KINK`]) where a section end of their tube (the start of its curve, its
/// tip) meets the plate or a section end of another tube: there the tip is not smooth in that β
/// (the one-sided derivatives differ) and Levenberg–Marquardt would crawl along the kink, so the
/// step holds it and moves the other actuators.
fn at_kink(robot: &Robot, beta: &[f64]) -> Vec<bool> {
    let t = robot.tubes();
    let ends = |i: usize| [beta[i] + t[i].straight_length, beta[i] + t[i].length()];
    (0..beta.len())
        .map(|i| {
            ends(i).iter().any(|&e| {
                e.abs() < KINK || (0..beta.len()).any(|j| j != i && ends(j).iter().any(|&f| (e - f).abs() < KINK))
            })
        })
        .collect()
}

/// Refines `start`; `None` where its equilibrium under the loads is not acceptable.
pub fn refine(
    reach: &Reach,
    robot: &Robot,
    limits: &Limits,
    loads: &Loads,
    target: &Target,
    start: Start,
) -> Result<Option<Reached>> {
    let n = robot.len();
    let mut cfg = start.configuration;
    let prob = Problem::new(robot, &cfg)?;
    let none = Loads::none(n);
    let (mut eq, mut solves) = match start.solved {
        Some(e) => (e, 0),
        None if loads.is_zero() || start.under_loads => (reach.solver.solve(&prob, loads, &start.unknowns)?, 1),
        None => (reach.solver.solve_ramped(&prob, loads, (&none, &start.unknowns))?, 1),
    };
    if !acceptable(reach, &eq) {
        return Ok(None);
    }
    let (mut r, mut jac) = residual(&eq, target);
    let mut lambda = LAMBDA_START;
    let mut refused_by_margin = false;
    let mut iterations = 0;
    let mut stalled = false;
    while iterations < reach.max_iterations && !reached(reach, &eq, target).2 {
        iterations += 1;
        let a = jac.transpose() * &jac;
        let g = jac.transpose() * &r;
        let scale = a.diagonal().max().max(1e-300);
        refused_by_margin = false;
        // First every actuator but a β on a kink; where no step is accepted, also the β on
        // kinks (one-sided steps off them); then α alone (each from the same damping).
        let kinked = at_kink(robot, &cfg.beta).contains(&true);
        let phases: &[Hold] =
            if kinked { &[Hold::Kinks, Hold::Nothing, Hold::Beta] } else { &[Hold::Kinks, Hold::Beta] };
        // The step for a hold and damping, `None` where none exists or it does not move.
        let propose = |hold: Hold, lambda: f64| {
            step(reach, robot, limits, &cfg, &a, &g, lambda, scale, hold)
                .filter(|next| (0..n).any(|i| next.alpha[i] != cfg.alpha[i] || next.beta[i] != cfg.beta[i]))
        };
        let mut evaluate = |next: Configuration| -> Result<Option<Better>> {
            let Ok(prob) = Problem::new(robot, &next) else { return Ok(None) };
            let guess = eq.sensitivity.predict(&eq.start, (&cfg, loads), (&next, loads));
            let cand = reach.solver.solve(&prob, loads, &guess)?;
            solves += 1;
            let jump = crate::math::max_abs_diff(&cand.equilibrium.tip_angles, &guess.tip_angles);
            if !acceptable(reach, &cand) || jump > BRANCH_JUMP {
                refused_by_margin |= cand.equilibrium.convergence.converged;
                return Ok(None);
            }
            let (r2, j2) = residual(&cand, target);
            Ok((r2.norm_squared() < r.norm_squared()).then_some((next, cand, r2, j2)))
        };
        let lambda0 = lambda;
        let mut better = None;
        'phases: for &hold in phases {
            // Nielsen's schedule: each refusal multiplies the damping by a factor that doubles,
            // so a step refused at a small damping still shrinks to a tiny one within the tries.
            let mut grow = 4.0;
            lambda = lambda0;
            for _ in 0..TRIES {
                if let Some(next) = propose(hold, lambda) {
                    if let Some(b) = evaluate(next)? {
                        better = Some(b);
                        break 'phases;
                    }
                }
                if lambda >= LAMBDA_MAX {
                    break;
                }
                lambda = (lambda * grow).min(LAMBDA_MAX);
                grow *= 2.0;
            }
        }
        let Some(b) = better else {
            stalled = true;
            break;
        };
        (cfg, eq, r, jac) = b;
        lambda = (lambda / 3.0).max(LAMBDA_MIN);
    }
    let (error, direction_error, done) = reached(reach, &eq, target);
    let unreached = (!done).then(|| unreached::classify(robot, limits, &cfg.beta, &r, &jac, refused_by_margin));
    let margin = eq.equilibrium.stability.min_measure;
    Ok(Some(Reached {
        configuration: cfg,
        equilibrium: eq,
        error,
        direction_error,
        margin,
        unreached,
        iterations,
        solves,
        stalled,
    }))
}
