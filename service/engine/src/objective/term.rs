//! The list of objective terms, their weights and their values, as fixed-size arrays.

use crate::config::WeightsConfig;

/// An objective term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(usize)]
pub enum Term {
    /// End-effector position error per chain.
    EePosition = 0,
    /// End-effector orientation error per chain.
    EeOrientation,
    /// Joint velocity (first difference over the history).
    MinVelocity,
    /// Joint acceleration (second difference).
    MinAcceleration,
    /// Joint jerk (third difference).
    MinJerk,
    /// Soft penalty near the joint limits.
    JointLimits,
    /// Singularity avoidance (manipulability).
    Singularity,
    /// Self-collision between link capsules.
    SelfCollision,
    /// Environment collision.
    EnvCollision,
}

impl Term {
    /// Number of terms.
    pub const COUNT: usize = 9;

    /// Every term, in index order.
    pub const ALL: [Self; Self::COUNT] = [
        Self::EePosition,
        Self::EeOrientation,
        Self::MinVelocity,
        Self::MinAcceleration,
        Self::MinJerk,
        Self::JointLimits,
        Self::Singularity,
        Self::SelfCollision,
        Self::EnvCollision,
    ];

    /// The kebab-case name used in `cik.toml` and reports.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::EePosition => "ee-position",
            Self::EeOrientation => "ee-orientation",
            Self::MinVelocity => "min-velocity",
            Self::MinAcceleration => "min-acceleration",
            Self::MinJerk => "min-jerk",
            Self::JointLimits => "joint-limits",
            Self::Singularity => "singularity",
            Self::SelfCollision => "self-collision",
            Self::EnvCollision => "env-collision",
        }
    }
}

/// One weight per term; a weight of zero switches the term off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights(pub [f64; Term::COUNT]);

impl Default for Weights {
    /// Our defaults: pose terms dominate, smoothness terms are light (the original weighted
    /// velocity 7x the pose, which made it lag far behind slow goals). The environment
    /// weight is small because its groove is steep: at contact a single pair's gradient is
    /// about 15x the pose term's largest pull even at 0.001, while farther away it lets the
    /// arm pass close to obstacles instead of being held off them (measured on BENCH.md's
    /// spheres4 scene: 3.5 cm mean position error at 0.001, 11 cm at 0.02, 29 cm at 5).
    fn default() -> Self {
        let mut w = [0.0; Term::COUNT];
        w[Term::EePosition as usize] = 50.0;
        w[Term::EeOrientation as usize] = 40.0;
        w[Term::MinVelocity as usize] = 0.7;
        w[Term::MinAcceleration as usize] = 0.5;
        w[Term::MinJerk as usize] = 0.3;
        w[Term::JointLimits as usize] = 0.5;
        w[Term::Singularity as usize] = 0.2;
        w[Term::SelfCollision as usize] = 50.0;
        w[Term::EnvCollision as usize] = 0.001;
        Self(w)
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

    /// The defaults with `cik.toml`'s values laid over them.
    #[must_use]
    pub fn from_config(config: &WeightsConfig) -> Self {
        let mut w = Self::default();
        let given = [
            config.ee_position,
            config.ee_orientation,
            config.min_velocity,
            config.min_acceleration,
            config.min_jerk,
            config.joint_limits,
            config.singularity,
            config.self_collision,
            config.env_collision,
        ];
        for (slot, value) in w.0.iter_mut().zip(given) {
            if let Some(v) = value {
                *slot = v;
            }
        }
        w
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
