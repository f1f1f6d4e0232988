//! The robot a service solves for, as the client hands it out: names, limits, chains and the
//! objective's terms with their default weights.

use cik_schemas::{MAX_CHAINS, MAX_TERMS, NameMsg, PoseMsg, RobotInfo};

use crate::error::{LinkNameError, TermNameError};

/// The robot a service solves for.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDescription {
    /// Robot name.
    pub name: String,
    /// Joint names in configuration order.
    pub joint_names: Vec<String>,
    /// Lower limits (rad or m).
    pub lower: Vec<f64>,
    /// Upper limits (rad or m).
    pub upper: Vec<f64>,
    /// Velocity limits (rad/s or m/s).
    pub velocity: Vec<f64>,
    /// Starting configuration.
    pub start: Vec<f64>,
    /// Chains as (base link, tip link).
    pub chains: Vec<(String, String)>,
    /// Pose of each chain's tip at the starting configuration (base frame): what goals
    /// relative to the start are offsets from.
    pub start_tip_poses: Vec<PoseMsg>,
    /// Names of the objective terms (kebab-case, as in `cik.toml`'s `[weights]`), in the
    /// order of [`GoalOptions::weights`](crate::GoalOptions::weights).
    pub term_names: Vec<String>,
    /// The weights the service started with, one per entry of `term_names`.
    pub default_weights: Vec<f64>,
    /// The robot's links (its first 64), in the order of a touch mask's bits
    /// ([`Client::allow_touch`](crate::Client::allow_touch)).
    pub link_names: Vec<String>,
}

fn text(n: &NameMsg) -> String {
    n.as_str().to_string()
}

impl RobotDescription {
    /// The description in a status message; counts beyond the capacities are clamped.
    pub(crate) fn from_wire(r: &RobotInfo) -> Self {
        let n = (r.dof as usize).min(r.lower.len());
        let c = (r.chain_count as usize).min(MAX_CHAINS);
        Self {
            name: text(&r.name),
            joint_names: r.joint_names[..n].iter().map(text).collect(),
            lower: r.lower[..n].to_vec(),
            upper: r.upper[..n].to_vec(),
            velocity: r.velocity[..n].to_vec(),
            start: r.start[..n].to_vec(),
            chains: r.chains[..c]
                .iter()
                .map(|ch| (text(&ch.base), text(&ch.tip)))
                .collect(),
            start_tip_poses: r.chains[..c].iter().map(|ch| ch.start_tip_pose).collect(),
            term_names: r.term_names().iter().map(text).collect(),
            default_weights: r.default_weights().to_vec(),
            link_names: r.link_names().iter().map(text).collect(),
        }
    }

    /// The touch mask of these links (bit `i` for `link_names[i]`).
    ///
    /// # Errors
    /// [`LinkNameError`] for a name that is not one of [`RobotDescription::link_names`].
    pub fn link_mask<'a>(
        &self,
        names: impl IntoIterator<Item = &'a str>,
    ) -> Result<u64, LinkNameError> {
        names.into_iter().try_fold(0u64, |mask, name| {
            let index = self
                .link_names
                .iter()
                .position(|l| l == name)
                .ok_or_else(|| LinkNameError {
                    name: name.to_string(),
                    links: self.link_names.clone(),
                })?;
            Ok(mask | (1 << index))
        })
    }

    /// Degrees of freedom.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// The default weights with the named ones replaced, for
    /// [`GoalOptions::weights`](crate::GoalOptions::weights): `[("min-velocity", 2.0)]`
    /// changes that term only (entries past the service's terms are 0).
    ///
    /// # Errors
    /// [`TermNameError`] for a name that is not one of [`RobotDescription::term_names`].
    pub fn weights_with<'a>(
        &self,
        named: impl IntoIterator<Item = (&'a str, f64)>,
    ) -> Result<[f64; MAX_TERMS], TermNameError> {
        let mut weights = [0.0; MAX_TERMS];
        weights[..self.default_weights.len()].copy_from_slice(&self.default_weights);
        for (name, weight) in named {
            let index = self
                .term_names
                .iter()
                .position(|t| t == name)
                .ok_or_else(|| TermNameError {
                    name: name.to_string(),
                    terms: self.term_names.clone(),
                })?;
            weights[index] = weight;
        }
        Ok(weights)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot() -> RobotDescription {
        let mut info = RobotInfo {
            term_count: 9,
            ..RobotInfo::default()
        };
        for (i, slot) in info.term_names.iter_mut().enumerate() {
            *slot = NameMsg::new(&format!("term-{i}"));
        }
        info.default_weights = [1.0; MAX_TERMS];
        RobotDescription::from_wire(&info)
    }

    #[test]
    fn named_weights_are_laid_over_the_defaults() {
        let r = robot();
        assert_eq!(r.term_names.len(), 9);
        assert_eq!(r.default_weights.len(), 9);
        let w = r.weights_with([("term-2", 5.0)]).unwrap();
        assert_eq!(w[2], 5.0);
        assert_eq!(w.iter().filter(|v| **v == 1.0).count(), 8);
        assert!(w[9..].iter().all(|v| *v == 0.0), "{w:?}");
        let e = r.weights_with([("term-12", 1.0)]).unwrap_err();
        assert_eq!(e.name, "term-12", "a name past term_count is no term");
        let e = r.weights_with([("nope", 1.0)]).unwrap_err();
        assert_eq!(e.name, "nope");
        assert!(e.to_string().contains("term-0, term-1"), "{e}");
    }
}
