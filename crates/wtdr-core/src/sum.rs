//! Compensated (Kahan) summation: long-running accumulators in the control path's own scalar.
//!
//! A plain `f32` sum of `n` terms loses up to `n · 2^-24` of its magnitude; Kahan's sum carries
//! the rounding error of every addition into the next, so its error stays about `2 · 2^-24` of
//! the sum (plus `n · 2^-48` of the terms' magnitudes) however long it runs (Higham, *Accuracy
//! and Stability of Numerical Algorithms*, 2nd ed., §4.3). Energy accounts use it so that they
//! need no `f64`, which the Cortex-M4F's FPU does not have.

use crate::Lane;

/// One Kahan step: adds `x` to `sum`, with `compensation` the running rounding error
/// (`sum − compensation` is the better estimate of the exact sum).
#[inline]
pub(crate) fn kahan_add<R: Lane>(sum: &mut R, compensation: &mut R, x: R) {
    let y = x - *compensation;
    let t = *sum + y;
    *compensation = (t - *sum) - y;
    *sum = t;
}

/// A compensated sum of `f32` terms.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CompensatedSum {
    sum: f32,
    compensation: f32,
}

impl CompensatedSum {
    /// Adds one term.
    #[inline]
    pub fn add(&mut self, x: f32) {
        kahan_add(&mut self.sum, &mut self.compensation, x);
    }

    /// The sum.
    #[inline]
    pub fn value(&self) -> f32 {
        self.sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_million_small_terms_sum_to_within_a_few_ulps() {
        // 10^6 terms of 1e-4 (each rounded to f32 as t): the exact sum of the rounded terms is
        // 10^6 t, computed in f64 exactly. A plain f32 sum is off by about 1 % here.
        let t = 1e-4f32;
        let mut s = CompensatedSum::default();
        let mut plain = 0f32;
        for _ in 0..1_000_000 {
            s.add(t);
            plain += t;
        }
        let exact = 1e6 * f64::from(t);
        assert!((f64::from(s.value()) - exact).abs() <= 2.0 * f64::from(f32::EPSILON) * exact);
        assert!((f64::from(plain) - exact).abs() > 1e-3 * exact);
    }
}
