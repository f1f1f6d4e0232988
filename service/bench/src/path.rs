//! Goal paths of BENCH.md, relative to the start pose of the first chain.

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{EeGoal, Pose};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Standard deviation (m) of the position noise of [`PathKind::LissajousNoisy`], per axis.
pub const NOISE_POSITION_M: f64 = 0.001;
/// Standard deviation (rad) of the rotation noise of [`PathKind::LissajousNoisy`], per
/// component of the rotation vector.
pub const NOISE_ROTATION_RAD: f64 = 0.01;

/// A goal path sampled per solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PathKind {
    /// `p0 + (0.10 sin wk, 0.20 (1 - cos wk), 0.10 sin 2wk)`, `R = Rz(0.3 sin wk) R0`.
    Lissajous,
    /// The lissajous with white Gaussian noise on every goal: 1 mm per axis on the position,
    /// 0.01 rad per component of a rotation vector applied in the base frame (`--seed`).
    LissajousNoisy,
    /// Hold the start pose.
    Hold,
}

impl PathKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Lissajous => "lissajous",
            Self::LissajousNoisy => "lissajous-noisy",
            Self::Hold => "hold",
        }
    }

    /// Noise-free goal at solve `k` for a path of `period` solves starting at `start` (the
    /// noisy path's noise-free goal is the lissajous's).
    pub fn goal(self, start: &Pose, k: usize, period: f64) -> EeGoal {
        match self {
            Self::Lissajous | Self::LissajousNoisy => {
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

/// The goals of a run, solve by solve: the goal the solver is given and the noise-free goal
/// it is measured against (the same but on a noisy path).
pub struct GoalSequence {
    kind: PathKind,
    start: Pose,
    period: f64,
    rng: ChaCha8Rng,
}

impl GoalSequence {
    /// The goals of `kind` from `start`; `seed` draws the noise of a noisy path.
    pub fn new(kind: PathKind, start: Pose, period: f64, seed: u64) -> Self {
        Self {
            kind,
            start,
            period,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The goal given at solve `k` and the noise-free goal. Call with `k = 1, 2, ...` in
    /// order: the noise is drawn in call order.
    pub fn next(&mut self, k: usize) -> (EeGoal, EeGoal) {
        let clean = self.kind.goal(&self.start, k, self.period);
        if self.kind != PathKind::LissajousNoisy {
            return (clean, clean);
        }
        let dp = DVec3::new(
            gaussian(&mut self.rng),
            gaussian(&mut self.rng),
            gaussian(&mut self.rng),
        ) * NOISE_POSITION_M;
        let dr = DVec3::new(
            gaussian(&mut self.rng),
            gaussian(&mut self.rng),
            gaussian(&mut self.rng),
        ) * NOISE_ROTATION_RAD;
        let given = EeGoal::absolute(
            clean.position_m + dp,
            (DQuat::from_scaled_axis(dr) * clean.rotation).normalize(),
        );
        (given, clean)
    }
}

/// A standard normal sample (Box-Muller).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noisy_path_is_the_lissajous_plus_noise_of_the_stated_size() {
        let start = Pose::new(DMat3::IDENTITY, DVec3::new(0.4, 0.1, 0.5));
        let mut seq = GoalSequence::new(PathKind::LissajousNoisy, start, 400.0, 7);
        let mut again = GoalSequence::new(PathKind::LissajousNoisy, start, 400.0, 7);
        let (mut sp, mut sr) = (0.0, 0.0);
        let n = 4000;
        for k in 1..=n {
            let (given, clean) = seq.next(k);
            assert_eq!(clean, PathKind::Lissajous.goal(&start, k, 400.0));
            assert_eq!((given, clean), again.next(k), "same seed, same goals");
            sp += (given.position_m - clean.position_m).length_squared();
            sr += given.rotation.angle_between(clean.rotation).powi(2);
        }
        // E|dp|^2 = 3 sigma^2 per axis; the angle of a rotation vector is its length.
        let sp = (sp / f64::from(n as u32) / 3.0).sqrt();
        let sr = (sr / f64::from(n as u32) / 3.0).sqrt();
        assert!((sp / NOISE_POSITION_M - 1.0).abs() < 0.05, "{sp}");
        assert!((sr / NOISE_ROTATION_RAD - 1.0).abs() < 0.05, "{sr}");
        let mut clean = GoalSequence::new(PathKind::Lissajous, start, 400.0, 7);
        let (g, c) = clean.next(3);
        assert_eq!(g, c);
    }
}
