//! An end-effector goal as the solver takes it: a pose, absolute or relative to the start.

use glam::{DQuat, DVec3};

/// Frame of an [`EeGoal`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GoalFrame {
    /// Absolute, in the robot's base frame.
    #[default]
    Base,
    /// An offset from the tip pose at the starting configuration: the position is added in
    /// the base frame, the rotation is applied on the left (`R = dR * R0`).
    RelativeToStart,
}

/// Goal of one chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EeGoal {
    /// Position (m), or offset (m) for [`GoalFrame::RelativeToStart`].
    pub position_m: DVec3,
    /// Orientation, or rotation offset; normalised by the solver.
    pub rotation: DQuat,
    /// How to read the two.
    pub frame: GoalFrame,
}

impl EeGoal {
    /// An absolute goal in the base frame.
    #[must_use]
    pub fn absolute(position_m: DVec3, rotation: DQuat) -> Self {
        Self {
            position_m,
            rotation,
            frame: GoalFrame::Base,
        }
    }

    /// A goal relative to the starting pose.
    #[must_use]
    pub fn relative(offset_m: DVec3, rotation: DQuat) -> Self {
        Self {
            position_m: offset_m,
            rotation,
            frame: GoalFrame::RelativeToStart,
        }
    }

    /// The goal that keeps the starting pose.
    pub const HOLD_START: Self = Self {
        position_m: DVec3::ZERO,
        rotation: DQuat::IDENTITY,
        frame: GoalFrame::RelativeToStart,
    };
}
