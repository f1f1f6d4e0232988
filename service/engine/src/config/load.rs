//! `Robot`: a robot folder loaded: `cik.toml` read and checked, its URDF built into a model
//! with the overrides applied.

use std::path::{Path, PathBuf};

use super::disabled_pairs::disabled_pairs;
use super::error::RobotLoadError;
use super::schema::{CONFIG_FILE, RobotConfig};
use super::search_path::RobotSearchPath;
use super::srdf::Srdf;
use crate::robot::{ChainSpec, MeshResolver, RobotModel, UrdfLoadError, parse_urdf};

/// A loaded robot: its validated configuration and its kinematic model, limits applied.
#[derive(Debug, Clone)]
pub struct Robot {
    /// Folder the robot was loaded from.
    pub dir: PathBuf,
    /// The configuration.
    pub config: RobotConfig,
    /// The model, with `cik.toml`'s limits applied.
    pub model: RobotModel,
    /// Link pairs the self-collision term never checks (`[self-collision] disable` and the
    /// SRDF's `<disable_collisions>`), by link name.
    pub disabled_pairs: Vec<[String; 2]>,
}

impl Robot {
    /// Loads a robot by name (looked for in `search`) or by path to its folder or to its
    /// `cik.toml`.
    ///
    /// # Errors
    /// [`RobotLoadError`] naming the file and key at fault.
    pub fn load(name_or_path: &str, search: &RobotSearchPath) -> Result<Self, RobotLoadError> {
        let dir = search.resolve(name_or_path)?;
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
        let urdf_err = |source| config.map_urdf_error(&path, &urdf_path, source);
        let urdf_text = std::fs::read_to_string(&urdf_path).map_err(|e| {
            urdf_err(UrdfLoadError::FileNotFound {
                path: urdf_path.clone(),
                reason: e.to_string(),
            })
        })?;
        let urdf = parse_urdf(&urdf_text).map_err(urdf_err)?;
        let meshes = MeshResolver::from_env(urdf_path.parent());
        let model = RobotModel::from_urdf_holding(
            &urdf,
            &meshes,
            &chains,
            Some(&config.joints),
            &config.held_joints,
        )
        .map_err(urdf_err)?;
        let model = config.apply(model, &path)?;
        let srdf_path = config.srdf.as_ref().map(|p| dir.join(p));
        let srdf = srdf_path.as_deref().map(Srdf::from_file).transpose()?;
        let disabled_pairs = disabled_pairs(
            &config,
            &path,
            &model,
            &urdf,
            srdf.as_ref().zip(srdf_path.as_deref()),
        )?;
        Ok(Self {
            dir: dir.to_path_buf(),
            config,
            model,
            disabled_pairs,
        })
    }
}
