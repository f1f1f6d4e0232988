//! The loop's measured state and its hold: a configuration sent by a client re-syncs the
//! solver, and with no pose goal since the start or that configuration the arm holds still
//! (published without a solve) unless an obstacle comes within the environment term's reach.

use cik_engine::SetConfigurationError;
use cik_rt::monotonic_ns;
use cik_schemas::{Goal, Solution, SolutionFlags};

use crate::daemon::Daemon;

impl Daemon {
    /// Moves the solver to the configuration sample `c` and holds it: the held goals become
    /// the tip poses there. Whether it was accepted; a refused one (wrong length, not finite,
    /// outside the limits) is counted in `goals_rejected` and changes nothing.
    /// Allocation-free.
    pub(crate) fn resync(&mut self, c: &Goal) -> bool {
        match self.apply_configuration(c.q()) {
            Ok(()) => true,
            Err(_) => {
                self.stats.wire.goals_rejected += 1;
                false
            }
        }
    }

    /// Sets the solver's configuration to `q` and holds it.
    ///
    /// # Errors
    /// The solver's [`SetConfigurationError`]; then nothing changes.
    pub(crate) fn apply_configuration(&mut self, q: &[f64]) -> Result<(), SetConfigurationError> {
        self.solver.set_configuration(q)?;
        self.q.copy_from_slice(q);
        self.q_prev.copy_from_slice(q);
        self.hold();
        // The next solve's time step counts from the moment the arm was measured here.
        self.last_solve_ns = monotonic_ns();
        Ok(())
    }

    /// Holds the current configuration: the held goals are its tip poses, and no pursuit is
    /// under way.
    pub(crate) fn hold(&mut self) {
        self.solver.hold_goals(&mut self.goals);
        self.holding = true;
        self.pursuing = false;
    }

    /// Publishes the held configuration without solving, with `flags` and `HELD`: the tips
    /// are at their held goals, and no obstacle is within the scene's margin.
    pub(crate) fn publish_held(&mut self, flags: u32) {
        let solution = Solution {
            goal_seq: self.answered_seq,
            goal_client_id: self.answered_client,
            cycle: self.cycle,
            goal_read_ns: self.goal_read_ns,
            dof: self.q.len() as u32,
            flags: SolutionFlags(flags | SolutionFlags::HELD),
            ..Solution::default()
        };
        self.publish(solution);
    }
}
