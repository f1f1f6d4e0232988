//! The self-collision pairs a robot disables: `cik.toml`'s `[self-collision] disable` and
//! its SRDF's `<disable_collisions>`, checked against the URDF and the model.

use std::collections::HashSet;
use std::path::Path;

use super::error::RobotLoadError;
use super::schema::RobotConfig;
use super::srdf::Srdf;
use crate::robot::RobotModel;

/// The disabled pairs of `config` and `srdf`, each a pair of model link names, in that order,
/// without repeats.
///
/// A `cik.toml` pair must name links of the model. An SRDF pair must name links of the URDF
/// (an SRDF often carries the links of variants of the robot, all in its URDF); a pair with a
/// link the model leaves out (a link off the modelled subtree) is dropped.
///
/// # Errors
/// [`RobotLoadError::MissingLink`] naming the `cik.toml` key, or [`RobotLoadError::Srdf`].
pub(super) fn disabled_pairs(
    config: &RobotConfig,
    config_path: &Path,
    model: &RobotModel,
    urdf: &urdf_rs::Robot,
    srdf: Option<(&Srdf, &Path)>,
) -> Result<Vec<[String; 2]>, RobotLoadError> {
    let mut out: Vec<[String; 2]> = Vec::new();
    let mut push = |a: &str, b: &str| {
        let pair = if a <= b { [a, b] } else { [b, a] };
        if !out.iter().any(|p| p[0] == pair[0] && p[1] == pair[1]) {
            out.push(pair.map(str::to_string));
        }
    };
    for (i, pair) in config.self_collision.disable.iter().enumerate() {
        for link in pair {
            if model.link_id(link).is_none() {
                return Err(RobotLoadError::MissingLink {
                    path: config_path.to_path_buf(),
                    key: format!("self-collision.disable[{i}]"),
                    link: link.clone(),
                });
            }
        }
        push(&pair[0], &pair[1]);
    }
    if let Some((srdf, path)) = srdf {
        let urdf_links: HashSet<&str> = urdf.links.iter().map(|l| l.name.as_str()).collect();
        srdf.check_links(&urdf_links, path)?;
        for p in &srdf.disabled {
            if model.link_id(&p.link1).is_some() && model.link_id(&p.link2).is_some() {
                push(&p.link1, &p.link2);
            }
        }
    }
    Ok(out)
}
