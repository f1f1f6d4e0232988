//! The robot's measured state: [`Client::set_configuration`] tells the service where the arm
//! is, checked against the robot's joints before it is sent.

use cik_schemas::{Goal, GoalKind, MAX_DOF};

use crate::client::Client;
use crate::error::ConfigurationError;

impl Client {
    /// Tells the service the robot's measured configuration `q` (rad or m, in the order of
    /// [`RobotDescription::joint_names`](crate::RobotDescription::joint_names)): the solver
    /// continues from `q` with its motion history forgotten, and the arm holds there until
    /// the next goal (unless an obstacle comes near). Returns the sample's sequence number:
    /// the answering solution (see [`Client::wait_for_goal`]) carries
    /// [`SolutionFlags::RESYNCED`](crate::SolutionFlags::RESYNCED) and starts from `q`.
    /// A goal sent after it never drops it: the service applies both, in order.
    ///
    /// # Errors
    /// [`ConfigurationError`]: wrong length, a value not finite or outside its joint's
    /// limits (nothing is sent), or a vanished service.
    pub fn set_configuration(&mut self, q: &[f64]) -> Result<u64, ConfigurationError> {
        let robot = self.robot_info();
        if q.len() != robot.dof() {
            return Err(ConfigurationError::Length {
                expected: robot.dof(),
                found: q.len(),
            });
        }
        for (i, &v) in q.iter().enumerate() {
            let joint = || robot.joint_names[i].clone();
            if !v.is_finite() {
                return Err(ConfigurationError::NotFinite { joint: joint() });
            }
            let (lower, upper) = (robot.lower[i], robot.upper[i]);
            if v < lower || v > upper {
                return Err(ConfigurationError::OutsideLimits {
                    joint: joint(),
                    value: v,
                    lower,
                    upper,
                });
            }
        }
        let mut goal = Goal {
            kind: GoalKind::Configuration as u32,
            dof: q.len().min(MAX_DOF) as u32,
            ..Goal::default()
        };
        goal.q[..q.len()].copy_from_slice(q);
        self.send_numbered(goal)
            .ok_or(ConfigurationError::Disconnected)
    }
}
