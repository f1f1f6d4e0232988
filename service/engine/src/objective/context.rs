//! What every term is built from and reads (configuration, kinematics, tip Jacobians, history,
//! goals), and the interface every term implements.

use glam::{DMat3, DVec3};

use crate::robot::{Kinematics, LinkId, RobotModel};
use crate::scene::{EnvPair, LinkCapsule};

/// Per-chain state at the configuration being evaluated.
#[derive(Debug, Clone)]
pub(crate) struct ChainState {
    /// Tip link.
    pub tip: LinkId,
    /// Tip position (m).
    pub position: DVec3,
    /// Tip rotation.
    pub rotation: DMat3,
    /// Geometric Jacobian of the tip, one `[v; w]` column per dof.
    pub jacobian: Vec<[f64; 6]>,
    /// Goal position (m), base frame.
    pub goal_position: DVec3,
    /// Goal rotation, base frame.
    pub goal_rotation: DMat3,
}

/// The last three solutions, newest first (`q1` is the previous solution).
#[derive(Debug, Clone)]
pub(crate) struct History {
    pub q1: Vec<f64>,
    pub q2: Vec<f64>,
    pub q3: Vec<f64>,
}

impl History {
    pub fn new(q: &[f64]) -> Self {
        Self {
            q1: q.to_vec(),
            q2: q.to_vec(),
            q3: q.to_vec(),
        }
    }

    /// Forgets the motion: every entry becomes `q`.
    pub fn reset(&mut self, q: &[f64]) {
        self.q1.copy_from_slice(q);
        self.q2.copy_from_slice(q);
        self.q3.copy_from_slice(q);
    }

    /// Shifts in a new solution.
    pub fn push(&mut self, q: &[f64]) {
        std::mem::swap(&mut self.q3, &mut self.q2);
        std::mem::swap(&mut self.q2, &mut self.q1);
        self.q1.copy_from_slice(q);
    }
}

/// Everything a term may read while evaluating one configuration.
#[derive(Debug)]
pub(crate) struct EvalContext<'a> {
    pub model: &'a RobotModel,
    pub kin: &'a Kinematics,
    pub q: &'a [f64],
    pub history: &'a History,
    pub chains: &'a [ChainState],
    pub capsules: &'a [LinkCapsule],
    /// Each capsule's core segment in the base frame at `q`, aligned with `capsules`; filled
    /// only when the self-collision term is evaluated.
    pub capsule_world: &'a [(DVec3, DVec3)],
    /// Each capsule's bounding radius about its segment's midpoint (m).
    pub capsule_bound_m: &'a [f64],
    pub self_pairs: &'a [(usize, usize)],
    /// Distance (m) of each checked pair at the last rebase, aligned with `self_pairs`.
    pub self_floors_m: &'a [f64],
    pub env_pairs: &'a [EnvPair],
    /// The tips' null-space projector frozen at the solve's start (`dof x dof`), if any.
    pub null_projector: Option<&'a [f64]>,
}

/// What every term is built from, so that the table builds them all the same way.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TermBuild<'a> {
    /// Joints of the robot.
    pub dof: usize,
    /// `ln m_min` per chain: the singularity floors.
    pub log_manipulability_floor: &'a [f64],
}

/// An objective term: built once from a [`TermBuild`], then evaluated without allocating.
pub(crate) trait ObjectiveTerm {
    /// The term for a robot. May allocate (its scratch buffers): called at set-up.
    fn build(build: &TermBuild<'_>) -> Self;

    /// Adds `weight * d value / dq` to `grad` and returns the unweighted value.
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64;
}
