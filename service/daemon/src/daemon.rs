//! The solver loop: one cycle takes in scene changes, obstacle poses and the latest goal,
//! solves, publishes the solution, and accounts for every goal. Nothing in a cycle allocates,
//! locks (beyond iceoryx2's own uncontended port state) or logs.

use std::os::fd::BorrowedFd;
use std::sync::mpsc::{Receiver, SyncSender};
use std::time::Duration;

use cik_engine::{EeGoal, Obstacle, Robot, Solver, Termination};
use cik_rt::monotonic_ns;
use cik_schemas::{
    Goal, GoalKind, MAX_DOF, SCHEMA_VERSION, SchemaVersionMsg, ShapeRefusal, Solution,
    SolutionFlags, Status,
};
use iceoryx2::identifiers::UniquePublisherId;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;

use crate::convert::{read_goal, read_pose, robot_info};
use crate::escape::EscapeLink;
use crate::ports::{MAX_CLIENTS, SolverPorts, ViewPorts};
use crate::stats::Stats;
use crate::view::{Shown, ViewPublisher};
use crate::worker::{SceneChange, ShapeResult};

/// A link within this distance of an obstacle sets the near-collision flag (m).
const NEAR_COLLISION_M: f64 = 0.05;

/// Below this joint speed (rad/s, or m/s for a prismatic joint) a solution whose step the
/// velocity bound did not cut has settled: the held goal is reached, or is as near as the
/// scene lets it come, and pursuing it further would only spin.
const SETTLED_SPEED: f64 = 1e-3;

/// Solver state between cycles.
pub struct Daemon {
    pub solver: Solver,
    ports: SolverPorts,
    view: ViewPublisher,
    results: Receiver<ShapeResult>,
    garbage: SyncSender<Obstacle>,
    pub(crate) goals: Vec<EeGoal>,
    scratch: Vec<EeGoal>,
    pub(crate) q: Vec<f64>,
    pub(crate) answered_seq: u64,
    pub(crate) answered_client: u64,
    pub(crate) goal_read_ns: u64,
    pub(crate) last_solve_ns: u64,
    /// Last goal sequence number seen per publisher, to count samples lost in the buffer.
    last_seq: [Option<(UniquePublisherId, u64)>; MAX_CLIENTS],
    pub stats: Stats,
    status: Status,
    pub(crate) cycle: u64,
    /// Fixed time step (s), or `None` to use the time since the last solve (event mode).
    fixed_dt_s: Option<f64>,
    /// The configuration before the last solve, to tell whether that solve settled.
    pub(crate) q_prev: Vec<f64>,
    /// The last solve has not settled: solve again with the held goal when the pursuit
    /// period has passed since it.
    pub(crate) pursuing: bool,
    /// No pose goal since the start or the last configuration set: the held goals are the
    /// tip poses there, and the arm is published unmoved while no obstacle is near.
    pub(crate) holding: bool,
    /// Shortest time between two solves that pursue the held goal (ns).
    pursuit_period_ns: u64,
    /// When the next pursuit step is due (ns of `CLOCK_MONOTONIC`, read while `pursuing`):
    /// one pursuit period after a pursuit step, two after a solve that answered a new goal,
    /// so that a controller streaming goals at the pursuit rate gets each one solved as it
    /// arrives, not after a pursuit step that happened to fall just before it.
    next_pursuit_ns: u64,
    /// Scene version the last solve saw.
    solved_scene: u64,
    /// The escape from dead ends (state machine and planner thread).
    pub(crate) escape: EscapeLink,
}

impl std::fmt::Debug for Daemon {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Daemon")
            .field("cycle", &self.cycle)
            .finish_non_exhaustive()
    }
}

impl Daemon {
    /// Everything the loop needs, allocated once; `period` is the fixed-rate loop's (`None`
    /// when solving on events or busy polling), `pursuit_period` the shortest time between
    /// two solves that pursue a held goal in those modes.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: &Robot,
        solver: Solver,
        ports: SolverPorts,
        view: ViewPorts,
        results: Receiver<ShapeResult>,
        garbage: SyncSender<Obstacle>,
        period: Option<Duration>,
        pursuit_period: Duration,
        realtime: bool,
        escape: EscapeLink,
    ) -> anyhow::Result<Self> {
        let chains = solver.model().chains().len();
        let dof = solver.model().dof();
        anyhow::ensure!(
            dof <= MAX_DOF,
            "the robot has {dof} joints; the wire format holds {MAX_DOF}"
        );
        let status = Status {
            schema_version: SCHEMA_VERSION,
            pid: std::process::id(),
            started_ns: monotonic_ns(),
            robot: robot_info(robot),
            ..Status::default()
        };
        let mut stats = Stats::default();
        stats.wire.realtime = u32::from(realtime);
        stats.wire.period_ns = period.map_or(0, |p| p.as_nanos() as u64);
        let view = ViewPublisher::new(view, &solver);
        let mut daemon = Self {
            view,
            holding: true,
            q: solver.current().to_vec(),
            q_prev: solver.current().to_vec(),
            pursuing: false,
            pursuit_period_ns: u64::try_from(pursuit_period.as_nanos()).unwrap_or(u64::MAX),
            next_pursuit_ns: 0,
            solved_scene: solver.scene().version(),
            escape,
            solver,
            ports,
            results,
            garbage,
            goals: vec![EeGoal::HOLD_START; chains],
            scratch: vec![EeGoal::HOLD_START; chains],
            answered_seq: 0,
            answered_client: 0,
            goal_read_ns: 0,
            last_solve_ns: 0,
            last_seq: [None; MAX_CLIENTS],
            stats,
            status,
            cycle: 0,
            fixed_dt_s: period.map(|p| p.as_secs_f64()),
        };
        daemon.hold();
        daemon.ports.version.send_copy(SchemaVersionMsg {
            version: SCHEMA_VERSION,
            pid: std::process::id(),
        })?;
        Ok(daemon)
    }

    /// Applies the shape worker's finished changes. Inserting an obstacle grows the scene's
    /// tree, so this is the one step of a cycle whose allocations are not counted.
    fn apply_scene_changes(&mut self) {
        while let Ok(result) = self.results.try_recv() {
            crate::alloc_count::set_counting(false);
            let w = &mut self.stats.wire;
            w.last_shape_build_ns = result.build_ns;
            w.last_hull_excess_m = result.excess_m;
            let scene = self.solver.scene_mut();
            let mut reason = ShapeRefusal::Scene;
            let ok = match result.change {
                Ok(SceneChange::Add(o)) => scene.add(o).is_ok(),
                Ok(SceneChange::Replace(o)) => {
                    if let Ok(old) = scene.remove(o.id) {
                        let _ = self.garbage.try_send(old);
                    }
                    scene.add(o).is_ok()
                }
                Ok(SceneChange::Remove(id)) => match scene.remove(id) {
                    Ok(old) => {
                        let _ = self.garbage.try_send(old);
                        true
                    }
                    Err(_) => false,
                },
                Err(e) => {
                    reason = e.wire();
                    false
                }
            };
            crate::alloc_count::set_counting(true);
            if ok {
                w.shapes_applied += 1;
            } else {
                w.shapes_refused += 1;
                w.last_refused_shape_seq = result.seq;
                w.last_refused_shape_reason = reason as u32;
            }
        }
    }

    fn apply_transforms(&mut self) {
        while let Ok(Some(sample)) = self.ports.transforms.receive() {
            for p in sample.poses() {
                let ok = match read_pose(&p.pose) {
                    Some(pose) => self.solver.scene_mut().set_pose(p.id, pose).is_ok(),
                    None => false,
                };
                if ok {
                    self.stats.wire.poses_applied += 1;
                } else {
                    self.stats.wire.poses_refused += 1;
                }
            }
        }
    }

    /// Counts sequence numbers skipped by a publisher (samples overwritten in the buffer before
    /// they were read), so that every goal is either answered or reported superseded.
    fn account_gap(&mut self, publisher: UniquePublisherId, seq: u64) {
        let w = &mut self.stats.wire;
        for slot in &mut self.last_seq {
            match slot {
                Some((id, last)) if *id == publisher => {
                    if seq > *last + 1 {
                        let lost = seq - *last - 1;
                        w.goals_received += lost;
                        w.goals_superseded += lost;
                    }
                    *last = (*last).max(seq);
                    return;
                }
                _ => {}
            }
        }
        // A publisher numbers its goals 1, 2, 3, ...: goals before the first one seen were
        // overwritten in the buffer before this loop read them.
        if seq > 1 {
            w.goals_received += seq - 1;
            w.goals_superseded += seq - 1;
        }
        if let Some(free) = self.last_seq.iter_mut().find(|s| s.is_none()) {
            *free = Some((publisher, seq));
        } else {
            // More publishers than slots: start over with this one.
            self.last_seq[0] = Some((publisher, seq));
        }
    }

    /// Takes the goal samples waiting, in the order they were sent: the newest configuration
    /// (`GoalKind::Configuration`), if any, and the newest pose goal sent after it, if any.
    /// A configuration supersedes the pose goals before it (the arm holds the measured state
    /// until the next goal) and the configurations before it; pose goals after it are
    /// applied after it, so that a goal never drops a configuration. Counts every sample.
    fn take_goals(&mut self) -> (Option<Goal>, Option<Goal>) {
        let mut configuration: Option<Goal> = None;
        let mut latest: Option<Goal> = None;
        while let Ok(Some(sample)) = self.ports.goal.receive() {
            let publisher = sample.header().publisher_id();
            let goal = *sample;
            drop(sample);
            self.stats.wire.goals_received += 1;
            self.account_gap(publisher, goal.seq);
            if latest.is_some() {
                self.stats.wire.goals_superseded += 1;
            }
            if GoalKind::from_wire(goal.kind) == Some(GoalKind::Configuration) {
                if configuration.is_some() {
                    self.stats.wire.goals_superseded += 1;
                }
                configuration = Some(goal);
                latest = None;
            } else {
                latest = Some(goal);
            }
        }
        (configuration, latest)
    }

    /// One cycle. `solve_without_goal`: solve (and publish) even if nothing changed (the
    /// fixed-rate loop); otherwise solve for a new goal or configuration, a change of the
    /// scene, or a due pursuit step toward the held goal. While holding (no pose goal since
    /// the start or the last configuration) and no obstacle is within the environment term's
    /// reach, the held configuration is published without a solve. Returns whether a
    /// solution was published.
    pub fn cycle(&mut self, solve_without_goal: bool) -> bool {
        self.apply_scene_changes();
        self.escape.poll();
        self.apply_transforms();
        let (configuration, new_goal) = self.take_goals();
        let scene_changed = self.solver.scene().version() != self.solved_scene;
        if configuration.is_none()
            && new_goal.is_none()
            && !solve_without_goal
            && !scene_changed
            && !self.pursuit_due(monotonic_ns())
        {
            return false;
        }
        self.cycle += 1;
        self.stats.wire.cycles += 1;
        let mut flags = 0u32;
        if let Some(c) = &configuration {
            let ok = self.resync(c);
            if ok {
                self.escape.reset();
                flags |= SolutionFlags::RESYNCED;
            }
            if new_goal.is_none() {
                self.goal_read_ns = monotonic_ns();
                self.answered_seq = c.seq;
                self.answered_client = c.client_id;
                self.stats.wire.goals_answered += 1;
                if !ok {
                    flags |= SolutionFlags::GOAL_REJECTED;
                }
            } else {
                // Applied, but the goal after it is what this solution answers.
                self.stats.wire.goals_superseded += 1;
            }
        }
        if let Some(goal) = &new_goal {
            self.goal_read_ns = monotonic_ns();
            match read_goal(goal, &mut self.scratch) {
                Ok(req) => {
                    self.goals.copy_from_slice(&self.scratch);
                    self.holding = false;
                    if let Some(m) = req.mode {
                        self.solver.set_mode(m);
                    }
                    if let Some(w) = req.weights {
                        let _ = self.solver.set_weights(w);
                    }
                    self.escape.set_for_goal(req.escape);
                }
                Err(_) => {
                    flags |= SolutionFlags::GOAL_REJECTED;
                    self.stats.wire.goals_rejected += 1;
                }
            }
            self.answered_seq = goal.seq;
            self.answered_client = goal.client_id;
            self.stats.wire.goals_answered += 1;
        } else if configuration.is_none() {
            // The held goal, pursued or kept against a moved scene: answered already.
            flags |= SolutionFlags::STALE_GOAL;
        }
        if self.holding && !self.pursuing && !self.solver.obstacle_within_margin() {
            self.solved_scene = self.solver.scene().version();
            self.publish_held(flags);
            return true;
        }

        let now = monotonic_ns();
        let dt = match self.fixed_dt_s {
            Some(dt) => dt,
            None if self.last_solve_ns == 0 => 0.001,
            None => ((now - self.last_solve_ns) as f64 * 1e-9).clamp(1e-4, 0.1),
        };
        self.last_solve_ns = now;
        let _ = self.solver.set_dt(dt);
        self.q_prev.copy_from_slice(&self.q);
        let started = monotonic_ns();
        let goals = self.escape.prepare(&mut self.solver, &self.goals);
        let result = self.solver.solve(goals, &mut self.q);
        let solve_ns = monotonic_ns() - started;
        if let Ok(status) = &result {
            self.escape.observe(&self.solver, status, dt);
        }
        self.solved_scene = self.solver.scene().version();
        self.pursuing = result.is_ok() && (self.still_moving(dt) || self.escape.active());
        let periods = if new_goal.is_some() { 2 } else { 1 };
        self.next_pursuit_ns = now.saturating_add(periods * self.pursuit_period_ns);
        self.stats.record_solve(solve_ns);
        let mut solution = Solution {
            goal_seq: self.answered_seq,
            goal_client_id: self.answered_client,
            cycle: self.cycle,
            goal_read_ns: self.goal_read_ns,
            solve_time_ns: solve_ns,
            dof: self.q.len() as u32,
            ..Solution::default()
        };
        match result {
            Ok(status) => {
                flags |= match status.termination {
                    Termination::Converged => SolutionFlags::CONVERGED,
                    Termination::IterationCap => SolutionFlags::ITERATION_CAP,
                    Termination::TimeCap => SolutionFlags::TIME_CAP,
                };
                for (set, flag) in [
                    (status.out_of_reach, SolutionFlags::OUT_OF_REACH),
                    (status.fell_back, SolutionFlags::FELL_BACK),
                    (status.blocked, SolutionFlags::BLOCKED),
                    (status.lagging, SolutionFlags::LAGGING),
                    (
                        status.min_distance_m < NEAR_COLLISION_M,
                        SolutionFlags::NEAR_COLLISION,
                    ),
                ] {
                    if set {
                        flags |= flag;
                    }
                }
                solution.min_distance_m = status.min_distance_m;
                solution.position_error_m = self.escape.position_error_m(&status);
                solution.rotation_error_rad = status.rotation_error_rad;
                solution.iterations = status.iterations as u32;
            }
            Err(_) => {
                // The goals were validated, so this means an internal mismatch: keep the
                // previous configuration.
                self.q.copy_from_slice(self.solver.current());
                flags |= SolutionFlags::FELL_BACK;
            }
        }
        flags |= self.escape.flags();
        solution.flags = SolutionFlags(flags);
        self.publish(solution);
        true
    }

    /// Sends `solution` with the current configuration and wakes the clients waiting for it.
    pub(crate) fn publish(&mut self, mut solution: Solution) {
        solution.q[..self.q.len()].copy_from_slice(&self.q);
        solution.published_ns = monotonic_ns();
        if self.ports.solution.send_copy(solution).is_ok() {
            self.stats.wire.solutions_published += 1;
        }
        let _ = self
            .ports
            .solution_ready
            .notify_with_custom_event_id(EventId::new(1));
    }

    /// Whether the last solve, of time step `dt` (s), has not settled: the velocity bound cut
    /// a joint's step, or the configuration still moves faster than [`SETTLED_SPEED`].
    fn still_moving(&self, dt: f64) -> bool {
        let mut moved = 0.0f64;
        let joints = self.solver.model().joints();
        for ((joint, q), p) in joints.iter().zip(&self.q).zip(&self.q_prev) {
            let step = (q - p).abs();
            if step > 0.0 && step >= 0.999 * joint.velocity_limit * dt {
                return true;
            }
            moved = moved.max(step);
        }
        moved > SETTLED_SPEED * dt
    }

    /// Whether a pursuit step toward the held goal is due at `now_ns`.
    fn pursuit_due(&self, now_ns: u64) -> bool {
        self.pursuing && now_ns >= self.next_pursuit_ns
    }

    /// When the next pursuit step toward the held goal is due (ns of `CLOCK_MONOTONIC`), or
    /// `None` when the last solve settled.
    pub fn pursuit_deadline_ns(&self) -> Option<u64> {
        self.pursuing.then_some(self.next_pursuit_ns)
    }

    /// Whether a cycle has work (for busy polling): a goal or obstacle poses waiting, or a
    /// pursuit step due. Shape changes are taken by the cycles the loop runs anyway.
    pub fn has_work(&self) -> bool {
        self.ports.goal.has_samples().unwrap_or(false)
            || self.ports.transforms.has_samples().unwrap_or(false)
            || self.pursuit_due(monotonic_ns())
    }

    /// Publishes the status if one is due (about once a second).
    pub fn maybe_publish_status(&mut self, force: bool) {
        let now = monotonic_ns();
        if !force && !self.stats.status_due(now, 1_000_000_000) {
            return;
        }
        self.status.stats = self.stats.snapshot(now);
        self.status.stats.obstacles = self.solver.scene().len() as u32;
        self.status.stats.loop_allocations = crate::alloc_count::loop_allocations();
        self.status.stats.floored_self_pairs = self.solver.floored_self_pair_count() as u64;
        self.escape.write_stats(&mut self.status.stats);
        self.status.published_ns = now;
        let _ = self.ports.status.send_copy(self.status);
    }

    /// Connects publishers to subscribers that appeared since the last call, handing them the
    /// history (version, status, last solution) they are waiting for. Cheap when nothing
    /// changed: one atomic comparison per port.
    pub fn refresh_connections(&self) {
        let _ = self.ports.version.update_connections();
        let _ = self.ports.status.update_connections();
        let _ = self.ports.solution.update_connections();
        self.view.refresh_connections();
    }

    /// Publishes what the service models for viewers, when due (see `view.rs`).
    pub fn maybe_publish_view(&mut self) {
        let shown = Shown {
            q: &self.q,
            goals: &self.goals,
            cycle: self.cycle,
        };
        self.view.maybe_publish(&self.solver, shown, monotonic_ns());
    }

    /// Drains the wake listener without blocking.
    pub fn drain_wake(&self) {
        let _ = self.ports.wake.try_wait(|_| {});
    }

    /// Blocks until a client event or `timeout`; `false` on a signal.
    pub fn wait_for_wake(&self, timeout: Duration) -> bool {
        self.ports.wake.timed_wait(|_| {}, timeout).is_ok()
    }

    /// Blocks until a client event or `deadline_ns` (`CLOCK_MONOTONIC`), to the precision of
    /// the kernel's high-resolution timers (iceoryx2's timed wait rounds its timeout up to the
    /// scheduler's tick): a goal that arrives while a held goal is pursued is served at once,
    /// not at the next pursuit step. Drains the listener.
    pub fn wait_for_wake_until_ns(&self, deadline_ns: u64) {
        let fd = self.ports.wake.file_descriptor();
        // SAFETY: the descriptor belongs to the wake listener, which `self` owns and keeps
        // open for longer than this borrow (it ends with this call).
        #[allow(unsafe_code)]
        let fd = unsafe { BorrowedFd::borrow_raw(fd.native_handle()) };
        cik_rt::wait_readable_until_ns(fd, deadline_ns);
        self.drain_wake();
    }
}
