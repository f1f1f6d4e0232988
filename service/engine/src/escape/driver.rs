//! `Escape`: the solver side of the escape mechanism. It watches each solve for a dead end,
//! asks for a plan, and follows a planned joint path through the solver's joint attraction
//! and tip sub-goals until the plain goal can take over. Allocation-free after `new`.

use glam::{DMat3, DQuat, DVec3};

use super::{DeadEndDetector, EscapeSettings, EscapeSettingsError};
use crate::optimizer::BoxOptimizer;
use crate::robot::{Kinematics, RobotModel};
use crate::solver::{EeGoal, SolveStatus, Solver};

/// Where the escape mechanism stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EscapePhase {
    /// Switched off: the plain per-instant solver.
    Off,
    /// Watching for a dead end.
    #[default]
    Idle,
    /// A dead end was found; a plan is being computed (the plain solver runs meanwhile).
    Planning,
    /// A planned path is being followed.
    Following,
    /// The path's end is reached: the plain goals are solved for, with the joint attraction
    /// to the path's last configuration kept (it reaches the goals, so the two agree; with
    /// `arrived_attraction_weight`) until a goal moves more than `hand_back_m` from where it
    /// was planned for. Among obstacles (one within the environment term's reach), a goal
    /// that moves half that far has its configuration found again from the arm's
    /// ([`EscapeRequest::Retarget`]), and the attraction's target moves to it (no faster than
    /// a followed sub-goal): the plain solve alone would stop short of a pose beside an
    /// obstacle, and handing back there only to detect a dead end again left the arm
    /// centimetres off for a detector's window each time (Experiment 2's goal, moving on
    /// under the table). The detector watches meanwhile: an arm held off a goal that moved a
    /// little since the plan (by an obstacle, or by that very attraction) is a dead end,
    /// planned again for the goal as it is now.
    Arrived,
    /// The last plan failed; detection resumes after `retry_after_s`.
    Failed,
}

/// What the caller should do after a solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EscapeRequest {
    /// Nothing.
    None,
    /// Plan a way out from the current configuration to the goals ([`Escape::goals`]); call
    /// [`Escape::planning_started`] once the request is on its way.
    Plan,
    /// Check the rest of the followed path against the live obstacles (from the current
    /// configuration to waypoint [`Escape::next_waypoint`]), and replan if it is blocked.
    Check,
    /// The goal moved on a little since the arm arrived at the path's end, among obstacles:
    /// find the goals' configuration on the arm's branch from the current configuration
    /// ([`Planner::retarget`](super::Planner::retarget)) and give it to
    /// [`Escape::accept_retarget`] (or call [`Escape::retarget_failed`]); call
    /// [`Escape::retarget_started`] once the request is on its way.
    Retarget,
}

/// Counts since creation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EscapeCounts {
    /// Dead ends detected.
    pub dead_ends: u64,
    /// Paths accepted for following (replans included).
    pub plans: u64,
    /// Plans that found no way out.
    pub failures: u64,
    /// Paths replaced while followed (stalled, or blocked by a moved obstacle).
    pub replans: u64,
    /// Paths followed to their end and handed back to the plain goal.
    pub completed: u64,
    /// Goal configurations found again after an arrival, for a goal that moved on a little.
    pub retargets: u64,
}

/// The escape state machine. See the module docs of `escape` for the protocol.
#[derive(Debug, Clone)]
pub struct Escape {
    settings: EscapeSettings,
    enabled: bool,
    phase: EscapePhase,
    detector: DeadEndDetector,
    /// Goals of the last `prepare`, resolved to the base frame.
    goals: Vec<(DVec3, DMat3)>,
    /// Goals the followed path was planned for.
    planned_for: Vec<(DVec3, DMat3)>,
    dof: usize,
    /// Waypoints, flat, and the arc length (rad) at each.
    path: Vec<f64>,
    arc: Vec<f64>,
    waypoints: usize,
    /// Progress of the sub-goal along the path (rad of arc length).
    s: f64,
    /// Arc length of the arm's projection onto the path (rad).
    s_arm: f64,
    s_observed: f64,
    stalled_s: f64,
    since_check_s: f64,
    since_failed_s: f64,
    /// A plan (or replan) is on its way.
    awaiting: bool,
    sub: Vec<f64>,
    kin: Kinematics,
    counts: EscapeCounts,
    /// Largest tip error to the caller's goals at the last observed solve (m).
    goal_error_m: f64,
    /// Tip positions (base frame) after the last observed solve, for the progress of the
    /// next; `have_tips` once they are set.
    tips: Vec<(DVec3, DQuat)>,
    /// The goals at the last observed solve, for the goal's own turn since.
    last_goals: Vec<DQuat>,
    have_tips: bool,
    /// Error floor (m) after a completed escape: the error the arm was held at, as close to
    /// the goal as it can come (a goal pose out of reach or beside an obstacle keeps an
    /// error). The detector watches only the error above it; the floor falls with the error,
    /// and goes when the goal moves `goal_moved_m` from the goal escaped to.
    floor_m: f64,
    /// The goal moved `goal_moved_m` from the one the followed path was planned for: plan
    /// again from where the arm is.
    retarget: bool,
    /// Time (s) since the escape began following (replans included).
    following_s: f64,
}

/// Weight of the tip's rotation error in the pose error the detector watches (m per rad).
const ROTATION_M_PER_RAD: f64 = 0.1;

/// A joint at its limit counts as holding the arm only while the tip is farther than this
/// from its goal (m): near the goal, a joint limit is the arm's reach, which the solver's
/// compromise already meets (a few centimetres short on iiwa7's Around Table, where an
/// escape only adds jerk); far from it, another branch of the IK is needed.
const LIMIT_HOLD_MIN_ERROR_M: f64 = 0.05;

/// Whether a joint with finite limits is within `fraction` of its range of either limit at
/// `q` (see `EscapeSettings::limit_hold_fraction`).
fn at_joint_limit(model: &RobotModel, q: &[f64], fraction: f64) -> bool {
    model
        .joints()
        .iter()
        .zip(q)
        .any(|(j, &q)| j.limit_band(q, fraction).is_some())
}

/// After an arrival among obstacles, a goal that moves this share of `hand_back_m` from the
/// one planned for has its configuration found again (the attraction's target follows it;
/// the plain solve alone stops short of a pose beside an obstacle).
const RETARGET_SHARE: f64 = 0.5;

/// Segments of the path searched for the arm's projection, from the one it was on.
const PROJECT_SEGMENTS: usize = 4;

/// Time (s) over which the follower's look-ahead grows to its whole length (smoothstep).
const RAMP_S: f64 = 0.3;

impl Escape {
    /// The escape mechanism for `solver`'s robot, on.
    ///
    /// # Errors
    /// [`EscapeSettingsError`] naming a setting out of range.
    pub fn new<O: BoxOptimizer>(
        solver: &Solver<O>,
        settings: EscapeSettings,
    ) -> Result<Self, EscapeSettingsError> {
        settings.validate()?;
        let dof = solver.model().dof();
        let chains = solver.model().chains().len();
        let none = (DVec3::ZERO, DMat3::IDENTITY);
        Ok(Self {
            settings,
            enabled: true,
            phase: EscapePhase::Idle,
            detector: DeadEndDetector::new(settings),
            goals: vec![none; chains],
            planned_for: vec![none; chains],
            dof,
            path: vec![0.0; settings.max_waypoints * dof],
            arc: vec![0.0; settings.max_waypoints],
            waypoints: 0,
            s: 0.0,
            s_arm: 0.0,
            s_observed: 0.0,
            stalled_s: 0.0,
            since_check_s: 0.0,
            since_failed_s: 0.0,
            awaiting: false,
            sub: solver.current().to_vec(),
            kin: Kinematics::new(solver.model()),
            counts: EscapeCounts::default(),
            goal_error_m: f64::INFINITY,
            tips: vec![(DVec3::ZERO, DQuat::IDENTITY); chains],
            last_goals: vec![DQuat::IDENTITY; chains],
            have_tips: false,
            floor_m: 0.0,
            retarget: false,
            following_s: 0.0,
        })
    }

    /// The settings in use.
    #[must_use]
    pub fn settings(&self) -> &EscapeSettings {
        &self.settings
    }

    /// Switches the mechanism on or off; off ends any escape at once (the next `prepare`
    /// hands the plain goals to the solver).
    pub fn set_enabled(&mut self, on: bool) {
        if on == self.enabled {
            return;
        }
        self.enabled = on;
        self.end(if on {
            EscapePhase::Idle
        } else {
            EscapePhase::Off
        });
    }

    /// Whether the mechanism is on.
    #[must_use]
    pub fn enabled(&self) -> bool {
        self.enabled
    }

    /// Where it stands.
    #[must_use]
    pub fn phase(&self) -> EscapePhase {
        self.phase
    }

    /// Largest tip position error (m) to the caller's goals at the last observed solve (the
    /// solve's own status measures it to the goals it was given, sub-goals while following).
    #[must_use]
    pub fn goal_error_m(&self) -> f64 {
        self.goal_error_m
    }

    /// Whether the caller should keep solving although the arm may have settled: a plan is
    /// computed or followed, or the detector's window is open (a settled arm held back by
    /// an obstacle is exactly what it must see to its end).
    #[must_use]
    pub fn needs_solves(&self) -> bool {
        match self.phase {
            EscapePhase::Planning | EscapePhase::Following => true,
            EscapePhase::Idle | EscapePhase::Arrived => self.enabled && self.detector.is_open(),
            _ => false,
        }
    }

    /// Counts since creation.
    #[must_use]
    pub fn counts(&self) -> EscapeCounts {
        self.counts
    }

    /// The goals (base frame) of the last [`Escape::prepare`]: what a plan should reach.
    #[must_use]
    pub fn goals(&self) -> &[(DVec3, DMat3)] {
        &self.goals
    }

    /// Index of the first waypoint of the followed path still ahead of the sub-goal.
    #[must_use]
    pub fn next_waypoint(&self) -> usize {
        let n = self.waypoints.max(1);
        self.arc[..n]
            .iter()
            .position(|a| *a > self.s)
            .unwrap_or(n - 1)
    }

    /// Forgets any escape (after a configuration was set, say): back to watching.
    pub fn reset(&mut self) {
        self.have_tips = false;
        self.floor_m = 0.0;
        self.end(if self.enabled {
            EscapePhase::Idle
        } else {
            EscapePhase::Off
        });
    }

    fn end(&mut self, phase: EscapePhase) {
        self.phase = phase;
        self.waypoints = 0;
        self.awaiting = false;
        self.retarget = false;
        self.detector.reset();
        self.stalled_s = 0.0;
    }

    /// Whether a goal is farther than `tolerance_m` from the one planned for, its turn
    /// counted at `ROTATION_M_PER_RAD` (a goal that only turns has moved too: the path's
    /// end, and its attraction, are for the old orientation).
    fn moved_from_planned(&self, tolerance_m: f64) -> bool {
        self.goals
            .iter()
            .zip(&self.planned_for)
            .any(|((p, r), (q, s))| {
                let (a, b) = (
                    DQuat::from_mat3(r).normalize(),
                    DQuat::from_mat3(s).normalize(),
                );
                let turn = a.angle_between(b);
                (*p - *q).length() + ROTATION_M_PER_RAD * turn > tolerance_m
            })
    }

    fn waypoint(&self, i: usize) -> &[f64] {
        &self.path[i * self.dof..(i + 1) * self.dof]
    }

    /// The segment (its first waypoint's index) that arc length `s` lies on.
    fn segment_at(&self, s: f64) -> usize {
        let last = self.waypoints - 1;
        self.arc[..=last]
            .iter()
            .rposition(|a| *a <= s)
            .unwrap_or(0)
            .min(last.saturating_sub(1))
    }

    /// Writes the point at arc length `s` into `self.sub`.
    fn point_at(&mut self, s: f64) {
        let last = self.waypoints - 1;
        let i = self.segment_at(s);
        let (a0, a1) = (self.arc[i], self.arc[(i + 1).min(last)]);
        let f = if a1 > a0 {
            ((s - a0) / (a1 - a0)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let (lo, hi) = (i * self.dof, (i + 1).min(last) * self.dof);
        for k in 0..self.dof {
            let (x, y) = (self.path[lo + k], self.path[hi + k]);
            self.sub[k] = x + (y - x) * f;
        }
    }

    /// The fastest the arc length may grow at `s` (rad/s) with every joint within its
    /// velocity limit on the segment there (`+inf` on a segment of no length).
    fn path_speed_limit(&self, model: &RobotModel, s: f64) -> f64 {
        let last = self.waypoints - 1;
        let i = self.segment_at(s);
        let len = self.arc[(i + 1).min(last)] - self.arc[i];
        if len <= 0.0 {
            return f64::INFINITY;
        }
        let (a, b) = (self.waypoint(i), self.waypoint((i + 1).min(last)));
        model
            .joints()
            .iter()
            .zip(a.iter().zip(b))
            .map(|(j, (x, y))| j.velocity_limit * len / (y - x).abs())
            .fold(f64::INFINITY, f64::min)
    }

    /// Moves `s_arm` on to the arc length of `q`'s nearest point on the path, searched over
    /// the few segments from `s_arm`'s on (it never moves back).
    fn project(&mut self, q: &[f64]) {
        let last = self.waypoints - 1;
        let i0 = self.segment_at(self.s_arm);
        let mut best = (f64::INFINITY, self.s_arm);
        for i in i0..(i0 + PROJECT_SEGMENTS).min(last) {
            let (a, b) = (self.waypoint(i), self.waypoint(i + 1));
            let (mut dot, mut len2) = (0.0, 0.0);
            for k in 0..self.dof {
                let d = b[k] - a[k];
                dot += (q[k] - a[k]) * d;
                len2 += d * d;
            }
            let t = if len2 > 0.0 {
                (dot / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let dist2: f64 = (0..self.dof)
                .map(|k| (a[k] + t * (b[k] - a[k]) - q[k]).powi(2))
                .sum();
            if dist2 < best.0 {
                best = (dist2, self.arc[i] + t * (self.arc[i + 1] - self.arc[i]));
            }
        }
        self.s_arm = self.s_arm.max(best.1);
    }

    /// Before a solve: takes the caller's `goals` and writes the goals the solver should
    /// solve for into `out` (the same goals, or the tip sub-goals of the followed path), and
    /// sets or clears the solver's joint attraction. `goals` and `out` have one entry per
    /// chain.
    pub fn prepare<O: BoxOptimizer>(
        &mut self,
        solver: &mut Solver<O>,
        goals: &[EeGoal],
        out: &mut [EeGoal],
    ) {
        for (c, g) in goals.iter().enumerate().take(self.goals.len()) {
            self.goals[c] = solver.resolve_goal(c, g);
        }
        // A followed path leads to a goal that is gone: a new one from here (asked by
        // `observe`). An arrived escape hands back once the goal moves on.
        if self.phase == EscapePhase::Following
            && self.moved_from_planned(self.settings.goal_moved_m)
        {
            self.retarget = true;
        }
        if self.phase == EscapePhase::Arrived && self.moved_from_planned(self.settings.hand_back_m)
        {
            self.end(EscapePhase::Idle);
        }
        if self.phase == EscapePhase::Arrived {
            out.copy_from_slice(goals);
            // The attraction's target moves to the path's end (a retarget moves that end) no
            // faster than a followed sub-goal would: a target that jumped would jerk the arm.
            let last = self.waypoints - 1;
            let dt_s = solver.settings().dt_s;
            for ((sub, end), joint) in self
                .sub
                .iter_mut()
                .zip(&self.path[last * self.dof..(last + 1) * self.dof])
                .zip(solver.model().joints())
            {
                let step = self.settings.follow_speed * dt_s * joint.velocity_limit;
                *sub += (end - *sub).clamp(-step, step);
            }
            let _ = solver.set_joint_attraction(&self.sub, self.settings.arrived_attraction_weight);
            return;
        }
        if self.phase != EscapePhase::Following || self.waypoints < 2 {
            out.copy_from_slice(goals);
            solver.clear_joint_attraction();
            return;
        }
        // The sub-goal runs ahead of the arm by up to the look-ahead.
        let end = self.arc[self.waypoints - 1];
        // The look-ahead grows from nothing over the first `RAMP_S` of a path: a sub-goal a
        // whole look-ahead away at once would start the arm at full speed in one instant.
        let ramp = (self.following_s / RAMP_S).clamp(0.0, 1.0);
        let lookahead_rad = self.settings.lookahead_rad * ramp * ramp * (3.0 - 2.0 * ramp);
        // The sub-goal is the look-ahead beyond the arm's projection onto the path, so it
        // moves on as smoothly as the arm does (never back).
        self.project(solver.current());
        // ... and advances no faster than the arm can follow with every joint inside
        // `follow_speed` of its velocity limit: a sub-goal that runs away makes the solver
        // saturate some joints and bend the others toward the sub-goal's tip pose, off the
        // path and into what the path was planned around (the arm's own links, seen on the
        // ur5's forearm and tool flange in `cik-bench escape`'s box cell).
        let step_rad = self.settings.follow_speed
            * solver.settings().dt_s
            * self.path_speed_limit(solver.model(), self.s);
        let ahead = (self.s_arm + lookahead_rad).min(self.s + step_rad);
        self.s = self.s.max(ahead.min(end));
        self.point_at(self.s);
        let _ = solver.set_joint_attraction(&self.sub, self.settings.attraction_weight);
        let _ = self.kin.update(solver.model(), &self.sub);
        for (o, chain) in out.iter_mut().zip(solver.model().chains()) {
            let pose = self.kin.link_pose(chain.tip);
            *o = EeGoal::absolute(pose.translation, DQuat::from_mat3(&pose.rotation));
        }
        if self.s >= end {
            // At the path's end the sub-goal is the planned goal configuration; the plain
            // goals take over from it (the same pose within the IK's tolerance).
            out.copy_from_slice(goals);
        }
    }

    /// After a solve with time step `dt_s` and status `status`: updates the detector and the
    /// follower, and says what the caller should do.
    pub fn observe<O: BoxOptimizer>(
        &mut self,
        solver: &Solver<O>,
        status: &SolveStatus,
        dt_s: f64,
    ) -> EscapeRequest {
        // Error to the caller's goals (the status measures it to the sub-goals); the pose
        // error the detector watches (position plus rotation at `ROTATION_M_PER_RAD`), and
        // the progress: the same from the tips before the solve, less it. A goal that turns
        // while the arm turns after it is progress too.
        // And the goal's own turn since the last solve, weighted as the error's rotation.
        let kin = solver.objective().kinematics();
        let (mut error_m, mut pose_m, mut before_m) = (0.0f64, 0.0f64, 0.0f64);
        let mut goal_turn_m = 0.0f64;
        for (((chain, (p, r)), tip), last) in solver
            .model()
            .chains()
            .iter()
            .zip(&self.goals)
            .zip(&mut self.tips)
            .zip(&mut self.last_goals)
        {
            let pose = kin.link_pose(chain.tip);
            let now = (
                pose.translation,
                DQuat::from_mat3(&pose.rotation).normalize(),
            );
            let goal = DQuat::from_mat3(r).normalize();
            let turn = |q: DQuat| q.angle_between(goal);
            error_m = error_m.max((now.0 - *p).length());
            pose_m = pose_m.max((now.0 - *p).length() + ROTATION_M_PER_RAD * turn(now.1));
            before_m = before_m.max((tip.0 - *p).length() + ROTATION_M_PER_RAD * turn(tip.1));
            goal_turn_m = goal_turn_m.max(ROTATION_M_PER_RAD * turn(*last));
            *tip = now;
            *last = goal;
        }
        let (progress_m, goal_turn_m) = if self.have_tips {
            (before_m - pose_m, goal_turn_m)
        } else {
            (0.0, 0.0)
        };
        self.have_tips = true;
        self.goal_error_m = error_m;
        if !self.enabled {
            return EscapeRequest::None;
        }
        let dt = if dt_s.is_finite() { dt_s.max(0.0) } else { 0.0 };
        match self.phase {
            EscapePhase::Off | EscapePhase::Planning => EscapeRequest::None,
            // At the path's end the detector watches too: the goal may have moved on a little
            // since the plan (less than `hand_back_m`), and an arm held off it, by an obstacle
            // or by the attraction to the configuration planned for the old goal (a holding
            // term like a collision term), plans again, for the goal as it is now. Until the
            // goal has moved by more than the planner's tolerance it watches only the error
            // above the one at the arrival (an unreachable pose always leaves some, and a plan
            // for the same goal would find the same configuration).
            EscapePhase::Arrived
                if !self.awaiting
                    && status.min_distance_m.is_finite()
                    && self.moved_from_planned(RETARGET_SHARE * self.settings.hand_back_m) =>
            {
                EscapeRequest::Retarget
            }
            EscapePhase::Arrived => {
                let watched_m = if self.moved_from_planned(self.settings.ik_tolerance_m) {
                    pose_m
                } else {
                    pose_m - self.floor_m
                };
                // The goal's turn does not count here: a goal that moves on after the
                // arrival, the arm held behind it, is what this watch is for.
                if self
                    .detector
                    .observe(dt, watched_m, progress_m, 0.0, status.lagging, true)
                {
                    self.counts.dead_ends += 1;
                    EscapeRequest::Plan
                } else {
                    EscapeRequest::None
                }
            }
            EscapePhase::Idle => {
                if self.floor_m > 0.0 && self.moved_from_planned(self.settings.goal_moved_m) {
                    self.floor_m = 0.0;
                }
                self.floor_m = self.floor_m.min(pose_m);
                let watched_m = pose_m - self.floor_m;
                let held = status.blocked
                    || status.min_distance_m < self.settings.active_distance_m
                    || (watched_m > LIMIT_HOLD_MIN_ERROR_M
                        && at_joint_limit(
                            solver.model(),
                            solver.current(),
                            self.settings.limit_hold_fraction,
                        ));
                if self.detector.observe(
                    dt,
                    watched_m,
                    progress_m,
                    goal_turn_m,
                    status.lagging,
                    held,
                ) {
                    self.counts.dead_ends += 1;
                    EscapeRequest::Plan
                } else {
                    EscapeRequest::None
                }
            }
            EscapePhase::Failed => {
                self.since_failed_s += dt;
                if self.since_failed_s >= self.settings.retry_after_s {
                    self.end(EscapePhase::Idle);
                }
                EscapeRequest::None
            }
            EscapePhase::Following => {
                self.following_s += dt;
                let end = self.arc[self.waypoints.max(1) - 1];
                if self.s > self.s_observed {
                    self.s_observed = self.s;
                    self.stalled_s = 0.0;
                } else {
                    self.stalled_s += dt;
                }
                if self.s >= end && error_m < self.settings.hand_back_m {
                    self.counts.completed += 1;
                    self.phase = EscapePhase::Arrived;
                    self.awaiting = false;
                    self.floor_m = pose_m;
                    self.detector.reset();
                    return EscapeRequest::None;
                }
                if self.retarget && !self.awaiting {
                    return EscapeRequest::Plan;
                }
                if self.stalled_s >= self.settings.stall_s {
                    self.stalled_s = 0.0;
                    if self.s >= end {
                        // At the end but held off the goal (as near as the arm comes): the
                        // plain goal takes over and the detector watches the error above this.
                        self.floor_m = pose_m;
                        self.end(EscapePhase::Idle);
                        return EscapeRequest::None;
                    }
                    if !self.awaiting {
                        return EscapeRequest::Plan;
                    }
                }
                self.since_check_s += dt;
                if !self.awaiting && self.since_check_s >= self.settings.check_period_s {
                    self.since_check_s = 0.0;
                    return EscapeRequest::Check;
                }
                EscapeRequest::None
            }
        }
    }

    /// The caller has sent the plan request [`Escape::observe`] asked for.
    pub fn planning_started(&mut self) {
        self.awaiting = true;
        self.retarget = false;
        self.planned_for.copy_from_slice(&self.goals);
        if matches!(self.phase, EscapePhase::Idle | EscapePhase::Arrived) {
            self.phase = EscapePhase::Planning;
        }
    }

    /// The retarget request [`Escape::observe`] asked for is on its way.
    pub fn retarget_started(&mut self) {
        self.awaiting = true;
        self.planned_for.copy_from_slice(&self.goals);
    }

    /// The configuration a retarget found (`flat`: the arm's configuration then, and the
    /// goals' configuration from it, joined by a free segment): the attraction's new target,
    /// the arm still arrived. Returns `false` (and hands back to the plain goal) if the phase
    /// moved on meanwhile or `flat` is not two finite waypoints.
    pub fn accept_retarget(&mut self, flat: &[f64]) -> bool {
        if self.phase != EscapePhase::Arrived || !self.awaiting {
            return false;
        }
        if flat.len() != 2 * self.dof || flat.iter().any(|v| !v.is_finite()) {
            self.retarget_failed();
            return false;
        }
        self.awaiting = false;
        self.path[..flat.len()].copy_from_slice(flat);
        self.waypoints = 2;
        self.counts.retargets += 1;
        true
    }

    /// A retarget found no free configuration on the arm's branch: the plain goal takes over
    /// (the detector watches it).
    pub fn retarget_failed(&mut self) {
        if self.phase == EscapePhase::Arrived {
            self.end(EscapePhase::Idle);
        }
    }

    /// A check or replan is on its way (it may come back with a new path).
    pub fn check_started(&mut self) {
        self.awaiting = true;
    }

    /// A check found the rest of the path still free.
    pub fn check_passed(&mut self) {
        self.awaiting = false;
    }

    /// The planner's path (`flat`: waypoints of one value per dof, the first the
    /// configuration planned from) for the goals of the request: follows it from its start.
    /// Returns `false` (and counts a failure) if it has fewer than two or more than
    /// `max_waypoints` waypoints, or a value that is not finite.
    pub fn accept_path(&mut self, flat: &[f64]) -> bool {
        let n = flat.len() / self.dof.max(1);
        if self.phase == EscapePhase::Off {
            return false;
        }
        if n < 2
            || n > self.settings.max_waypoints
            || flat.len() != n * self.dof
            || flat.iter().any(|v| !v.is_finite())
        {
            self.plan_failed();
            return false;
        }
        if self.moved_from_planned(self.settings.goal_moved_m) {
            // Planned for a goal that is gone: watch again.
            self.end(EscapePhase::Idle);
            return false;
        }
        if self.phase == EscapePhase::Following {
            self.counts.replans += 1;
        } else {
            self.following_s = 0.0;
        }
        self.path[..flat.len()].copy_from_slice(flat);
        self.waypoints = n;
        self.arc[0] = 0.0;
        for i in 1..n {
            let d = self
                .waypoint(i)
                .iter()
                .zip(self.waypoint(i - 1))
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            self.arc[i] = self.arc[i - 1] + d;
        }
        self.s = 0.0;
        self.s_arm = 0.0;
        self.s_observed = 0.0;
        self.stalled_s = 0.0;
        self.since_check_s = 0.0;
        self.awaiting = false;
        self.phase = EscapePhase::Following;
        self.counts.plans += 1;
        true
    }

    /// The planner found no way out (or the replan of a blocked path failed).
    pub fn plan_failed(&mut self) {
        if self.phase == EscapePhase::Off {
            return;
        }
        self.counts.failures += 1;
        self.end(EscapePhase::Failed);
        self.since_failed_s = 0.0;
    }
}
