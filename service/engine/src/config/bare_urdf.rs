//! Bare URDFs: a robot without `cik.toml`, its chain guessed from the URDF's tree.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::error::RobotLoadError;
use super::load::Robot;
use super::schema::{ChainConfig, CollisionConfig, RobotConfig, WeightsConfig};
use crate::robot::{ChainSpec, MeshResolver, RobotModel, UrdfLoadError};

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
        let meshes = MeshResolver::from_env(path.parent());
        let model =
            RobotModel::from_urdf_with_meshes(&parsed, &meshes, &chain, None).map_err(urdf_err)?;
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
