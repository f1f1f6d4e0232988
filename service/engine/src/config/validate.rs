//! Validation of `cik.toml`: each value checked on its own, then against the URDF's model;
//! every error names the file and the key.

use std::path::Path;

use super::error::RobotLoadError;
use super::schema::RobotConfig;
use crate::objective::Term;
use crate::robot::{RobotModel, UrdfLoadError};

impl RobotConfig {
    /// Parses and checks `cik.toml` text on its own (without the URDF).
    ///
    /// # Errors
    /// [`RobotLoadError::ConfigParse`], [`RobotLoadError::InvalidValue`],
    /// [`RobotLoadError::UnknownTerm`] or [`RobotLoadError::JointCountMismatch`].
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
        for (joint, v) in &self.held_joints {
            if !v.is_finite() {
                return Err(invalid(
                    &format!("held-joints.{joint}"),
                    "must be a finite number".into(),
                ));
            }
        }
        for (i, [a, b]) in self.self_collision.disable.iter().enumerate() {
            if a == b {
                return Err(invalid(
                    &format!("self-collision.disable[{i}]"),
                    format!("pairs link `{a}` with itself"),
                ));
            }
        }
        for (link, r) in &self.collision.radius_m {
            if !radius_ok(*r) {
                return Err(invalid(
                    &format!("collision.radius-m.{link}"),
                    "must be a positive number".into(),
                ));
            }
        }
        for (link, o) in &self.collision.link {
            let key = format!("collision.link.{link}");
            let point_ok = |p: Option<[f64; 3]>| p.is_none_or(|p| p.iter().all(|v| v.is_finite()));
            if o.radius_m.is_some_and(|r| !radius_ok(r)) {
                return Err(invalid(
                    &format!("{key}.radius-m"),
                    "must be a positive number".into(),
                ));
            }
            if !point_ok(o.a_m) || !point_ok(o.b_m) {
                return Err(invalid(&key, "a-m and b-m must be finite".into()));
            }
            if o.a_m.is_some() != o.b_m.is_some() {
                return Err(invalid(
                    &key,
                    "a-m and b-m are given together or not at all".into(),
                ));
            }
            if o.a_m.is_none() && o.radius_m.is_none() {
                return Err(invalid(&key, "needs a-m and b-m, radius-m, or both".into()));
            }
        }
        if let Some(key) = self.weights.unknown_key() {
            return Err(RobotLoadError::UnknownTerm {
                path: path.to_path_buf(),
                key: format!("weights.{key}"),
                valid: Term::ALL.map(Term::name).join(", "),
            });
        }
        for (key, w) in &self.weights.0 {
            if !(w.is_finite() && *w >= 0.0) {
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
    pub(super) fn map_urdf_error(
        &self,
        path: &Path,
        urdf: &Path,
        e: UrdfLoadError,
    ) -> RobotLoadError {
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
            UrdfLoadError::HeldJointUnknown { ref joint }
            | UrdfLoadError::HeldJointOnChain { ref joint }
            | UrdfLoadError::HeldJointNotModelled { ref joint }
            | UrdfLoadError::HeldJointValue { ref joint, .. } => RobotLoadError::InvalidValue {
                path: path.to_path_buf(),
                key: format!("held-joints.{joint}"),
                reason: e.to_string(),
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
    pub(super) fn apply(
        &self,
        mut model: RobotModel,
        path: &Path,
    ) -> Result<RobotModel, RobotLoadError> {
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
        let radius_keys = self.collision.radius_m.keys().map(|l| (l, "radius-m."));
        let link_keys = self.collision.link.keys().map(|l| (l, "link."));
        for (link, table) in radius_keys.chain(link_keys) {
            if model.link_id(link).is_none() {
                return Err(RobotLoadError::MissingLink {
                    path: path.to_path_buf(),
                    key: format!("collision.{table}{link}"),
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
}
