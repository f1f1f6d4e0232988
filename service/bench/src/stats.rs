//! Summary statistics of timing samples and the machine they were taken on.

use serde::Serialize;

/// Median, percentiles and extremes of a sample, in the sample's unit.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Summary {
    pub mean: f64,
    pub median: f64,
    pub p99: f64,
    pub max: f64,
}

impl Summary {
    /// Summarises `samples` (sorted in place). Empty input gives zeros.
    pub fn of(samples: &mut [f64]) -> Self {
        if samples.is_empty() {
            return Self {
                mean: 0.0,
                median: 0.0,
                p99: 0.0,
                max: 0.0,
            };
        }
        samples.sort_by(f64::total_cmp);
        let at = |p: f64| samples[((samples.len() - 1) as f64 * p).round() as usize];
        Self {
            mean: samples.iter().sum::<f64>() / samples.len() as f64,
            median: at(0.5),
            p99: at(0.99),
            max: samples[samples.len() - 1],
        }
    }
}

/// The `p` quantile (0..=1) of an ascending sample, nearest rank; 0 when empty.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// Mean norms of the joint velocity, acceleration and jerk by finite differences.
pub fn derivatives(history: &[Vec<f64>], dt: f64) -> (f64, f64, f64) {
    let diff = |xs: &[Vec<f64>]| -> Vec<Vec<f64>> {
        xs.windows(2)
            .map(|w| w[1].iter().zip(&w[0]).map(|(b, a)| (b - a) / dt).collect())
            .collect()
    };
    let mean_norm = |xs: &[Vec<f64>]| -> f64 {
        if xs.is_empty() {
            return 0.0;
        }
        xs.iter()
            .map(|x| x.iter().map(|v| v * v).sum::<f64>().sqrt())
            .sum::<f64>()
            / xs.len() as f64
    };
    let v = diff(history);
    let a = diff(&v);
    let j = diff(&a);
    (mean_norm(&v), mean_norm(&a), mean_norm(&j))
}

/// The CPU model name from `/proc/cpuinfo`, for the record.
pub fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_a_known_motion() {
        // q = t^3 on one joint: v = 3t^2, a = 6t, j = 6.
        let dt = 0.01;
        let hist: Vec<Vec<f64>> = (0..200).map(|k| vec![(k as f64 * dt).powi(3)]).collect();
        let (_, _, j) = derivatives(&hist, dt);
        assert!((j - 6.0).abs() < 1e-6, "jerk {j}");
        let still: Vec<Vec<f64>> = (0..10).map(|_| vec![0.3, -0.2]).collect();
        assert_eq!(derivatives(&still, dt), (0.0, 0.0, 0.0));
    }
}
