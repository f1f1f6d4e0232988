//! Building a goal message from per-chain poses, with every value checked before it is sent.

use cik_schemas::{ChainGoal, Goal, GoalFrame, MAX_CHAINS, PoseMsg};

/// Why a goal could not be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GoalBuildError {
    /// More chains than [`MAX_CHAINS`].
    #[error("chain index {index} is beyond the capacity of {MAX_CHAINS} chains")]
    ChainIndex {
        /// The index given.
        index: usize,
    },
    /// A position or quaternion component is NaN or infinite.
    #[error("goal of chain {chain} has a value that is not finite")]
    NotFinite {
        /// The chain.
        chain: usize,
    },
    /// The quaternion has (near) zero length and no orientation can be read from it.
    #[error("goal of chain {chain} has a quaternion of length {norm}, which has no orientation")]
    ZeroQuaternion {
        /// The chain.
        chain: usize,
        /// Its length.
        norm: f64,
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
    /// [`GoalBuildError`] for a chain beyond capacity, a value that is not finite, or a
    /// quaternion too short to normalise.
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
        if position_m
            .iter()
            .chain(&quaternion_xyzw)
            .any(|v| !v.is_finite())
        {
            return Err(GoalBuildError::NotFinite { chain });
        }
        let norm = quaternion_xyzw.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm < 1e-6 {
            return Err(GoalBuildError::ZeroQuaternion { chain, norm });
        }
        self.goal.chains[chain] = ChainGoal {
            pose: PoseMsg {
                position_m,
                quaternion_xyzw: quaternion_xyzw.map(|v| v / norm),
            },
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
        assert_eq!(nan.unwrap_err(), GoalBuildError::NotFinite { chain: 0 });
        let zero = GoalBuilder::new().chain_pose(1, [0.0; 3], [0.0; 4], GoalFrame::Base);
        assert!(matches!(
            zero.unwrap_err(),
            GoalBuildError::ZeroQuaternion { chain: 1, .. }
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
