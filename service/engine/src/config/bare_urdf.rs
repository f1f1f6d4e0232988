//! Bare URDFs: a robot without `cik.toml`, its chain told from the URDF's tree (see
//! `chain_guess`) or from an SRDF's end effector, its start from the SRDF's home state.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::chain_guess::{arm_tip, root};
use super::disabled_pairs::disabled_pairs;
use super::error::RobotLoadError;
use super::load::Robot;
use super::schema::{
    ChainConfig, CollisionConfig, RobotConfig, SelfCollisionConfig, WeightsConfig,
};
use super::srdf::Srdf;
use crate::robot::{ChainSpec, MeshResolver, RobotModel, UrdfLoadError, parse_urdf};

impl Robot {
    /// Loads a bare URDF (no `cik.toml`, no SRDF). See [`Robot::from_urdf_with_srdf`].
    ///
    /// # Errors
    /// [`RobotLoadError`] for an unreadable URDF or an ambiguous chain.
    pub fn from_urdf(
        path: &Path,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Self, RobotLoadError> {
        Self::from_urdf_with_srdf(path, base, tip, None)
    }

    /// Loads a bare URDF (no `cik.toml`), with an optional SRDF beside it.
    ///
    /// The chain runs from `base` (default: the URDF's root link) to `tip` (default: the
    /// SRDF's `<end_effector parent_link>`, else the arm's last moving link: the end of the
    /// longest path of movable joints below the base, not counting gripper branches whose
    /// motions are all prismatic or mimic joints). Joints base to tip; the start is the SRDF's
    /// group state `home`, `ready` or `default` (the first there is) for the joints it names,
    /// zero for the others, clamped into the limits; the URDF's velocity limits; default
    /// weights; the SRDF's `<disable_collisions>` pairs never checked.
    ///
    /// # Errors
    /// [`RobotLoadError`] for an unreadable URDF or SRDF, an SRDF naming a link the URDF
    /// lacks, or an ambiguous chain (naming the candidate links).
    pub fn from_urdf_with_srdf(
        path: &Path,
        base: Option<&str>,
        tip: Option<&str>,
        srdf_path: Option<&Path>,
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
        let parsed = parse_urdf(&text).map_err(urdf_err)?;
        let srdf = srdf_path.map(Srdf::from_file).transpose()?;
        if let (Some(srdf), Some(p)) = (&srdf, srdf_path) {
            let links = parsed.links.iter().map(|l| l.name.as_str()).collect();
            srdf.check_links(&links, p)?;
        }
        let ambiguous = |reason: String| RobotLoadError::AmbiguousChain {
            path: path.to_path_buf(),
            reason,
        };
        let base = match base {
            Some(b) => b.to_string(),
            None => root(&parsed)
                .map_err(|roots| ambiguous(format!("roots {roots:?}; give the base link")))?,
        };
        let srdf_tips: Vec<&str> =
            srdf.iter()
                .flat_map(|s| &s.end_effectors)
                .fold(Vec::new(), |mut tips, e| {
                    if !tips.contains(&e.parent_link.as_str()) {
                        tips.push(e.parent_link.as_str());
                    }
                    tips
                });
        let tip = match (tip, srdf_tips.as_slice()) {
            (Some(t), _) => t.to_string(),
            (None, [one]) => (*one).to_string(),
            (None, []) => arm_tip(&parsed, &base).map_err(|tied| {
                if tied.is_empty() {
                    ambiguous(format!("no movable joint below `{base}`"))
                } else {
                    ambiguous(format!(
                        "arms end at links {tied:?} with as many moving joints; give the tip link"
                    ))
                }
            })?,
            (None, many) => {
                return Err(ambiguous(format!(
                    "the SRDF's end effectors hang from links {many:?}; give the tip link"
                )));
            }
        };
        let chain = [ChainSpec::new(&base, &tip)];
        let meshes = MeshResolver::from_env(path.parent());
        let model =
            RobotModel::from_urdf_with_meshes(&parsed, &meshes, &chain, None).map_err(urdf_err)?;
        let home = srdf.as_ref().and_then(Srdf::start_state);
        let start = model
            .joints()
            .iter()
            .map(|j| {
                let given = home.and_then(|s| s.joints.iter().find(|(n, _)| *n == j.name));
                given.map_or(0.0, |(_, v)| *v).clamp(j.lower, j.upper)
            })
            .collect();
        let config = RobotConfig {
            name: parsed.name.clone(),
            urdf: path.file_name().map(PathBuf::from).unwrap_or_default(),
            joints: model.joints().iter().map(|j| j.name.clone()).collect(),
            start,
            velocity_limits_rad_s: None,
            joint_limits_rad: BTreeMap::new(),
            chain: vec![ChainConfig { base, tip }],
            held_joints: BTreeMap::new(),
            srdf: srdf_path.map(Path::to_path_buf),
            self_collision: SelfCollisionConfig::default(),
            collision: CollisionConfig::default(),
            weights: WeightsConfig::default(),
            scene: Vec::new(),
        };
        let disabled_pairs =
            disabled_pairs(&config, path, &model, &parsed, srdf.as_ref().zip(srdf_path))?;
        Ok(Self {
            dir: path.parent().unwrap_or(Path::new(".")).to_path_buf(),
            config,
            model,
            disabled_pairs,
        })
    }
}
