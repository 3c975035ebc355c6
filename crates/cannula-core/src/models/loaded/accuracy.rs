//! Choosing the integration step of the loaded model from a tip accuracy in metres under the
//! loads: the unloaded model's step ladder (`bending_torsion::accuracy`) with loaded solves. A
//! load changes the shape the steps must follow, so the unloaded choice can miss the accuracy
//! under load (the `tip-load` scene's 0.3 N and weights on 27 grid rows: up to 4.7e-9 m at the
//! 8.9 mm step chosen for 1e-9 m without them; 2.8e-10 m at the 5.3 mm chosen with them).

use super::continuation::LoadedSweeper;
use super::loads::Loads;
use super::solver::LoadedStart;
use crate::error::Result;
use crate::models::bending_torsion::{ShootingSolver, StepChoice, MIN_STEP};
use crate::problem::Problem;
use crate::robot::{Configuration, Robot};

impl LoadedSweeper {
    /// The step (of this sweeper's solver, with its integrator) whose loaded tip under `loads`
    /// lies within `accuracy` \[m\] of the converged answer at `prob`'s configuration, by the
    /// step ladder; the rungs are solved from the stable loaded start at a fine step
    /// ([`LoadedSweeper::start`]), each from the one before. An error where there is no stable
    /// start.
    pub fn for_accuracy(&self, prob: &Problem, loads: &Loads, accuracy: f64) -> Result<StepChoice> {
        self.for_accuracy_above(prob, loads, accuracy, MIN_STEP)
    }

    /// [`Self::for_accuracy`] with steps no finer than `floor` \[m\] (unreached below it).
    pub fn for_accuracy_above(&self, prob: &Problem, loads: &Loads, accuracy: f64, floor: f64) -> Result<StepChoice> {
        let shooting = self.solver.shooting;
        let fine = ShootingSolver { max_step: prob.layout.length() / 64.0, ..shooting };
        let mut start: LoadedStart = self.with_solver(fine).start(prob.robot, prob.cfg, loads)?.start;
        Ok(shooting.ladder(prob, accuracy, floor, |rung| {
            let solver = super::LoadedSolver { shooting: rung, ..self.solver };
            let e = solver.solve(prob, loads, &start).ok()?;
            let ok = e.equilibrium.convergence.converged;
            if ok {
                start = e.start.clone();
            }
            ok.then(|| e.equilibrium.shape.tip_position())
        }))
    }

    /// [`Self::for_accuracy`] over a list of configurations, the finest of the steps at up to
    /// eight of them, and, of RK4, RK6 and RK8, the one with less work per pass (the rule of
    /// [`ShootingSolver::for_accuracy_any_on`]).
    pub fn for_accuracy_any_on(
        &self,
        robot: &Robot,
        cfgs: &[Configuration],
        loads: &Loads,
        accuracy: f64,
    ) -> Result<StepChoice> {
        self.solver.shooting.any_integrator(robot, cfgs, |shooting, floor| {
            let sweeper = self.with_solver(shooting);
            shooting.finest_on(robot, cfgs, |p| sweeper.for_accuracy_above(p, loads, accuracy, floor))
        })
    }
}
