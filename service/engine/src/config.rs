//! The robot package: `robots/<name>/cik.toml` parsed, validated against its URDF, and loaded.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::robot::{ChainSpec, RobotModel, UrdfLoadError};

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
}

fn default_radius_m() -> f64 {
    0.05
}

impl Default for CollisionConfig {
    fn default() -> Self {
        Self {
            default_radius_m: default_radius_m(),
            radius_m: BTreeMap::new(),
        }
    }
}

/// Objective weights as written in `cik.toml`; an absent key keeps the solver's default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct WeightsConfig {
    /// End-effector position.
    pub ee_position: Option<f64>,
    /// End-effector orientation.
    pub ee_orientation: Option<f64>,
    /// Joint velocity.
    pub min_velocity: Option<f64>,
    /// Joint acceleration.
    pub min_acceleration: Option<f64>,
    /// Joint jerk.
    pub min_jerk: Option<f64>,
    /// Soft joint limits.
    pub joint_limits: Option<f64>,
    /// Singularity avoidance.
    pub singularity: Option<f64>,
    /// Self-collision.
    pub self_collision: Option<f64>,
    /// Environment collision.
    pub env_collision: Option<f64>,
}

impl WeightsConfig {
    fn entries(&self) -> [(&'static str, Option<f64>); 9] {
        [
            ("ee-position", self.ee_position),
            ("ee-orientation", self.ee_orientation),
            ("min-velocity", self.min_velocity),
            ("min-acceleration", self.min_acceleration),
            ("min-jerk", self.min_jerk),
            ("joint-limits", self.joint_limits),
            ("singularity", self.singularity),
            ("self-collision", self.self_collision),
            ("env-collision", self.env_collision),
        ]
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

/// Why a robot folder could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotLoadError {
    /// No robot of that name in the search path, and no such file or folder.
    #[error("robot `{name}` not found (looked in: {searched})")]
    NotFound {
        /// What was asked for.
        name: String,
        /// Folders searched.
        searched: String,
    },
    /// `cik.toml` cannot be read.
    #[error("cannot read {path}: {reason}")]
    ConfigUnreadable {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        reason: String,
    },
    /// `cik.toml` is not valid TOML or has an unknown or missing key.
    #[error("{path}: {message}")]
    ConfigParse {
        /// The file.
        path: PathBuf,
        /// The parser's message, naming the key.
        message: String,
    },
    /// A key has a value that makes no sense.
    #[error("{path}: `{key}` is invalid: {reason}")]
    InvalidValue {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// Why.
        reason: String,
    },
    /// A per-joint list has the wrong number of entries.
    #[error("{path}: `{key}` has {found} entries, expected {expected} (one per joint)")]
    JointCountMismatch {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// Joints in the robot.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// A key names a link that the URDF chain does not have.
    #[error("{path}: `{key}` names link `{link}`, which is not on the robot's chains")]
    MissingLink {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// The link.
        link: String,
    },
    /// A key names a joint that is not a movable joint of the robot.
    #[error("{path}: `{key}` names joint `{joint}`, which is not a movable joint of the chains")]
    UnknownJoint {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// The joint.
        joint: String,
    },
    /// A bare URDF names no single chain: give the base or tip link.
    #[error("{path}: cannot tell the chain: {reason}")]
    AmbiguousChain {
        /// The URDF file.
        path: PathBuf,
        /// What is ambiguous (the candidate links).
        reason: String,
    },
    /// The URDF could not be loaded.
    #[error("{path}: {source}")]
    Urdf {
        /// The URDF file.
        path: PathBuf,
        /// What went wrong.
        source: UrdfLoadError,
    },
}

/// A loaded robot: its validated configuration and its kinematic model, limits applied.
#[derive(Debug, Clone)]
pub struct Robot {
    /// Folder the robot was loaded from.
    pub dir: PathBuf,
    /// The configuration.
    pub config: RobotConfig,
    /// The model, with `cik.toml`'s limits applied.
    pub model: RobotModel,
}

impl Robot {
    /// Loads a robot by name (searched in [`robot_search_path`]) or by path to its folder or
    /// to its `cik.toml`.
    ///
    /// # Errors
    /// [`RobotLoadError`] naming the file and key at fault.
    pub fn load(name_or_path: &str) -> Result<Self, RobotLoadError> {
        let dir = resolve_robot_dir(name_or_path)?;
        Self::from_dir(&dir)
    }

    /// Loads the robot in `dir` (which holds `cik.toml`).
    ///
    /// # Errors
    /// [`RobotLoadError`] naming the file and key at fault.
    pub fn from_dir(dir: &Path) -> Result<Self, RobotLoadError> {
        let path = dir.join(CONFIG_FILE);
        let text =
            std::fs::read_to_string(&path).map_err(|e| RobotLoadError::ConfigUnreadable {
                path: path.clone(),
                reason: e.to_string(),
            })?;
        let config = RobotConfig::parse(&text, &path)?;
        let urdf_path = dir.join(&config.urdf);
        let chains: Vec<ChainSpec> = config
            .chain
            .iter()
            .map(|c| ChainSpec::new(&c.base, &c.tip))
            .collect();
        let model = RobotModel::from_urdf_file(&urdf_path, &chains, Some(&config.joints))
            .map_err(|source| config.map_urdf_error(&path, &urdf_path, source))?;
        let model = config.apply(model, &path)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            config,
            model,
        })
    }
}

impl Robot {
    /// Loads a bare URDF (no `cik.toml`): the chain runs from `base` (default: the URDF's
    /// root link) to `tip` (default: the only leaf below the base); joints base to tip, start
    /// at zero clamped into the limits, the URDF's velocity limits, default weights.
    ///
    /// # Errors
    /// [`RobotLoadError`] for an unreadable URDF or an ambiguous chain.
    pub fn from_urdf(
        path: &Path,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Self, RobotLoadError> {
        let urdf_err = |source| RobotLoadError::Urdf {
            path: path.to_path_buf(),
            source,
        };
        let text = std::fs::read_to_string(path).map_err(|e| {
            urdf_err(UrdfLoadError::FileNotFound {
                path: path.to_path_buf(),
                reason: e.to_string(),
            })
        })?;
        let parsed = urdf_rs::read_from_string(&text).map_err(|e| {
            urdf_err(UrdfLoadError::Parse {
                message: e.to_string(),
            })
        })?;
        let is_child = |l: &str| parsed.joints.iter().any(|j| j.child.link == l);
        let is_parent = |l: &str| parsed.joints.iter().any(|j| j.parent.link == l);
        let ambiguous = |reason: String| RobotLoadError::AmbiguousChain {
            path: path.to_path_buf(),
            reason,
        };
        let base = match base {
            Some(b) => b.to_string(),
            None => {
                let roots: Vec<&str> = parsed
                    .links
                    .iter()
                    .map(|l| l.name.as_str())
                    .filter(|l| !is_child(l))
                    .collect();
                match roots.as_slice() {
                    [one] => (*one).to_string(),
                    _ => return Err(ambiguous(format!("roots {roots:?}; give the base link"))),
                }
            }
        };
        let tip = match tip {
            Some(t) => t.to_string(),
            None => {
                let below = |leaf: &str| {
                    let mut cur = leaf.to_string();
                    loop {
                        if cur == base {
                            return true;
                        }
                        match parsed.joints.iter().find(|j| j.child.link == cur) {
                            Some(j) => cur = j.parent.link.clone(),
                            None => return false,
                        }
                    }
                };
                let leaves: Vec<&str> = parsed
                    .links
                    .iter()
                    .map(|l| l.name.as_str())
                    .filter(|l| !is_parent(l) && below(l) && *l != base)
                    .collect();
                match leaves.as_slice() {
                    [one] => (*one).to_string(),
                    _ => return Err(ambiguous(format!("leaves {leaves:?}; give the tip link"))),
                }
            }
        };
        let chain = [ChainSpec::new(&base, &tip)];
        let model = RobotModel::from_urdf(&parsed, &chain, None).map_err(urdf_err)?;
        let start = model
            .joints()
            .iter()
            .map(|j| 0.0f64.clamp(j.lower, j.upper))
            .collect();
        let config = RobotConfig {
            name: parsed.name.clone(),
            urdf: path.file_name().map(PathBuf::from).unwrap_or_default(),
            joints: model.joints().iter().map(|j| j.name.clone()).collect(),
            start,
            velocity_limits_rad_s: None,
            joint_limits_rad: BTreeMap::new(),
            chain: vec![ChainConfig { base, tip }],
            collision: CollisionConfig::default(),
            weights: WeightsConfig::default(),
            scene: Vec::new(),
        };
        Ok(Self {
            dir: path.parent().unwrap_or(Path::new(".")).to_path_buf(),
            config,
            model,
        })
    }
}

impl RobotConfig {
    /// Parses and checks `cik.toml` text on its own (without the URDF).
    ///
    /// # Errors
    /// [`RobotLoadError::ConfigParse`], [`RobotLoadError::InvalidValue`] or
    /// [`RobotLoadError::JointCountMismatch`].
    pub fn parse(text: &str, path: &Path) -> Result<Self, RobotLoadError> {
        let config: Self = toml::from_str(text).map_err(|e| RobotLoadError::ConfigParse {
            path: path.to_path_buf(),
            message: e.to_string().trim().to_string(),
        })?;
        config.validate(path)?;
        Ok(config)
    }

    /// Checks every value that can be checked without the URDF.
    ///
    /// # Errors
    /// The first bad key, as [`RobotLoadError`].
    pub fn validate(&self, path: &Path) -> Result<(), RobotLoadError> {
        let invalid = |key: &str, reason: String| RobotLoadError::InvalidValue {
            path: path.to_path_buf(),
            key: key.to_string(),
            reason,
        };
        let count = |key: &str, found: usize| RobotLoadError::JointCountMismatch {
            path: path.to_path_buf(),
            key: key.to_string(),
            expected: self.joints.len(),
            found,
        };
        if self.joints.is_empty() {
            return Err(invalid("joints", "lists no joint".into()));
        }
        if self.chain.is_empty() {
            return Err(invalid("chain", "no [[chain]] given".into()));
        }
        if self.start.len() != self.joints.len() {
            return Err(count("start", self.start.len()));
        }
        if let Some(i) = self.start.iter().position(|v| !v.is_finite()) {
            return Err(invalid("start", format!("entry {i} is not finite")));
        }
        if let Some(v) = &self.velocity_limits_rad_s {
            if v.len() != self.joints.len() {
                return Err(count("velocity-limits-rad-s", v.len()));
            }
            if let Some(i) = v.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(invalid(
                    "velocity-limits-rad-s",
                    format!("entry {i} is not a positive number"),
                ));
            }
        }
        for (joint, [lo, hi]) in &self.joint_limits_rad {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(invalid(
                    &format!("joint-limits-rad.{joint}"),
                    format!("[{lo}, {hi}] is not an interval"),
                ));
            }
        }
        let radius_ok = |r: f64| r.is_finite() && r > 0.0;
        if !radius_ok(self.collision.default_radius_m) {
            return Err(invalid(
                "collision.default-radius-m",
                "must be a positive number".into(),
            ));
        }
        for (link, r) in &self.collision.radius_m {
            if !radius_ok(*r) {
                return Err(invalid(
                    &format!("collision.radius-m.{link}"),
                    "must be a positive number".into(),
                ));
            }
        }
        for (key, w) in self.weights.entries() {
            if let Some(w) = w
                && !(w.is_finite() && w >= 0.0)
            {
                return Err(invalid(
                    &format!("weights.{key}"),
                    "must be a non-negative number".into(),
                ));
            }
        }
        for scene in &self.scene {
            for (i, s) in scene.sphere.iter().enumerate() {
                if !(s.center_m.iter().all(|v| v.is_finite()) && radius_ok(s.radius_m)) {
                    return Err(invalid(
                        &format!("scene.{}.sphere[{i}]", scene.name),
                        "needs a finite centre and a positive radius".into(),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Maps a model-building error to the `cik.toml` key that caused it.
    fn map_urdf_error(&self, path: &Path, urdf: &Path, e: UrdfLoadError) -> RobotLoadError {
        match e {
            UrdfLoadError::LinkNotFound { link } => {
                let key = self
                    .chain
                    .iter()
                    .enumerate()
                    .find_map(|(i, c)| {
                        if c.base == link {
                            Some(format!("chain[{i}].base"))
                        } else if c.tip == link {
                            Some(format!("chain[{i}].tip"))
                        } else {
                            None
                        }
                    })
                    .unwrap_or_else(|| "chain".into());
                RobotLoadError::MissingLink {
                    path: path.to_path_buf(),
                    key,
                    link,
                }
            }
            UrdfLoadError::UnknownJoint { joint } => RobotLoadError::UnknownJoint {
                path: path.to_path_buf(),
                key: "joints".into(),
                joint,
            },
            UrdfLoadError::JointCountMismatch { expected, found } => {
                RobotLoadError::JointCountMismatch {
                    path: path.to_path_buf(),
                    key: "joints".into(),
                    expected,
                    found,
                }
            }
            source => RobotLoadError::Urdf {
                path: urdf.to_path_buf(),
                source,
            },
        }
    }

    /// Applies the overrides of `cik.toml` to the model and checks names against it.
    fn apply(&self, mut model: RobotModel, path: &Path) -> Result<RobotModel, RobotLoadError> {
        for (joint, [lo, hi]) in &self.joint_limits_rad {
            let dof = model
                .joint_index(joint)
                .ok_or_else(|| RobotLoadError::UnknownJoint {
                    path: path.to_path_buf(),
                    key: format!("joint-limits-rad.{joint}"),
                    joint: joint.clone(),
                })?;
            model.set_joint_limits(dof, *lo, *hi);
        }
        if let Some(v) = &self.velocity_limits_rad_s {
            for (dof, v) in v.iter().enumerate() {
                model.set_velocity_limit(dof, *v);
            }
        }
        for link in self.collision.radius_m.keys() {
            if model.link_id(link).is_none() {
                return Err(RobotLoadError::MissingLink {
                    path: path.to_path_buf(),
                    key: format!("collision.radius-m.{link}"),
                    link: link.clone(),
                });
            }
        }
        for (dof, (joint, q)) in model.joints().iter().zip(&self.start).enumerate() {
            if *q < joint.lower || *q > joint.upper {
                return Err(RobotLoadError::InvalidValue {
                    path: path.to_path_buf(),
                    key: format!("start[{dof}]"),
                    reason: format!(
                        "{q} is outside the limits [{}, {}] of `{}`",
                        joint.lower, joint.upper, joint.name
                    ),
                });
            }
        }
        Ok(model)
    }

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

/// Folders searched for robots by name: `$CIK_ROBOTS_DIR` (if set), `./robots`, then the
/// `robots/` folder of the source tree this crate was built from.
#[must_use]
pub fn robot_search_path() -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    if let Some(d) = std::env::var_os("CIK_ROBOTS_DIR") {
        dirs.push(PathBuf::from(d));
    }
    dirs.push(PathBuf::from("robots"));
    dirs.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots"));
    dirs
}

/// Resolves a robot name or path to the folder holding its `cik.toml`.
///
/// # Errors
/// [`RobotLoadError::NotFound`] listing the folders searched.
pub fn resolve_robot_dir(name_or_path: &str) -> Result<PathBuf, RobotLoadError> {
    let direct = Path::new(name_or_path);
    if direct.is_file() && direct.file_name().is_some_and(|f| f == CONFIG_FILE) {
        return Ok(direct.parent().unwrap_or(Path::new(".")).to_path_buf());
    }
    if direct.join(CONFIG_FILE).is_file() {
        return Ok(direct.to_path_buf());
    }
    let search = robot_search_path();
    if !name_or_path.contains('/') {
        for d in &search {
            let candidate = d.join(name_or_path);
            if candidate.join(CONFIG_FILE).is_file() {
                return Ok(candidate);
            }
        }
    }
    Err(RobotLoadError::NotFound {
        name: name_or_path.into(),
        searched: search
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
    })
}
