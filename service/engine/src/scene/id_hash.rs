//! The hasher of the scene's id map: obstacle ids are small integers chosen by the client,
//! so one multiply spreads them; the default SipHash cost more than the rest of a move.

use std::hash::{BuildHasherDefault, Hasher};

/// Fibonacci hashing: `id * 2^64 / phi`, its high half folded into the low half, where the
/// map takes its bucket index (the tag comes from the top bits, already well mixed).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct IdHasher(u64);

const PHI_64: u64 = 0x9E37_79B9_7F4A_7C15;

impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        self.0 ^ (self.0 >> 32)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ u64::from(b)).wrapping_mul(PHI_64);
        }
    }

    fn write_u32(&mut self, id: u32) {
        self.0 = (self.0 ^ u64::from(id)).wrapping_mul(PHI_64);
    }
}

/// Builds [`IdHasher`]s for a `HashMap`.
pub(super) type BuildIdHasher = BuildHasherDefault<IdHasher>;

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;
    use std::hash::BuildHasher;

    #[test]
    fn dense_and_strided_ids_spread_over_buckets() {
        let build = BuildIdHasher::default();
        for stride in [1u32, 2, 64, 1024, 65_536] {
            let buckets: HashSet<u64> = (0..1024u32)
                .map(|i| build.hash_one(i * stride) & 1023)
                .collect();
            // A map of 1024 buckets: a bad hash puts strided ids in a few of them.
            assert!(
                buckets.len() > 600,
                "stride {stride}: {} buckets",
                buckets.len()
            );
        }
    }
}
