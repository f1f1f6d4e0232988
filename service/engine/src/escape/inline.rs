//! `InlineEscape`: the escape with its planner answered on the caller's thread, at once, for
//! simulations and benchmarks that step the solver instant by instant and want the same
//! motion on every machine (planning takes no simulated time). The service runs its planner
//! on a thread of its own instead.

use crate::escape::{
    Escape, EscapeCounts, EscapePhase, EscapeRequest, EscapeSettings, EscapeSettingsError,
    JointPath, PathCheck, Planner, PlanningWorld,
};
use crate::solver::{EeGoal, SolveError, SolveStatus, Solver};

/// The escape state machine and a planner it asks synchronously.
#[derive(Debug)]
pub struct InlineEscape {
    escape: Escape,
    planner: Planner,
    /// The path being followed, for the checks against moved obstacles.
    path: Option<JointPath>,
    /// The goals the solver is given (the caller's, or the path's sub-goals).
    sub_goals: Vec<EeGoal>,
}

impl InlineEscape {
    /// The escape for `solver` with `settings`, its planner seeded with `seed`.
    ///
    /// # Errors
    /// [`EscapeSettingsError`] naming a setting out of range.
    pub fn new(
        solver: &Solver,
        settings: EscapeSettings,
        seed: u64,
    ) -> Result<Self, EscapeSettingsError> {
        let escape = Escape::new(solver, settings)?;
        let planner = Planner::new(PlanningWorld::from_solver(solver, 0.0), settings, seed);
        Ok(Self {
            escape,
            planner,
            path: None,
            sub_goals: vec![EeGoal::HOLD_START; solver.model().chains().len()],
        })
    }

    /// The state machine (its phase, counts and error to the caller's goal).
    #[must_use]
    pub fn escape(&self) -> &Escape {
        &self.escape
    }

    /// Switches the escape on or off.
    pub fn set_enabled(&mut self, on: bool) {
        self.escape.set_enabled(on);
    }

    /// Counts since the start.
    #[must_use]
    pub fn counts(&self) -> EscapeCounts {
        self.escape.counts()
    }

    /// The phase.
    #[must_use]
    pub fn phase(&self) -> EscapePhase {
        self.escape.phase()
    }

    /// One instant: the solve for `goals` (or the followed path's sub-goals) into `out`, then
    /// whatever the state machine asks of the planner, answered against the solver's scene as
    /// it is now.
    ///
    /// # Errors
    /// As [`Solver::solve`].
    pub fn solve(
        &mut self,
        solver: &mut Solver,
        goals: &[EeGoal],
        out: &mut [f64],
    ) -> Result<SolveStatus, SolveError> {
        self.sub_goals.resize(goals.len(), EeGoal::HOLD_START);
        self.escape.prepare(solver, goals, &mut self.sub_goals);
        let status = solver.solve(&self.sub_goals, out)?;
        let dt_s = solver.settings().dt_s;
        let request = self.escape.observe(solver, &status, dt_s);
        if request != EscapeRequest::None {
            // Every request is answered against the scene as it is now.
            self.planner
                .world_mut()
                .set_obstacles(solver.scene().obstacles());
        }
        match request {
            EscapeRequest::None => {}
            EscapeRequest::Plan => {
                self.escape.planning_started();
                self.plan(solver);
            }
            EscapeRequest::Check => {
                self.escape.check_started();
                let next = self.escape.next_waypoint();
                let check = self.path.as_ref().map(|p| {
                    self.planner
                        .check(p, next, solver.current(), self.escape.goals())
                });
                match check {
                    Some(PathCheck::Clear) => self.escape.check_passed(),
                    Some(PathCheck::Shortcut(path)) => {
                        if self.escape.accept_path(path.as_flat()) {
                            self.path = Some(path);
                        }
                    }
                    Some(PathCheck::Blocked) | None => self.plan(solver),
                }
            }
            EscapeRequest::Retarget => {
                self.escape.retarget_started();
                match self.planner.retarget(solver.current(), self.escape.goals()) {
                    Some(path) => {
                        if self.escape.accept_retarget(path.as_flat()) {
                            self.path = Some(path);
                        }
                    }
                    None => self.escape.retarget_failed(),
                }
            }
        }
        Ok(status)
    }

    /// Plans from the solver's configuration, in the world the caller set.
    fn plan(&mut self, solver: &Solver) {
        match self.planner.plan(solver.current(), self.escape.goals()) {
            Ok(path) => {
                if self.escape.accept_path(path.as_flat()) {
                    self.path = Some(path);
                }
            }
            Err(_) => self.escape.plan_failed(),
        }
    }
}
