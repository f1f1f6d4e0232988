//! The status message (service -> clients, about once a second and at start): the robot's
//! description and the loop's statistics, including the goal accounting.

use iceoryx2::prelude::*;

use crate::capacity::{HISTOGRAM_BUCKETS, MAX_CHAINS, MAX_DOF, MAX_LINKS, MAX_TERMS};
use crate::name::NameMsg;
use crate::pose::PoseMsg;

/// One chain: base and tip link names, and where its tip is at the starting configuration.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("cik.ChainInfo.v2")]
#[repr(C)]
pub struct ChainInfo {
    /// Base link.
    pub base: NameMsg,
    /// Tip link.
    pub tip: NameMsg,
    /// Pose of the tip link at the starting configuration, base frame: what goals relative
    /// to the start (`GoalFrame::RelativeToStart`) are offsets from.
    pub start_tip_pose: PoseMsg,
}

/// The robot the service solves for.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("cik.RobotInfo.v4")]
#[repr(C)]
pub struct RobotInfo {
    /// Robot name.
    pub name: NameMsg,
    /// Degrees of freedom (valid entries of the per-joint arrays).
    pub dof: u32,
    /// Chains (valid entries of `chains`).
    pub chain_count: u32,
    /// Objective terms of the service (valid entries of `term_names`, `default_weights` and
    /// of every goal's `weights`).
    pub term_count: u32,
    /// Links named in `link_names` (the robot's first [`MAX_LINKS`]).
    pub link_count: u32,
    /// Joint names in configuration order.
    pub joint_names: [NameMsg; MAX_DOF],
    /// Lower position limits (rad or m; `-inf` for continuous joints).
    pub lower: [f64; MAX_DOF],
    /// Upper position limits.
    pub upper: [f64; MAX_DOF],
    /// Velocity limits (rad/s or m/s).
    pub velocity: [f64; MAX_DOF],
    /// Starting configuration.
    pub start: [f64; MAX_DOF],
    /// Chains.
    pub chains: [ChainInfo; MAX_CHAINS],
    /// Name of each objective term, in the order of [`Goal::weights`](crate::Goal::weights)
    /// (kebab-case, as in `cik.toml`'s `[weights]`).
    pub term_names: [NameMsg; MAX_TERMS],
    /// The weights the service starts with (its robot's defaults), in the same order: a
    /// client that changes one weight sends these with that one changed.
    pub default_weights: [f64; MAX_TERMS],
    /// The robot's links, in the model's order: bit `i` of a shape command's `touch_links`
    /// is `link_names[i]`.
    pub link_names: [NameMsg; MAX_LINKS],
}

impl RobotInfo {
    /// The names of the service's objective terms; a `term_count` beyond capacity is clamped.
    #[must_use]
    pub fn term_names(&self) -> &[NameMsg] {
        &self.term_names[..(self.term_count as usize).min(MAX_TERMS)]
    }

    /// The service's default weights, one per term of [`RobotInfo::term_names`].
    #[must_use]
    pub fn default_weights(&self) -> &[f64] {
        &self.default_weights[..(self.term_count as usize).min(MAX_TERMS)]
    }

    /// The robot's link names; a `link_count` beyond capacity is clamped.
    #[must_use]
    pub fn link_names(&self) -> &[NameMsg] {
        &self.link_names[..(self.link_count as usize).min(MAX_LINKS)]
    }
}

impl Default for RobotInfo {
    fn default() -> Self {
        Self {
            name: NameMsg::default(),
            dof: 0,
            chain_count: 0,
            term_count: 0,
            link_count: 0,
            joint_names: [NameMsg::default(); MAX_DOF],
            lower: [0.0; MAX_DOF],
            upper: [0.0; MAX_DOF],
            velocity: [0.0; MAX_DOF],
            start: [0.0; MAX_DOF],
            chains: [ChainInfo::default(); MAX_CHAINS],
            term_names: [NameMsg::default(); MAX_TERMS],
            default_weights: [0.0; MAX_TERMS],
            link_names: [NameMsg::default(); MAX_LINKS],
        }
    }
}

/// Loop statistics since the service started.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("cik.LoopStats.v5")]
#[repr(C)]
pub struct LoopStats {
    /// Cycles that solved (a wake-up with nothing to solve is none).
    pub cycles: u64,
    /// Solves run.
    pub solves: u64,
    /// Overruns of the fixed-rate loop: turns that found their slot (and maybe more) already
    /// passed, because the cycle before overran its period or the process was stalled. Each
    /// counts once, however many slots it skipped.
    pub overruns: u64,
    /// Slots of the fixed-rate loop's grid skipped because the loop was behind them; it never
    /// serves a slot late and never restarts its grid, so `cycles + cycles_skipped` is the
    /// number of slots since the loop began (0 when solving on events).
    pub cycles_skipped: u64,
    /// Goal samples received.
    pub goals_received: u64,
    /// Goals answered by a solution (rejected ones included, flagged).
    pub goals_answered: u64,
    /// Goals replaced by a newer one before they were solved (latest wins).
    pub goals_superseded: u64,
    /// Goals rejected as malformed (also counted as answered).
    pub goals_rejected: u64,
    /// Obstacle pose updates applied.
    pub poses_applied: u64,
    /// Obstacle pose updates refused (unknown id, not finite).
    pub poses_refused: u64,
    /// Shape commands applied.
    pub shapes_applied: u64,
    /// Shape commands refused (bad kind, degenerate cloud, duplicate or unknown id, full).
    pub shapes_refused: u64,
    /// Sequence number of the last refused shape command.
    pub last_refused_shape_seq: u64,
    /// Time the worker took to build the last shape (hull included) (ns).
    pub last_shape_build_ns: u64,
    /// Solutions published.
    pub solutions_published: u64,
    /// Cycle period in fixed-rate mode (ns); 0 when solving on events.
    pub period_ns: u64,
    /// Largest wake-up lateness of a cycle past its deadline during the last status interval
    /// (ns; fixed-rate mode).
    pub max_lateness_ns: u64,
    /// Measured cycle rate over the last status interval (Hz).
    pub rate_hz: f64,
    /// Solve time percentiles over the whole run (ns): p50, p90, p99, p99.9, max.
    pub solve_ns: [u64; 5],
    /// Solve-time histogram: bucket `4k + f` (`f` in 0..4) counts solves in
    /// `[(4 + f) 2^(k-2), (5 + f) 2^(k-2))` ns (quarter octaves).
    pub histogram: [u64; HISTOGRAM_BUCKETS],
    /// Heap allocations the solver thread made inside its loop since start-up (applying a
    /// new obstacle excepted). The solver and our loop make none; iceoryx2's publish path
    /// currently makes about two per published sample, which this counter shows.
    pub loop_allocations: u64,
    /// Self-collision pairs that overlapped at the start or the last synced configuration and
    /// may only not get closer (they never push the arm away), until they leave the margin.
    pub floored_self_pairs: u64,
    /// Obstacles in the scene.
    pub obstacles: u32,
    /// 1 when the solver thread runs SCHED_FIFO, 0 otherwise.
    pub realtime: u32,
    /// Why the last refused shape command was refused: a
    /// [`ShapeRefusal`](crate::ShapeRefusal) as `u32` (0 if none was).
    pub last_refused_shape_reason: u32,
    /// Padding, always zero.
    pub reserved: u32,
    /// How far the last built shape's hull (its largest, over convex parts) reaches beyond
    /// the exact hull of its points or mesh (m): the simplification's achieved error; 0 for
    /// primitives and exact hulls.
    pub last_hull_excess_m: f64,
    /// Escapes: dead ends detected (the error to a held goal stopped falling near an
    /// obstacle), each one a plan requested.
    pub escape_dead_ends: u64,
    /// Escapes: ways out planned and followed (replans included).
    pub escape_planned: u64,
    /// Escapes: ways out followed to their end, handed back to the plain goal.
    pub escape_succeeded: u64,
    /// Escapes: plans that found no way out (or a path refused).
    pub escape_failed: u64,
    /// Escapes: followed ways out replaced (stalled, or an obstacle moved onto them).
    pub escape_replans: u64,
}

impl Default for LoopStats {
    fn default() -> Self {
        Self {
            cycles: 0,
            solves: 0,
            overruns: 0,
            cycles_skipped: 0,
            goals_received: 0,
            goals_answered: 0,
            goals_superseded: 0,
            goals_rejected: 0,
            poses_applied: 0,
            poses_refused: 0,
            shapes_applied: 0,
            shapes_refused: 0,
            last_refused_shape_seq: 0,
            last_shape_build_ns: 0,
            solutions_published: 0,
            period_ns: 0,
            max_lateness_ns: 0,
            rate_hz: 0.0,
            solve_ns: [0; 5],
            histogram: [0; HISTOGRAM_BUCKETS],
            loop_allocations: 0,
            floored_self_pairs: 0,
            obstacles: 0,
            realtime: 0,
            last_refused_shape_reason: 0,
            reserved: 0,
            last_hull_excess_m: 0.0,
            escape_dead_ends: 0,
            escape_planned: 0,
            escape_succeeded: 0,
            escape_failed: 0,
            escape_replans: 0,
        }
    }
}

/// Robot description plus loop statistics.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("cik.Status.v5")]
#[repr(C)]
pub struct Status {
    /// [`SCHEMA_VERSION`](crate::SCHEMA_VERSION) of the service.
    pub schema_version: u32,
    /// Process id of the service.
    pub pid: u32,
    /// When the service started (ns, `CLOCK_MONOTONIC`).
    pub started_ns: u64,
    /// When this status was published (ns, `CLOCK_MONOTONIC`).
    pub published_ns: u64,
    /// The robot.
    pub robot: RobotInfo,
    /// The loop.
    pub stats: LoopStats,
}

/// The one message whose layout never changes: the schema version, so that a client of any
/// version can read it and refuse a service of another version by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[type_name("cik.SchemaVersion")]
#[repr(C)]
pub struct SchemaVersionMsg {
    /// The service's [`SCHEMA_VERSION`](crate::SCHEMA_VERSION).
    pub version: u32,
    /// Process id of the service.
    pub pid: u32,
}

const _: () = assert!(align_of::<Status>() == 8);
const _: () = assert!(size_of::<SchemaVersionMsg>() == 8);
