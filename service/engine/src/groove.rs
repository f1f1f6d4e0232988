//! The groove loss that normalises every objective term to one range (RelaxedIK's shape).

/// `groove(x) = sign * exp(-(x - s)^2 / (2 c^2)) + r * (x - s)^p`, with `sign = -1` for a
/// well (the term is minimised at `x = s`, value -1) and `+1` for a bump.
///
/// The Gaussian gives a strong, bounded pull near `s`; the polynomial keeps a gradient far
/// from it. `p` is even (2 or 4), so the loss is symmetric about `s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Groove {
    /// `true` for the well (`n = 1`, minimum at `s`), `false` for the bump (`n = 0`).
    pub well: bool,
    /// Shift `s`: where the loss is centred.
    pub shift: f64,
    /// Spread `c` of the Gaussian (same unit as `x`).
    pub spread: f64,
    /// Coefficient `r` of the polynomial.
    pub poly: f64,
    /// Even exponent `p` of the polynomial.
    pub exponent: i32,
}

impl Groove {
    /// The groove of RelaxedIK's pose and smoothness terms: well at 0, `c = 0.1`, `r = 10`, `p = 2`.
    pub const POSE: Self = Self {
        well: true,
        shift: 0.0,
        spread: 0.1,
        poly: 10.0,
        exponent: 2,
    };

    /// The paper's environment-collision groove: well at 0, `c = 2.5`, `r = 0.0035`, `p = 4`.
    pub const ENV_COLLISION: Self = Self {
        well: true,
        shift: 0.0,
        spread: 2.5,
        poly: 0.0035,
        exponent: 4,
    };

    /// Loss at `x`.
    #[inline]
    #[must_use]
    pub fn value(&self, x: f64) -> f64 {
        self.value_and_derivative(x).0
    }

    /// Loss and its derivative `d groove / dx` at `x`.
    #[inline]
    #[must_use]
    pub fn value_and_derivative(&self, x: f64) -> (f64, f64) {
        let d = x - self.shift;
        let c2 = self.spread * self.spread;
        let gauss = (-d * d / (2.0 * c2)).exp();
        let sign = if self.well { -1.0 } else { 1.0 };
        let poly = self.poly * d.powi(self.exponent);
        let dpoly = self.poly * f64::from(self.exponent) * d.powi(self.exponent - 1);
        (sign * gauss + poly, -sign * gauss * d / c2 + dpoly)
    }

    /// For terms that are a norm `x = |e|` with `shift = 0`: the loss and
    /// `(d groove / dx) / x`, finite at `x = 0`, so that `d groove / de = ratio * e`.
    #[inline]
    #[must_use]
    pub fn value_and_ratio(&self, x: f64) -> (f64, f64) {
        debug_assert!(self.shift == 0.0, "ratio form needs a zero shift");
        let c2 = self.spread * self.spread;
        let gauss = (-x * x / (2.0 * c2)).exp();
        let sign = if self.well { -1.0 } else { 1.0 };
        let value = sign * gauss + self.poly * x.powi(self.exponent);
        let ratio =
            -sign * gauss / c2 + self.poly * f64::from(self.exponent) * x.powi(self.exponent - 2);
        (value, ratio)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_matches_differences() {
        for g in [
            Groove::POSE,
            Groove::ENV_COLLISION,
            Groove {
                well: false,
                shift: 0.3,
                ..Groove::POSE
            },
        ] {
            for x in [-0.7, -0.01, 0.0, 0.02, 0.4, 3.0] {
                let h = 1e-6;
                let fd = (g.value(x + h) - g.value(x - h)) / (2.0 * h);
                let (_, d) = g.value_and_derivative(x);
                assert!(
                    (fd - d).abs() <= 1e-6 * (1.0 + d.abs()),
                    "{g:?} at {x}: {d} vs {fd}"
                );
            }
        }
    }

    #[test]
    fn well_is_minimal_at_the_shift_and_ratio_is_consistent() {
        let g = Groove::POSE;
        assert_eq!(g.value(0.0), -1.0);
        assert!(g.value(0.05) > -1.0);
        let (v, ratio) = g.value_and_ratio(0.3);
        let (v2, d) = g.value_and_derivative(0.3);
        assert!((v - v2).abs() < 1e-15 && (ratio * 0.3 - d).abs() < 1e-12);
        assert!(g.value_and_ratio(0.0).1.is_finite());
    }
}
