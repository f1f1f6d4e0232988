//! A goal's parts as the client takes them (a target per chain, options) and the goal
//! message built from them, with every value checked before it is sent.

use cik_schemas::{
    ChainGoal, Goal, GoalEscape, GoalFrame, MAX_CHAINS, MAX_TERMS, ModeMsg, PoseError, PoseMsg,
};

/// A chain goal: tip position (m) and quaternion `[x, y, z, w]`, in a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainTarget {
    /// Position (m), or offset for [`GoalFrame::RelativeToStart`].
    pub position_m: [f64; 3],
    /// Orientation `[x, y, z, w]` (normalised by the client).
    pub quaternion_xyzw: [f64; 4],
    /// Frame of the two.
    pub frame: GoalFrame,
}

impl ChainTarget {
    /// An absolute target in the base frame.
    #[must_use]
    pub fn absolute(position_m: [f64; 3], quaternion_xyzw: [f64; 4]) -> Self {
        Self {
            position_m,
            quaternion_xyzw,
            frame: GoalFrame::Base,
        }
    }

    /// A target relative to the tip pose at the starting configuration.
    #[must_use]
    pub fn relative(offset_m: [f64; 3], quaternion_xyzw: [f64; 4]) -> Self {
        Self {
            position_m: offset_m,
            quaternion_xyzw,
            frame: GoalFrame::RelativeToStart,
        }
    }
}

/// Optional parts of a goal.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GoalOptions {
    /// Switch the service's mode.
    pub mode: ModeMsg,
    /// Replace the service's weights, in the order of
    /// [`RobotDescription::term_names`](crate::RobotDescription::term_names);
    /// [`RobotDescription::weights_with`](crate::RobotDescription::weights_with) sets them by
    /// name. Entries past the service's term count are ignored.
    pub weights: Option<[f64; MAX_TERMS]>,
    /// Whether the service may escape a dead end toward this goal through a planned way
    /// out: its default (`cik-service --escape`, on unless switched off), on, or off.
    pub escape: GoalEscape,
}

impl GoalOptions {
    /// These options with the escape switched on (`true`) or off for the goal.
    #[must_use]
    pub fn with_escape(mut self, on: bool) -> Self {
        self.escape = if on { GoalEscape::On } else { GoalEscape::Off };
        self
    }
}

/// Why a goal could not be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GoalBuildError {
    /// More chains than [`MAX_CHAINS`].
    #[error("chain index {index} is beyond the capacity of {MAX_CHAINS} chains")]
    ChainIndex {
        /// The index given.
        index: usize,
    },
    /// The pose is unusable: a value not finite, a coordinate too far, or a zero quaternion.
    #[error("goal of chain {chain}: {error}")]
    Pose {
        /// The chain.
        chain: usize,
        /// What is wrong with it.
        #[source]
        error: PoseError,
    },
}

/// Builds a [`Goal`]: set one pose per chain, then [`GoalBuilder::build`].
#[derive(Debug, Clone, Default)]
pub struct GoalBuilder {
    goal: Goal,
}

impl GoalBuilder {
    /// An empty goal.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the pose of `chain`: position (m) and quaternion `[x, y, z, w]`, normalised here.
    ///
    /// # Errors
    /// [`GoalBuildError`] for a chain beyond capacity, or a pose that
    /// [`PoseMsg::normalized`] refuses.
    pub fn chain_pose(
        mut self,
        chain: usize,
        position_m: [f64; 3],
        quaternion_xyzw: [f64; 4],
        frame: GoalFrame,
    ) -> Result<Self, GoalBuildError> {
        if chain >= MAX_CHAINS {
            return Err(GoalBuildError::ChainIndex { index: chain });
        }
        let pose = PoseMsg {
            position_m,
            quaternion_xyzw,
        }
        .normalized()
        .map_err(|error| GoalBuildError::Pose { chain, error })?;
        self.goal.chains[chain] = ChainGoal {
            pose,
            frame: frame as u32,
            reserved: 0,
        };
        self.goal.chain_count = self.goal.chain_count.max(chain as u32 + 1);
        Ok(self)
    }

    /// Switches the escape from dead ends on (`true`) or off for this goal; unset, the
    /// service's default holds.
    #[must_use]
    pub fn escape(mut self, on: bool) -> Self {
        self.goal.escape = if on { GoalEscape::On } else { GoalEscape::Off } as u32;
        self
    }

    /// The goal with its sequence number and sample time (ns, `CLOCK_MONOTONIC`).
    #[must_use]
    pub fn build(mut self, seq: u64, stamp_ns: u64) -> Goal {
        self.goal.seq = seq;
        self.goal.stamp_ns = stamp_ns;
        self.goal
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternions_are_normalised_and_bad_values_rejected() {
        let g = GoalBuilder::new()
            .chain_pose(0, [0.1, 0.2, 0.3], [0.0, 0.0, 0.0, 2.0], GoalFrame::Base)
            .unwrap()
            .build(7, 0);
        assert_eq!(g.chains().len(), 1);
        assert_eq!(g.chains()[0].pose.quaternion_xyzw, [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(g.seq, 7);
        assert_eq!(g.escape, GoalEscape::ServiceDefault as u32);
        let off = GoalBuilder::new().escape(false).build(8, 0);
        assert_eq!(GoalEscape::from_wire(off.escape), Some(GoalEscape::Off));
        let on = GoalBuilder::new().escape(true).build(9, 0);
        assert_eq!(GoalEscape::from_wire(on.escape), Some(GoalEscape::On));
        let nan = GoalBuilder::new().chain_pose(
            0,
            [f64::NAN, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            GoalFrame::Base,
        );
        assert_eq!(
            nan.unwrap_err(),
            GoalBuildError::Pose {
                chain: 0,
                error: PoseError::NotFinite
            }
        );
        let zero = GoalBuilder::new().chain_pose(1, [0.0; 3], [0.0; 4], GoalFrame::Base);
        assert!(matches!(
            zero.unwrap_err(),
            GoalBuildError::Pose {
                chain: 1,
                error: PoseError::ZeroQuaternion { .. }
            }
        ));
        let far = GoalBuilder::new().chain_pose(
            MAX_CHAINS,
            [0.0; 3],
            [0.0, 0.0, 0.0, 1.0],
            GoalFrame::Base,
        );
        assert_eq!(
            far.unwrap_err(),
            GoalBuildError::ChainIndex { index: MAX_CHAINS }
        );
    }
}
