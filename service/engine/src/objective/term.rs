//! The table of objective terms, and what is indexed by term: weights and values.

use super::context::{EvalContext, ObjectiveTerm, TermBuild};
use super::declare::declare_terms;

// The default weights: pose terms dominate, smoothness terms are light (the original
// weighted velocity 7x the pose, which made it lag far behind slow goals). The environment
// weight is small because its groove is steep: at contact a single pair's gradient already
// dwarfs the pose term's largest pull at this weight, while farther away a small weight lets
// the arm pass close to obstacles instead of being held off them (on `cik-bench solve
// --scene spheres4` the mean position error grows with this weight).
declare_terms! {
    // Type,          module (file),    cik.toml key,         weight, reads tip Jacobians;
    /// End-effector position error per chain.
    EePosition,       ee_position,      "ee-position",        50.0,   true;
    /// End-effector orientation error per chain.
    EeOrientation,    ee_orientation,   "ee-orientation",     40.0,   true;
    /// Joint velocity (first difference over the history).
    MinVelocity,      min_velocity,     "min-velocity",       0.7,    false;
    /// Joint acceleration (second difference).
    MinAcceleration,  min_acceleration, "min-acceleration",   0.5,    false;
    /// Joint jerk (third difference).
    MinJerk,          min_jerk,         "min-jerk",           0.3,    false;
    /// Soft penalty near the joint limits.
    JointLimits,      joint_limits,     "joint-limits",       0.5,    false;
    /// Singularity avoidance (manipulability).
    Singularity,      singularity,      "singularity",        0.2,    true;
    /// Self-collision between link capsules.
    SelfCollision,    self_collision,   "self-collision",     50.0,   false;
    /// Environment collision.
    EnvCollision,     env_collision,    "env-collision",      0.001,  false;
    /// Joint-space attraction toward a sub-goal of an escape path (0 unless one is followed).
    JointAttraction,  joint_attraction, "joint-attraction",   0.0,    false;
    /// A redundant arm's self-motion: the joint step's share in the tips' null space. At 0.1:
    /// at 0.03 the coasting stops too, but hubo8's noisy lissajous (period 400) drifted into
    /// its joint limits in 14 of 16 noise seeds (3.6-6.2 mm), at 0.1 in 2 (7 without the term).
    NullVelocity,     null_velocity,    "null-velocity",      0.1,    false;
}

impl Term {
    /// The term of a kebab-case name (see [`Term::name`]), if any.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// One weight per term; a weight of zero switches the term off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights(pub [f64; Term::COUNT]);

impl Default for Weights {
    /// The default weights of the term table ([`Term::DEFAULT_WEIGHTS`]).
    fn default() -> Self {
        Self(Term::DEFAULT_WEIGHTS)
    }
}

impl Weights {
    /// Weight of a term.
    #[must_use]
    pub fn get(&self, term: Term) -> f64 {
        self.0[term as usize]
    }

    /// Sets the weight of a term.
    pub fn set(&mut self, term: Term, weight: f64) {
        self.0[term as usize] = weight;
    }

    /// Whether every weight is finite and non-negative.
    #[must_use]
    pub fn is_valid(&self) -> bool {
        self.0.iter().all(|w| w.is_finite() && *w >= 0.0)
    }
}

/// Unweighted value of every term at one configuration (0 for terms switched off).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TermValues(pub [f64; Term::COUNT]);

impl TermValues {
    /// Value of a term.
    #[must_use]
    pub fn get(&self, term: Term) -> f64 {
        self.0[term as usize]
    }
}
