//! Allowed-collision matrix: which link-capsule pairs the self-collision term checks.

use super::capsule::LinkCapsule;
use crate::robot::{Kinematics, RobotModel};

/// Pairs whose distance varies less than this over the samples are rigid (m).
const RIGID_M: f64 = 0.005;

/// Pairs of capsules (indices) whose self-collision is checked.
///
/// Computed at load from `samples` pseudo-random configurations inside the joint limits: a
/// pair is dropped if its capsules sit on the same link or on parent and child links, if they
/// overlap in every sample (they touch by construction, e.g. through links without geometry),
/// if they never come within `never_m` of each other (they cannot meet), or if their distance
/// does not change by more than `RIGID_M` over the samples (the joints between them cannot
/// bring them closer, e.g. a base and the upper arm turning about an axis beside it).
#[must_use]
pub fn self_collision_pairs(
    model: &RobotModel,
    capsules: &[LinkCapsule],
    samples: usize,
    never_m: f64,
) -> Vec<(usize, usize)> {
    let links = model.links();
    let mut candidates: Vec<(usize, usize)> = Vec::new();
    for i in 0..capsules.len() {
        for j in i + 1..capsules.len() {
            let (li, lj) = (capsules[i].link, capsules[j].link);
            let adjacent = li == lj || links[li].parent == Some(lj) || links[lj].parent == Some(li);
            if !adjacent {
                candidates.push((i, j));
            }
        }
    }
    let mut always_touching = vec![true; candidates.len()];
    let mut ever_close = vec![false; candidates.len()];
    let mut range = vec![(f64::INFINITY, f64::NEG_INFINITY); candidates.len()];
    let mut kin = Kinematics::new(model);
    let mut rng = SplitMix64(0x5EED_CA75_u64);
    let mut q = vec![0.0; model.dof()];
    for _ in 0..samples {
        for (v, j) in q.iter_mut().zip(model.joints()) {
            let (lo, hi) = (
                j.lower.max(-std::f64::consts::PI),
                j.upper.min(std::f64::consts::PI),
            );
            *v = lo + (hi - lo) * rng.unit();
        }
        let _ = kin.update(model, &q);
        for (k, &(i, j)) in candidates.iter().enumerate() {
            let d = capsules[i].distance_to_m(&capsules[j], &kin);
            if d >= 0.0 {
                always_touching[k] = false;
            }
            if d < never_m {
                ever_close[k] = true;
            }
            range[k] = (range[k].0.min(d), range[k].1.max(d));
        }
    }
    candidates
        .into_iter()
        .enumerate()
        .filter(|(k, _)| {
            !always_touching[*k] && ever_close[*k] && range[*k].1 - range[*k].0 > RIGID_M
        })
        .map(|(_, p)| p)
        .collect()
}

/// A small deterministic generator (SplitMix64), so the matrix is the same on every start.
struct SplitMix64(u64);

impl SplitMix64 {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}
