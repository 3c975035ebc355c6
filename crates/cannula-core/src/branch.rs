//! Following a branch of stable equilibria: the one decision shared by lists of configurations,
//! sweeps and calibration. Warm-start Newton from a prediction; the result continues the branch
//! if it converged, is stable and lies within `branch_jump` of the prediction. Otherwise the branch
//! has ended (a fold) or the start fell into another basin, and the caller decides: locate the
//! fold (sweeps), run the full search (lists), try another guess (calibration).

use crate::equilibrium::{Convergence, Equilibrium, Stability};
use crate::math::max_abs_diff;
use crate::models::bending_torsion::{predict_from, Problem, ShootingSolver};
use crate::robot::Configuration;

/// The one acceptance rule of branch following: converged, stable, and the tip angles within
/// `branch_jump` \[rad\] (max-norm) of the guess they were corrected from.
pub fn continues(
    convergence: &Convergence,
    stability: &Stability,
    tips: &[f64],
    guess: &[f64],
    branch_jump: f64,
) -> bool {
    convergence.converged && stability.stable && max_abs_diff(tips, guess) <= branch_jump
}

/// The outcome of one warm start.
#[derive(Debug, Clone, PartialEq)]
pub enum Followed {
    /// Converged, stable and near the prediction: the same branch.
    Continued(Equilibrium),
    /// Not on the branch: the corrected attempt, for the caller to report or discard.
    Ended(Equilibrium),
}

impl Followed {
    /// The continued equilibrium, if the branch continued.
    pub fn continued(self) -> Option<Equilibrium> {
        match self {
            Followed::Continued(e) => Some(e),
            Followed::Ended(_) => None,
        }
    }
}

/// Branch following with the shooting solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Follower {
    /// The solver.
    pub solver: ShootingSolver,
    /// Largest accepted distance between the guess and the corrected tip angles \[rad\]
    /// (`f64::INFINITY`: any converged stable root near the guess).
    pub branch_jump: f64,
}

impl Follower {
    /// Corrects `guess` (tip angles \[rad\]) at `prob`'s configuration.
    pub fn correct(&self, prob: &Problem, guess: &[f64]) -> Followed {
        let eq = self.solver.solve_from(prob, guess);
        if continues(&eq.convergence, &eq.stability, &eq.tip_angles, guess, self.branch_jump) {
            Followed::Continued(eq)
        } else {
            Followed::Ended(eq)
        }
    }

    /// Continues equilibrium `from` at `from_cfg` to `prob`'s configuration: the first-order
    /// predictor ([`predict_from`]), then [`Self::correct`].
    pub fn follow(&self, prob: &Problem, from_cfg: &Configuration, from: &Equilibrium) -> Followed {
        self.correct(prob, &predict_from(from, from_cfg, prob.cfg))
    }
}
