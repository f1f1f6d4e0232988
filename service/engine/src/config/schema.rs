//! The `cik.toml` schema: the serde types of a robot package, as written.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Deserialize;

use crate::objective::{Term, Weights};

/// Name of the configuration file inside a robot folder.
pub const CONFIG_FILE: &str = "cik.toml";

/// `cik.toml` as written: what the robot is, how it starts, how fast it may move.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct RobotConfig {
    /// Robot name.
    pub name: String,
    /// URDF file, relative to the folder holding `cik.toml`.
    pub urdf: PathBuf,
    /// Movable joints in configuration order.
    pub joints: Vec<String>,
    /// Starting configuration, one value per joint (rad or m).
    pub start: Vec<f64>,
    /// Velocity limits per joint (rad/s or m/s); when absent the URDF's are used.
    #[serde(default)]
    pub velocity_limits_rad_s: Option<Vec<f64>>,
    /// Position limits overriding the URDF's, by joint name.
    #[serde(default)]
    pub joint_limits_rad: BTreeMap<String, [f64; 2]>,
    /// Chains from the base link to each end effector.
    pub chain: Vec<ChainConfig>,
    /// Joints off the chains (gripper fingers, mimic joints) held at a position (rad or m),
    /// by joint name; a joint not given is held at zero clamped into its limits.
    #[serde(default)]
    pub held_joints: BTreeMap<String, f64>,
    /// SRDF file, relative to the folder holding `cik.toml`: its `<disable_collisions>`
    /// pairs are never checked for self-collision.
    #[serde(default)]
    pub srdf: Option<PathBuf>,
    /// Self-collision pairs to leave unchecked.
    #[serde(default)]
    pub self_collision: SelfCollisionConfig,
    /// Link capsule radii.
    #[serde(default)]
    pub collision: CollisionConfig,
    /// Default objective weights.
    #[serde(default)]
    pub weights: WeightsConfig,
    /// Benchmark scenes that apply to this robot.
    #[serde(default)]
    pub scene: Vec<SceneConfig>,
}

/// One chain: base link and tip link.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct ChainConfig {
    /// Base link name.
    pub base: String,
    /// Tip (end-effector) link name.
    pub tip: String,
}

/// `[self-collision]`: link pairs the self-collision term never checks, on top of the
/// SRDF's and of those the sampled allowed-collision matrix drops.
#[derive(Debug, Clone, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct SelfCollisionConfig {
    /// Pairs of link names, e.g. `[["forearm_link", "wrist_3_link"]]`.
    #[serde(default)]
    pub disable: Vec<[String; 2]>,
}

/// Radii of the capsules wrapped around links that have no collision geometry.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct CollisionConfig {
    /// Radius for every link not listed (m).
    #[serde(default = "default_radius_m")]
    pub default_radius_m: f64,
    /// Radius per link name (m).
    #[serde(default)]
    pub radius_m: BTreeMap<String, f64>,
    /// Per-link capsule overrides (`[collision.link.NAME]`), applied after the fit.
    #[serde(default)]
    pub link: BTreeMap<String, CapsuleOverride>,
}

/// `[collision.link.NAME]`: the link's capsule set by hand. `a-m` and `b-m` (given together)
/// replace the link's capsules by the one segment, in the link frame; `radius-m` alone keeps
/// the fitted segments and sets their radius.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct CapsuleOverride {
    /// One end of the segment, link frame (m).
    #[serde(default)]
    pub a_m: Option<[f64; 3]>,
    /// The other end, link frame (m).
    #[serde(default)]
    pub b_m: Option<[f64; 3]>,
    /// Radius (m).
    #[serde(default)]
    pub radius_m: Option<f64>,
}

fn default_radius_m() -> f64 {
    0.05
}

impl Default for CollisionConfig {
    fn default() -> Self {
        Self {
            default_radius_m: default_radius_m(),
            radius_m: BTreeMap::new(),
            link: BTreeMap::new(),
        }
    }
}

/// `[weights]` as written in `cik.toml`: a weight per term name ([`Term::name`]); a term not
/// given keeps its default weight. [`RobotConfig::validate`] refuses a key that names no term.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(transparent)]
pub struct WeightsConfig(pub BTreeMap<String, f64>);

impl WeightsConfig {
    /// The weight given for `term`, if any.
    #[must_use]
    pub fn get(&self, term: Term) -> Option<f64> {
        self.0.get(term.name()).copied()
    }

    /// The first key that names no term, if any.
    #[must_use]
    pub fn unknown_key(&self) -> Option<&str> {
        self.0
            .keys()
            .map(String::as_str)
            .find(|k| Term::from_name(k).is_none())
    }

    /// The default weights with the ones given here laid over them. Only keys that name a
    /// term count; a loaded robot's configuration has no other (see
    /// [`WeightsConfig::unknown_key`]).
    #[must_use]
    pub fn to_weights(&self) -> Weights {
        let mut w = Weights::default();
        for term in Term::ALL {
            if let Some(v) = self.get(term) {
                w.set(term, v);
            }
        }
        w
    }
}

/// A named benchmark scene of static obstacles (base frame).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct SceneConfig {
    /// Scene name, e.g. `spheres4`.
    pub name: String,
    /// Spheres.
    #[serde(default)]
    pub sphere: Vec<SphereConfig>,
}

/// A sphere obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct SphereConfig {
    /// Centre in the base frame (m).
    pub center_m: [f64; 3],
    /// Radius (m).
    pub radius_m: f64,
}

impl RobotConfig {
    /// Capsule radius for a link (m).
    #[must_use]
    pub fn link_radius_m(&self, link: &str) -> f64 {
        self.collision
            .radius_m
            .get(link)
            .copied()
            .unwrap_or(self.collision.default_radius_m)
    }
}
