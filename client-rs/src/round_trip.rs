//! A goal out and the solution answering it back: sending goals (reconnecting first when
//! the service restarted) and waiting for solutions, polling or sleeping on the
//! solution-ready event.

use std::time::{Duration, Instant};

use cik_schemas::{Goal, Solution, wake};

use crate::client::{Client, SENT_RING};
use crate::error::{GoalError, WaitError};
use crate::goal::{ChainTarget, GoalBuilder, GoalOptions};
use crate::ports::publish_and_wake;
use cik_rt::monotonic_ns;

impl Client {
    /// Sends a goal for every chain; returns its sequence number.
    ///
    /// # Errors
    /// [`GoalError`] for a malformed goal or a vanished service.
    pub fn set_goals(
        &mut self,
        targets: &[ChainTarget],
        options: GoalOptions,
    ) -> Result<u64, GoalError> {
        let chains = self.robot_info().chains.len();
        if targets.len() != chains {
            return Err(GoalError::ChainCount {
                expected: chains,
                found: targets.len(),
            });
        }
        let mut b = GoalBuilder::new();
        for (i, t) in targets.iter().enumerate() {
            b = b.chain_pose(i, t.position_m, t.quaternion_xyzw, t.frame)?;
        }
        let mut goal = b.build(0, 0);
        goal.mode = options.mode as u32;
        goal.escape = options.escape as u32;
        if let Some(w) = options.weights {
            if let Some(index) = w.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(GoalError::Weight { index });
            }
            goal.weights = w;
            goal.has_weights = 1;
        }
        self.send_numbered(goal).ok_or(GoalError::Disconnected)
    }

    /// Numbers, stamps and sends a goal sample (a pose goal or a configuration); its sequence
    /// number, or `None` if the service is gone.
    pub(crate) fn send_numbered(&mut self, mut goal: Goal) -> Option<u64> {
        let seq = self.next_seq;
        let sent_ns = monotonic_ns();
        goal.seq = seq;
        goal.stamp_ns = sent_ns;
        goal.client_id = self.client_id();
        // A restart shows on the version topic (a receive, nanoseconds): reconnect before
        // sending. Whether the process still lives costs a system call: ask once the goal is
        // on its way, so that it is off the goal's critical path.
        if self.connection.restarted() && !self.reconnect() {
            return None;
        }
        if !self.publish_goal(goal) {
            return None;
        }
        // A dead service: reconnect and send again.
        let delivered = self.connection.alive() || (self.reconnect() && self.publish_goal(goal));
        if !delivered {
            return None;
        }
        self.sent_ns[(seq % SENT_RING as u64) as usize] = (seq, sent_ns);
        self.next_seq += 1;
        Some(seq)
    }

    fn publish_goal(&self, goal: Goal) -> bool {
        let ports = &self.connection.ports;
        publish_and_wake(&ports.goal, &ports.wake, goal, wake::GOAL)
    }

    /// Sends the goal of a single-chain robot; returns its sequence number.
    ///
    /// # Errors
    /// As [`Client::set_goals`].
    pub fn set_goal(&mut self, target: ChainTarget) -> Result<u64, GoalError> {
        self.set_goals(&[target], GoalOptions::default())
    }

    /// The newest solution received so far, if any.
    pub fn latest_solution(&mut self) -> Option<Solution> {
        while let Ok(Some(s)) = self.connection.ports.solution.receive() {
            self.latest = Some(*s);
        }
        self.latest
    }

    /// Hands every solution received since the last read to `each`, oldest first (the newest
    /// becomes [`latest_solution`](Self::latest_solution)'s); returns how many. The service
    /// keeps a subscriber's 16 newest: a recorder that reads at least that many cycles apart
    /// sees every one (the `cycle` numbers tell what it missed).
    pub fn drain_solutions(&mut self, mut each: impl FnMut(&Solution)) -> usize {
        let mut n = 0;
        while let Ok(Some(s)) = self.connection.ports.solution.receive() {
            each(&s);
            self.latest = Some(*s);
            n += 1;
        }
        n
    }

    /// Waits for a solution newer than the last one returned.
    ///
    /// # Errors
    /// [`WaitError::Timeout`] or [`WaitError::Disconnected`].
    pub fn wait_solution(&mut self, timeout: Duration) -> Result<Solution, WaitError> {
        let before = self.latest.map(|s| s.cycle);
        self.wait_until(timeout, |s| Some(s.cycle) != before)
    }

    /// Waits for the solution answering goal `seq` (or a later goal of this client).
    ///
    /// # Errors
    /// [`WaitError::Timeout`] or [`WaitError::Disconnected`].
    ///
    /// With several clients sharing the service, the newest goal wins: when another client's
    /// goal, read after ours was sent, supersedes ours before it is solved, the solution
    /// answering that newer goal is returned instead (its `goal_client_id` tells).
    pub fn wait_for_goal(&mut self, seq: u64, timeout: Duration) -> Result<Solution, WaitError> {
        let me = self.client_id();
        let slot = self.sent_ns[(seq % SENT_RING as u64) as usize];
        let sent_ns = if slot.0 == seq { Some(slot.1) } else { None };
        self.wait_until(timeout, |s| {
            if s.goal_client_id == me {
                s.goal_seq >= seq
            } else {
                sent_ns.is_some_and(|t| s.goal_read_ns >= t)
            }
        })
    }

    fn wait_until(
        &mut self,
        timeout: Duration,
        done: impl Fn(&Solution) -> bool,
    ) -> Result<Solution, WaitError> {
        let started = Instant::now();
        let deadline = started + timeout;
        loop {
            while let Ok(Some(s)) = self.connection.ports.solution.receive() {
                let s = *s;
                self.latest = Some(s);
                if done(&s) {
                    return Ok(s);
                }
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(if self.service_exists() {
                    WaitError::Timeout
                } else {
                    WaitError::Disconnected
                });
            }
            // Poll for the first `spin` of the wait (lowest latency, one core busy), then sleep
            // on the solution-ready event.
            if now - started < self.spin {
                std::hint::spin_loop();
                continue;
            }
            let slice = (deadline - now).min(Duration::from_millis(50));
            let _ = self.connection.ports.ready.timed_wait(|_| {}, slice);
        }
    }
}
