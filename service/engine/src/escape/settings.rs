//! `EscapeSettings`: the detector's window, the planner's bounds and the follower's pull,
//! validated before use.

/// Settings of the escape mechanism. Build with `Default` and adjust; [`validate`] before use.
///
/// [`validate`]: EscapeSettings::validate
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EscapeSettings {
    /// Length of the detector's window (s of solve time steps).
    pub window_s: f64,
    /// A dead end needs the tip farther than this from its goal (m) throughout the window.
    pub min_error_m: f64,
    /// ... and the arm's progress toward the goal over the window below `min_progress` times
    /// the error at its start (see [`DeadEndDetector`](super::DeadEndDetector)).
    pub min_progress: f64,
    /// ... and the goal's recent turning (weighted as the error's rotation, remembered over
    /// `goal_turn_memory_s`) below `max_goal_turn` times that error: a tool being turned is
    /// followed through its turn, not planned for (> 0; large switches it off).
    pub max_goal_turn: f64,
    /// How long the goal's turning is remembered (s: the time constant of its fading sum):
    /// a goal turned out and back is still being followed at its reversal. Longer delays the
    /// plans for a goal that turned on its way into a cell (at 1 s Sawyer's shelf cell lost
    /// 5 of 60 picks).
    pub goal_turn_memory_s: f64,
    /// ... and a collision term active in at least this fraction of the window's solves.
    pub active_fraction: f64,
    /// A collision term counts as active when the solve is `blocked`, or a link is this close
    /// to an obstacle (m).
    pub active_distance_m: f64,
    /// A joint within this share of its range of a limit holds the arm as an active
    /// collision term does (at 0.02 the joint-limit term's penalty is above 0.6, and the box
    /// bound stops the joint at the limit): a tip held off its goal there is a dead end too,
    /// which another branch of the arm's inverse kinematics can leave. 0 watches collision
    /// terms only (0 to 0.5).
    pub limit_hold_fraction: f64,
    /// Clearance the planned path keeps from obstacles (m), beyond their padding.
    pub margin_m: f64,
    /// Joint-space resolution of the segment checks (rad).
    pub edge_step_rad: f64,
    /// Largest step of an RRT extension (rad).
    pub rrt_step_rad: f64,
    /// Most tree nodes (both trees) per plan.
    pub max_nodes: usize,
    /// Longest a plan may take (s of wall time, on the planning thread).
    pub max_plan_time_s: f64,
    /// IK restarts for the goal configuration.
    pub ik_attempts: usize,
    /// IK position tolerance (m).
    pub ik_tolerance_m: f64,
    /// IK orientation tolerance (rad).
    pub ik_tolerance_rad: f64,
    /// Most waypoints a followed path may have.
    pub max_waypoints: usize,
    /// How far the sub-goal runs ahead of the arm along the path (rad, joint space).
    pub lookahead_rad: f64,
    /// The sub-goal's pace along the path: the fraction of its velocity limit the fastest
    /// joint may need to keep up (the rest is the solver's room to come back onto the path).
    pub follow_speed: f64,
    /// Weight of the joint attraction while following.
    pub attraction_weight: f64,
    /// Weight of the joint attraction to the path's last configuration once it is reached
    /// (phase `Arrived`). Stronger than while following: among obstacles the environment term
    /// holds the arm off that configuration (which keeps the planner's margin), and with the
    /// following weight the tip stays about a centimetre short of a pick pose in a shelf or a
    /// box (`cik-bench escape`).
    pub arrived_attraction_weight: f64,
    /// At the path's end, once the tip is this close to the goal (m), the plain goal takes
    /// over (with the end configuration's attraction kept until a goal moves this far).
    pub hand_back_m: f64,
    /// A followed path whose sub-goal has not advanced for this long (s) is replanned.
    pub stall_s: f64,
    /// After a failed plan, wait this long (s) before detecting again.
    pub retry_after_s: f64,
    /// A goal that moves farther than this (m) from the one planned for is planned for again
    /// (from where the arm is, while a path is followed), and ends the error floor left by a
    /// completed escape.
    pub goal_moved_m: f64,
    /// While a path is followed, its rest is checked against the live obstacles this often
    /// (s), and replanned if blocked.
    pub check_period_s: f64,
}

impl Default for EscapeSettings {
    fn default() -> Self {
        Self {
            window_s: 0.25,
            min_error_m: 0.01,
            min_progress: 0.05,
            max_goal_turn: 0.25,
            goal_turn_memory_s: 0.3,
            active_fraction: 0.8,
            active_distance_m: 0.05,
            limit_hold_fraction: 0.02,
            margin_m: 0.03,
            edge_step_rad: 0.02,
            rrt_step_rad: 0.15,
            max_nodes: 20_000,
            max_plan_time_s: 2.0,
            ik_attempts: 80,
            ik_tolerance_m: 1e-3,
            ik_tolerance_rad: 1e-2,
            max_waypoints: 256,
            lookahead_rad: 0.15,
            follow_speed: 0.9,
            attraction_weight: 40.0,
            arrived_attraction_weight: 400.0,
            hand_back_m: 0.02,
            stall_s: 0.5,
            retry_after_s: 1.0,
            goal_moved_m: 0.05,
            check_period_s: 0.1,
        }
    }
}

/// A setting out of its range, named by its field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("escape setting `{0}` is out of range (finite and positive; fractions in (0, 1])")]
pub struct EscapeSettingsError(pub &'static str);

impl EscapeSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`EscapeSettingsError`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), EscapeSettingsError> {
        let positive = [
            ("window_s", self.window_s),
            ("min_error_m", self.min_error_m),
            ("max_goal_turn", self.max_goal_turn),
            ("goal_turn_memory_s", self.goal_turn_memory_s),
            ("active_distance_m", self.active_distance_m),
            ("edge_step_rad", self.edge_step_rad),
            ("rrt_step_rad", self.rrt_step_rad),
            ("max_plan_time_s", self.max_plan_time_s),
            ("ik_tolerance_m", self.ik_tolerance_m),
            ("ik_tolerance_rad", self.ik_tolerance_rad),
            ("lookahead_rad", self.lookahead_rad),
            ("attraction_weight", self.attraction_weight),
            ("arrived_attraction_weight", self.arrived_attraction_weight),
            ("hand_back_m", self.hand_back_m),
            ("stall_s", self.stall_s),
            ("retry_after_s", self.retry_after_s),
            ("goal_moved_m", self.goal_moved_m),
            ("check_period_s", self.check_period_s),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(EscapeSettingsError(name));
            }
        }
        if !(self.limit_hold_fraction >= 0.0 && self.limit_hold_fraction < 0.5) {
            return Err(EscapeSettingsError("limit_hold_fraction"));
        }
        if !(self.margin_m.is_finite() && self.margin_m >= 0.0) {
            return Err(EscapeSettingsError("margin_m"));
        }
        for (name, v) in [
            ("min_progress", self.min_progress),
            ("active_fraction", self.active_fraction),
            ("follow_speed", self.follow_speed),
        ] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(EscapeSettingsError(name));
            }
        }
        for (name, v) in [
            ("max_nodes", self.max_nodes),
            ("ik_attempts", self.ik_attempts),
        ] {
            if v == 0 {
                return Err(EscapeSettingsError(name));
            }
        }
        if self.max_waypoints < 2 {
            return Err(EscapeSettingsError("max_waypoints"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_a_bad_field_is_named() {
        assert_eq!(EscapeSettings::default().validate(), Ok(()));
        let s = EscapeSettings {
            min_progress: 1.5,
            ..EscapeSettings::default()
        };
        assert_eq!(s.validate(), Err(EscapeSettingsError("min_progress")));
        let s = EscapeSettings {
            window_s: f64::NAN,
            ..EscapeSettings::default()
        };
        assert_eq!(s.validate(), Err(EscapeSettingsError("window_s")));
        for bad in [-0.01, 0.5, f64::NAN] {
            let s = EscapeSettings {
                limit_hold_fraction: bad,
                ..EscapeSettings::default()
            };
            assert_eq!(
                s.validate(),
                Err(EscapeSettingsError("limit_hold_fraction"))
            );
        }
    }
}
