//! `DeadEndDetector`: the tip's error to its goal has stopped decreasing for a window of
//! solves while a collision term or a joint limit holds it back.

use super::EscapeSettings;

/// A window with more than this share of lagging solves is an arm on its way, not held.
const MAX_LAGGING_SHARE: f64 = 0.5;

/// Watches one solve after another for a dead end.
///
/// Definition: a window opens at a solve whose tip error `e0` (the largest over the chains,
/// to the goals as given) is above `min_error_m`. The window closes `window_s` of solve time
/// steps later; it is a dead end if, over the whole window,
/// - every solve's error stayed above `min_error_m` (the tip never reached the goal),
/// - at most half of its solves were `lagging` (a step cut by the velocity bound is the arm
///   moving as fast as it may, which is progress, not a dead end; but an arm chattering in
///   place against an obstacle, a step in three cut by the bound, is held: Sawyer's cage
///   cell left one 6.5 cm off its pick pose that way, never planned for, while every
///   lagging solve restarted the window),
/// - a collision term or a joint limit held the arm in at least `active_fraction` of the
///   solves (the solve was `blocked`, a link was within `active_distance_m` of an obstacle,
///   or a joint was at its limit: the caller says which), and
/// - the goal's turning (its rotation, weighted as in the error) is below `max_goal_turn e0`,
///   both summed over the window and summed with a memory that fades over
///   `goal_turn_memory_s` (`turn(t) e^(-(now - t) / memory)`): a tool turned in place, held
///   back by an obstacle beside the arm, is being followed through the turn; a plan would be
///   for an orientation gone by the time the arm got there (the paper's Isolated Rotations).
///   The memory spans the turn's slow ends: a goal turned out and back pauses at its
///   reversal, and a window over the pause alone saw too little turning to tell it from a
///   held goal. Once the goal has stopped turning for a while, a window can close as a dead
///   end. The goal's travel does not count:
///   a goal that runs on behind a wall is the dead end this is for (Experiment 2), and
///   delaying its plan until the goal settles loses runs, and
/// - the arm's progress summed over the window is below `min_progress e0`. A solve's progress
///   is how far it brought the tip toward the goal of that solve: the error from the tip
///   before the solve to the goal, less the error after it. The goal's own motion does not
///   count, so an arm that follows a moving goal at a steady lag, or slides slowly round an
///   edge toward it, progresses; an arm held in place does not, wherever its goal goes.
///
/// Any other close starts a new window at that solve. In free space, away from the joint
/// limits, nothing holds the arm, so it never fires. Allocation-free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadEndDetector {
    settings: EscapeSettings,
    /// Error at the window's opening (m), or `None` while no window is open.
    start_error_m: Option<f64>,
    elapsed_s: f64,
    solves: u32,
    active: u32,
    /// Solves of the window whose step the velocity bound cut.
    lagging: u32,
    /// Progress summed over the window (m).
    progress_m: f64,
    /// The goal's turning summed over the window (m, at the error's weight per rad).
    goal_turn_m: f64,
    /// The same with its fading memory, kept across windows and resets: the goal's motion
    /// does not depend on the arm's.
    recent_turn_m: f64,
}

impl DeadEndDetector {
    /// A detector with no window open.
    #[must_use]
    pub fn new(settings: EscapeSettings) -> Self {
        Self {
            settings,
            start_error_m: None,
            elapsed_s: 0.0,
            solves: 0,
            active: 0,
            lagging: 0,
            progress_m: 0.0,
            goal_turn_m: 0.0,
            recent_turn_m: 0.0,
        }
    }

    /// Whether a window is open: the last solve could be part of a dead end, so its closing
    /// needs more solves (an event-driven caller keeps solving while it is open).
    #[must_use]
    pub fn is_open(&self) -> bool {
        self.start_error_m.is_some()
    }

    /// Forgets the open window (after a goal change the caller cares about, or an escape).
    pub fn reset(&mut self) {
        self.start_error_m = None;
        self.elapsed_s = 0.0;
        self.solves = 0;
        self.active = 0;
        self.lagging = 0;
        self.progress_m = 0.0;
        self.goal_turn_m = 0.0;
    }

    /// Takes one solve: its time step `dt_s`, its tip error (m), its progress toward the goal
    /// (m: the error from the tip before the solve to this solve's goal, less `error_m`), the
    /// goal's turn since the solve before (m, weighted as the error's rotation), whether it
    /// lagged, and whether a collision term or joint limit held the arm. Returns `true` when
    /// a window closes as a dead end.
    pub fn observe(
        &mut self,
        dt_s: f64,
        error_m: f64,
        progress_m: f64,
        goal_turn_m: f64,
        lagging: bool,
        collision: bool,
    ) -> bool {
        let s = &self.settings;
        if dt_s.is_finite() && goal_turn_m.is_finite() {
            self.recent_turn_m = self.recent_turn_m * (-dt_s.max(0.0) / s.goal_turn_memory_s).exp()
                + goal_turn_m.max(0.0);
        }
        if error_m.is_nan() || error_m <= s.min_error_m || !dt_s.is_finite() {
            self.reset();
            return false;
        }
        let Some(e0) = self.start_error_m else {
            self.open(error_m, collision, lagging);
            return false;
        };
        self.elapsed_s += dt_s.max(0.0);
        self.solves += 1;
        self.active += u32::from(collision);
        self.lagging += u32::from(lagging);
        if progress_m.is_finite() {
            self.progress_m += progress_m;
        }
        if goal_turn_m.is_finite() {
            self.goal_turn_m += goal_turn_m.max(0.0);
        }
        if self.elapsed_s < s.window_s {
            return false;
        }
        let active = f64::from(self.active) >= s.active_fraction * f64::from(self.solves);
        let moving = f64::from(self.lagging) > MAX_LAGGING_SHARE * f64::from(self.solves);
        let turned_m = self.goal_turn_m.max(self.recent_turn_m);
        let stuck = self.progress_m < s.min_progress * e0 && turned_m < s.max_goal_turn * e0;
        // The next window opens here.
        self.open(error_m, collision, lagging);
        active && stuck && !moving
    }

    /// Opens a window at a solve with this error, collision activity and lag.
    fn open(&mut self, error_m: f64, collision: bool, lagging: bool) {
        self.start_error_m = Some(error_m);
        self.elapsed_s = 0.0;
        self.solves = 1;
        self.active = u32::from(collision);
        self.lagging = u32::from(lagging);
        self.progress_m = 0.0;
        self.goal_turn_m = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn detector() -> DeadEndDetector {
        DeadEndDetector::new(EscapeSettings::default())
    }

    #[test]
    fn fires_on_a_held_error_with_a_collision_term_active() {
        let mut d = detector();
        let fired = (0..400)
            .map(|_| d.observe(0.001, 0.2, 0.0, 0.0, false, true))
            .filter(|f| *f);
        // One per window of 0.25 s.
        assert_eq!(fired.count(), 1);
    }

    #[test]
    fn a_steady_lag_behind_a_moving_goal_is_progress_a_held_tip_is_not() {
        // The error stays at 0.2 m; the tip closes 0.16 mm a solve on a goal that runs away as
        // fast (20 % of the error a window, twice the threshold).
        let mut d = detector();
        assert!((0..2000).all(|_| !d.observe(0.001, 0.2, 1.6e-4, 0.0, false, true)));
        // The same error with the goal running away and the tip held.
        let mut d = detector();
        assert!((0..2000).any(|_| d.observe(0.001, 0.2, 0.0, 0.0, false, true)));
        // A tip that backs off a little each solve does not progress either.
        let mut d = detector();
        assert!((0..2000).any(|_| d.observe(0.001, 0.2, -1e-5, 0.0, false, true)));
    }

    #[test]
    fn a_held_tip_behind_a_fast_goal_is_chasing_it_until_the_goal_slows() {
        // The goal turns 0.3 of the error a window (0.24 mm a solve at 0.2 m), the tip held:
        // not yet a dead end; the same turn at a tenth of that pace, and it is (once the
        // faster turning has faded from memory).
        let mut d = detector();
        assert!((0..2000).all(|_| !d.observe(0.001, 0.2, 0.0, 2.4e-4, false, true)));
        assert!((0..4000).any(|_| d.observe(0.001, 0.2, 0.0, 2.4e-5, false, true)));
    }

    #[test]
    fn a_goal_turned_out_and_back_is_followed_through_its_reversal() {
        // Isolated Rotations: 90 degrees out in 1 s and back (smoothstep), the tip held 8 cm
        // off by spheres. A window over the reversal alone sees under 0.15 rad of turning
        // (0.015 m, below a quarter of the error); the memory of the turn spans it.
        let angle = |t: f64| {
            let u = 1.0 - (t % 2.0 - 1.0).abs();
            std::f64::consts::FRAC_PI_2 * u * u * (3.0 - 2.0 * u)
        };
        let mut d = detector();
        let dt = 0.01;
        // From 0.13 s in: the windows (0.25 s each) are then centred on the reversals.
        assert!((13..813).all(|k| {
            let t = f64::from(k) * dt;
            let turn_m = 0.1 * (angle(t) - angle(t - dt)).abs();
            !d.observe(dt, 0.08, 0.0, turn_m, false, true)
        }));
        // Once the goal stops, the held tip is a dead end.
        assert!((0..100).any(|_| d.observe(dt, 0.08, 0.0, 0.0, false, true)));
    }

    #[test]
    fn never_fires_without_a_collision_term_or_with_progress_or_lag() {
        let mut d = detector();
        assert!((0..2000).all(|_| !d.observe(0.001, 0.2, 0.0, 0.0, false, false)));
        // The error falls 20 % a window: progress.
        let mut d = detector();
        assert!((0..2000).all(|k| {
            let e = 0.2 * 0.999_f64.powi(k);
            !d.observe(0.001, e, e / 0.999 - e, 0.0, false, true)
        }));
        let mut d = detector();
        assert!((0..2000).all(|_| !d.observe(0.001, 0.2, 0.0, 0.0, true, true)));
        // At the goal.
        let mut d = detector();
        assert!((0..2000).all(|_| !d.observe(0.001, 0.005, 0.0, 0.0, false, true)));
    }

    #[test]
    fn an_arm_chattering_in_place_is_held_an_arm_mostly_at_its_speed_limit_is_not() {
        // Sawyer's cage: three solves in a cycle against the bars, one of them cut by the
        // velocity bound, the tip 6.5 cm off and going nowhere.
        let mut d = detector();
        assert!((0..2000).any(|k| d.observe(0.01, 0.065, 0.0, 0.0, k % 3 == 2, true)));
        // Two solves in three at the bound: on its way.
        let mut d = detector();
        assert!((0..2000).all(|k| !d.observe(0.01, 0.065, 0.0, 0.0, k % 3 != 2, true)));
    }
}
