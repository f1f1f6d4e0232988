//! Goal paths of BENCH.md, relative to the start pose of the first chain.

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{EeGoal, Pose};

/// A goal path sampled per solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PathKind {
    /// `p0 + (0.10 sin wk, 0.20 (1 - cos wk), 0.10 sin 2wk)`, `R = Rz(0.3 sin wk) R0`.
    Lissajous,
    /// Hold the start pose.
    Hold,
}

impl PathKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Lissajous => "lissajous",
            Self::Hold => "hold",
        }
    }

    /// Absolute goal at solve `k` for a path of `period` solves starting at `start`.
    pub fn goal(self, start: &Pose, k: usize, period: f64) -> EeGoal {
        match self {
            Self::Lissajous => {
                let w = 2.0 * std::f64::consts::PI / period;
                let t = w * k as f64;
                let offset = DVec3::new(
                    0.10 * t.sin(),
                    0.20 * (1.0 - t.cos()),
                    0.10 * (2.0 * t).sin(),
                );
                let r = DMat3::from_rotation_z(0.3 * t.sin()) * start.rotation;
                EeGoal::absolute(start.translation + offset, DQuat::from_mat3(&r))
            }
            Self::Hold => EeGoal::absolute(start.translation, DQuat::from_mat3(&start.rotation)),
        }
    }
}
