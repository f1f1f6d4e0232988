//! Building a goal message from per-chain poses, with every value checked before it is sent.

use cik_schemas::{ChainGoal, Goal, GoalFrame, MAX_CHAINS, PoseError, PoseMsg};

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
