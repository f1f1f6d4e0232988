//! Solve-time histogram: fixed log-spaced buckets, updated without allocation.

use cik_schemas::HISTOGRAM_BUCKETS;

/// Bucket `4k + f` (`f` in 0..4) counts samples in `[(4 + f) 2^(k-2), (5 + f) 2^(k-2))` ns:
/// each octave split in four, from 4 ns to about 4 s; larger samples go to the last bucket.
#[derive(Debug, Clone)]
pub struct Histogram {
    buckets: [u64; HISTOGRAM_BUCKETS],
    count: u64,
    max_ns: u64,
}

impl Default for Histogram {
    fn default() -> Self {
        Self {
            buckets: [0; HISTOGRAM_BUCKETS],
            count: 0,
            max_ns: 0,
        }
    }
}

impl Histogram {
    fn bucket(ns: u64) -> usize {
        if ns <= 1 {
            return 0;
        }
        // 4 * log2(ns), from the bit length and the two bits after the leading one.
        let lz = 63 - ns.leading_zeros() as usize;
        let frac = if lz >= 2 {
            ((ns >> (lz - 2)) & 0b11) as usize
        } else {
            ((ns << (2 - lz)) & 0b11) as usize
        };
        (4 * lz + frac).min(HISTOGRAM_BUCKETS - 1)
    }

    /// Lower bound of bucket `i` (ns).
    #[must_use]
    pub fn bucket_floor_ns(i: usize) -> u64 {
        let octave = i / 4;
        let frac = (i % 4) as u64;
        if octave >= 2 {
            (4 + frac) << (octave - 2)
        } else {
            ((4 + frac) >> (2 - octave)).max(1)
        }
    }

    /// Records one sample.
    pub fn record(&mut self, ns: u64) {
        self.buckets[Self::bucket(ns)] += 1;
        self.count += 1;
        self.max_ns = self.max_ns.max(ns);
    }

    /// Upper edge of the bucket holding quantile `q` in `[0, 1]` (ns): a bound, never an
    /// understatement, within a quarter octave (19 %).
    #[must_use]
    pub fn quantile_ns(&self, q: f64) -> u64 {
        if self.count == 0 {
            return 0;
        }
        let target = ((self.count as f64) * q).ceil().max(1.0) as u64;
        let mut seen = 0;
        for (i, n) in self.buckets.iter().enumerate() {
            seen += n;
            if seen >= target {
                return Self::bucket_floor_ns(i + 1)
                    .min(self.max_ns)
                    .max(Self::bucket_floor_ns(i));
            }
        }
        self.max_ns
    }

    /// p50, p90, p99, p99.9 and max (ns).
    #[must_use]
    pub fn summary(&self) -> [u64; 5] {
        [
            self.quantile_ns(0.5),
            self.quantile_ns(0.9),
            self.quantile_ns(0.99),
            self.quantile_ns(0.999),
            self.max_ns,
        ]
    }

    /// The raw buckets.
    #[must_use]
    pub fn buckets(&self) -> &[u64; HISTOGRAM_BUCKETS] {
        &self.buckets
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_are_quarter_octaves_and_quantiles_bound_the_samples() {
        for ns in [4u64, 5, 7, 17, 1000, 12_345, 1_000_000, 60_000_000] {
            let b = Histogram::bucket(ns);
            assert!(Histogram::bucket_floor_ns(b) <= ns, "{ns} below bucket {b}");
            if b + 1 < HISTOGRAM_BUCKETS {
                assert!(
                    Histogram::bucket_floor_ns(b + 1) > ns,
                    "{ns} above bucket {b}"
                );
            }
        }
        let mut h = Histogram::default();
        for ns in 1..=1000u64 {
            h.record(ns * 1000);
        }
        let p50 = h.quantile_ns(0.5);
        assert!((500_000..=600_000).contains(&p50), "p50 {p50}");
        assert_eq!(h.summary()[4], 1_000_000);
        assert!(h.quantile_ns(0.99) >= 990_000);
    }
}
