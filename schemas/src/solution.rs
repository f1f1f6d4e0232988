//! The solution message (service -> clients): joint positions answering a goal.

use iceoryx2::prelude::*;

use crate::capacity::MAX_DOF;

/// Status bits of a solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[type_name("cik.SolutionFlags.v2")]
#[repr(C)]
pub struct SolutionFlags(pub u32);

impl SolutionFlags {
    /// The optimizer met its tolerance.
    pub const CONVERGED: u32 = 1 << 0;
    /// The optimizer stopped at its iteration cap.
    pub const ITERATION_CAP: u32 = 1 << 1;
    /// The optimizer stopped at its time cap.
    pub const TIME_CAP: u32 = 1 << 2;
    /// The goal was rejected (not finite, zero quaternion, wrong chain count, unknown frame
    /// or mode); the previous goal was kept and this solution answers it.
    pub const GOAL_REJECTED: u32 = 1 << 3;
    /// A link is within 5 cm of an obstacle.
    pub const NEAR_COLLISION: u32 = 1 << 4;
    /// No new goal arrived since the last solution: the held goal answered again (a
    /// fixed-rate tick, a pursuit step toward it, or a change of the scene).
    pub const STALE_GOAL: u32 = 1 << 5;
    /// A chain's position goal lies beyond the chain's reach (the sum of its joint-to-joint
    /// offsets from its first moving joint, plus prismatic travel): no configuration reaches
    /// it, the solution is the best effort. Nothing else sets it.
    pub const OUT_OF_REACH: u32 = 1 << 6;
    /// The optimizer failed numerically and the previous configuration was kept.
    pub const FELL_BACK: u32 = 1 << 7;
    /// This solution is the first from a configuration set by the client
    /// ([`GoalKind::Configuration`](crate::GoalKind::Configuration)): its `q` is that
    /// configuration or one velocity-bounded step from it, the motion history forgotten.
    pub const RESYNCED: u32 = 1 << 8;
    /// A collision term (self or environment) holds a tip back: the tip is more than 1 mm
    /// (or 0.01 rad, with the orientation term on) from its goal, the step was not lagging,
    /// and moving toward the goal raises the collision terms at least half as fast as it
    /// lowers the pose terms.
    pub const BLOCKED: u32 = 1 << 9;
    /// The velocity bound cut the step: a joint moved its whole `v_max * dt` and the
    /// objective would have taken it farther.
    pub const LAGGING: u32 = 1 << 10;
    /// The configuration was held, not solved: no pose goal since the start or the last
    /// configuration set, and no obstacle within the environment term's reach.
    pub const HELD: u32 = 1 << 11;
    /// The arm is in a dead end (its error to the goal stopped falling while a collision term
    /// held it back) and a way out is being planned; the plain solve goes on meanwhile.
    pub const ESCAPE_PLANNING: u32 = 1 << 12;
    /// A planned way out is being followed: the solve is for sub-goals along it (still
    /// within every limit and clear of the live obstacles).
    pub const ESCAPE_FOLLOWING: u32 = 1 << 13;
    /// The last plan found no way out; detection resumes after a pause.
    pub const ESCAPE_FAILED: u32 = 1 << 14;

    /// Whether every bit of `mask` is set.
    #[must_use]
    pub fn contains(self, mask: u32) -> bool {
        self.0 & mask == mask
    }
}

/// Joint positions answering one goal.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("cik.Solution.v3")]
#[repr(C)]
pub struct Solution {
    /// Sequence number of the goal this answers (0 before any goal).
    pub goal_seq: u64,
    /// `client_id` of the goal this answers.
    pub goal_client_id: u64,
    /// Solver cycle that produced it.
    pub cycle: u64,
    /// When the goal was read (ns, `CLOCK_MONOTONIC`).
    pub goal_read_ns: u64,
    /// When the solution was published (ns, `CLOCK_MONOTONIC`).
    pub published_ns: u64,
    /// Time spent in the solver (ns).
    pub solve_time_ns: u64,
    /// Smallest distance from a link to an obstacle within the broad-phase margin (m);
    /// `+inf` when none is within it. Negative means overlap.
    pub min_distance_m: f64,
    /// Largest tip position error over the chains (m).
    pub position_error_m: f64,
    /// Largest tip rotation error over the chains (rad).
    pub rotation_error_rad: f64,
    /// Status bits, see [`SolutionFlags`].
    pub flags: SolutionFlags,
    /// Number of valid entries in `q`.
    pub dof: u32,
    /// Optimizer iterations.
    pub iterations: u32,
    /// Padding, always zero.
    pub reserved: u32,
    /// Joint positions (rad or m) in the robot's joint order.
    pub q: [f64; MAX_DOF],
}

impl Default for Solution {
    fn default() -> Self {
        Self {
            goal_seq: 0,
            goal_client_id: 0,
            cycle: 0,
            goal_read_ns: 0,
            published_ns: 0,
            solve_time_ns: 0,
            min_distance_m: f64::INFINITY,
            position_error_m: 0.0,
            rotation_error_rad: 0.0,
            flags: SolutionFlags::default(),
            dof: 0,
            iterations: 0,
            reserved: 0,
            q: [0.0; MAX_DOF],
        }
    }
}

impl Solution {
    /// The valid joint positions; a `dof` beyond capacity is clamped.
    #[must_use]
    pub fn q(&self) -> &[f64] {
        &self.q[..(self.dof as usize).min(MAX_DOF)]
    }
}

const _: () = assert!(size_of::<Solution>() == 72 + 16 + 8 * MAX_DOF);
const _: () = assert!(align_of::<Solution>() == 8);
