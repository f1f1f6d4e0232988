//! The hasher of the scene's id map: obstacle ids are integers chosen by the client, which
//! two multiplies spread; the default SipHash cost more than the rest of a move.

use std::hash::{BuildHasherDefault, Hasher};

/// Two rounds of Fibonacci hashing (`* 2^64 / phi`, the high half folded into the low half,
/// where the map takes its bucket index): dense ids and ids of any power-of-two stride spread
/// over the buckets as random keys would.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct IdHasher(u64);

const PHI_64: u64 = 0x9E37_79B9_7F4A_7C15;

impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        let h = self.0 ^ (self.0 >> 32);
        let h = h.wrapping_mul(PHI_64);
        h ^ (h >> 32)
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
        for stride in [1u32, 2, 3, 64, 1000, 1024, 65_536, 1 << 20] {
            let buckets: HashSet<u64> = (0..1024u32)
                .map(|i| build.hash_one(i * stride) & 1023)
                .collect();
            // 1024 keys in 1024 buckets: random keys fill 1 - 1/e of them (647, standard
            // deviation 9); a bad hash puts strided ids in a few.
            assert!(
                buckets.len() > 600,
                "stride {stride}: {} buckets",
                buckets.len()
            );
        }
    }
}
