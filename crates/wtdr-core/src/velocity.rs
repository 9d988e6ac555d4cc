//! Velocity estimators from sampled (encoder) position.
//!
//! | estimator  | `H(z) = ẋ/x`                                   |
//! |------------|------------------------------------------------|
//! | backward   | `(1 − z⁻¹)/T`                                   |
//! | Tustin     | `2(1 − z⁻¹)/(T(1 + z⁻¹))` (pole at z = −1)      |
//! | filtered   | `(1 − α)(1 − z⁻¹)/(T(1 − α z⁻¹))`, `α = e^{−2π f_c T}` |

use crate::error::{positive, Error, Param};
use crate::num::gather_lanes;
use crate::soft64::mul_wide;
use crate::{Lane, Mask, Real};

/// Which estimator, as configured.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Estimator {
    /// Backward difference.
    Backward,
    /// Tustin (bilinear) differentiator.
    #[default]
    Tustin,
    /// Backward difference through a first-order low-pass of cut-off `cutoff_hz`.
    Filtered {
        /// Cut-off frequency, Hz; `0 < f_c < 1/(2T)`.
        cutoff_hz: f32,
    },
}

impl Estimator {
    /// Short name as the CLI spells it.
    pub const fn name(&self) -> &'static str {
        match self {
            Estimator::Backward => "backward",
            Estimator::Tustin => "tustin",
            Estimator::Filtered { .. } => "filtered",
        }
    }
}

/// A validated estimator for one sample period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityFilter<R> {
    kind: Kind,
    inv_t: R,
    alpha: R,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Backward,
    Tustin,
    Filtered,
}

impl<R: Real> VelocityFilter<R> {
    /// Validates the estimator for sample period `period` (s).
    pub fn new(estimator: Estimator, period: R) -> Result<Self, Error> {
        let period = positive(period, Param::Period)?;
        let inv_t = R::ONE / period;
        let (kind, alpha) = match estimator {
            Estimator::Backward => (Kind::Backward, R::ZERO),
            Estimator::Tustin => (Kind::Tustin, R::ZERO),
            Estimator::Filtered { cutoff_hz } => {
                let fc = positive(R::from_f64(cutoff_hz as f64), Param::FilterCutoff)?;
                if fc * period >= R::HALF {
                    return Err(Error::OutOfRange(Param::FilterCutoff));
                }
                // `R` is `f32` (the control path) when it cannot hold 1 + 2^-52: a constant, so
                // each monomorphisation keeps one branch. The MCU has no `f64`; the `f32` pole is
                // the correctly rounded `e^{-2π f_c T}`, which is what rounding the `f64` formula
                // gives too (tests below), so the estimates are those of the `f64` formula.
                let alpha = if R::from_f64(1.0 + f64::EPSILON) == R::ONE {
                    R::from_f64(f64::from(filter_pole_f32(
                        fc.to_f64() as f32,
                        period.to_f64() as f32,
                    )))
                } else {
                    R::from_f64(libm::exp(
                        -2.0 * core::f64::consts::PI * fc.to_f64() * period.to_f64(),
                    ))
                };
                (Kind::Filtered, alpha)
            }
        };
        Ok(Self { kind, inv_t, alpha })
    }

    /// The filter pole `α` (0 for backward and Tustin).
    pub fn alpha(&self) -> R {
        self.alpha
    }
}

impl<R: Lane> VelocityFilter<R> {
    /// One sample: position `x(n)` in, velocity estimate out. The first sample after a reset
    /// only records the position and returns 0.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn step(&self, state: &mut EstimatorState<R>, x: R) -> R {
        // Every lane fresh (a scalar: `!primed`, the very branch of the MCU's code).
        if !state.primed.any() {
            state.primed = R::Mask::splat(true);
            state.position = x;
            state.velocity = R::ZERO;
            return R::ZERO;
        }
        let diff = (x - state.position) * self.inv_t;
        let velocity = match self.kind {
            Kind::Backward => diff,
            Kind::Tustin => R::TWO * diff - state.velocity,
            Kind::Filtered => self.alpha * state.velocity + (R::ONE - self.alpha) * diff,
        };
        // Lanes that start now (a scalar never gets here fresh).
        let velocity = if R::LANES == 1 {
            velocity
        } else {
            let fresh = !state.primed;
            fresh.any_then(|fresh| state.primed = state.primed | fresh);
            R::select(fresh, R::ZERO, velocity)
        };
        state.position = x;
        state.velocity = velocity;
        velocity
    }

    /// The estimators of `LANES` scalar runs as the lanes of one (`lane(i)` is run `i`'s);
    /// `None` unless every lane has the same kind of estimator.
    pub fn from_lanes(lane: impl Fn(usize) -> VelocityFilter<R::Scalar>) -> Option<Self> {
        Some(gather_lanes!(lane: inv_t, alpha; kind))
    }
}

/// `e^{-2π f_c T}` rounded to the nearest `f32`, in integer arithmetic: the Cortex-M4F's FPU
/// has no `f64`, and soft-float `f64` (with libm's `exp`) would take 4 KB of its flash. For
/// `f_c, T > 0` with `f_c T < 0.5` (checked by the caller; beyond it the result is meaningless
/// but still no panic).
///
/// The argument `x = 2π f_c T` is formed exactly from the two 24-bit significands and 2π to 63
/// bits (relative error below 2^-60), in fixed point with 62 fraction bits; `x = k ln 2 + r`
/// (`0 ≤ r < ln 2`); `e^{-r} = (e^{-r/8})^8`, the inner exponential by its Taylor series to the
/// 10th power (remainder below 2^-63); then `2^{-k}` and rounding to nearest, ties to even, from
/// the integer result. Error before the final rounding: below 2^-54 relative.
fn filter_pole_f32(cutoff_hz: f32, period: f32) -> f32 {
    /// `2π · 2^60`.
    const TWO_PI_Q60: u64 = 0x6487_ED51_10B4_611A;
    /// `ln 2 · 2^62`.
    const LN2_Q62: u64 = 0x2C5C_85FD_F473_DE6B;
    /// `2^62 / n!` for n = 0..=10.
    const INV_FACTORIAL_Q62: [u64; 11] = [
        0x4000_0000_0000_0000,
        0x4000_0000_0000_0000,
        0x2000_0000_0000_0000,
        0x0AAA_AAAA_AAAA_AAAB,
        0x02AA_AAAA_AAAA_AAAB,
        0x0088_8888_8888_8889,
        0x0016_C16C_16C1_6C17,
        0x0003_4034_0340_3403,
        0x0000_6806_8068_0680,
        0x0000_0B8E_F1D2_AB64,
        0x0000_0127_E4FB_778A,
    ];
    /// `a · b` in Q62 (both `≤ 2^62`).
    fn mul_q62(a: u64, b: u64) -> u64 {
        let (hi, lo) = mul_wide(a, b);
        (hi << 2) | (lo >> 62)
    }
    /// Significand and power of two of a finite `f32 ≥ 0`.
    fn split(x: f32) -> (u64, i32) {
        let b = x.to_bits();
        let e = ((b >> 23) & 0xFF) as i32;
        let m = u64::from(b & 0x7F_FFFF);
        if e == 0 {
            (m, -149)
        } else {
            (m | 0x80_0000, e - 150)
        }
    }
    let (mf, ef) = split(cutoff_hz);
    let (mt, et) = split(period);
    let p = mf * mt;
    if p == 0 {
        return 1.0;
    }
    // x · 2^62 = (2π·2^60 · p' / 2^64) · 2^(ef + et + 50 − n), with p' = p · 2^(16 + n) normalised
    // to bit 63 (p has 47 or 48 bits for normal inputs: n is 0 or 1; constant shifts only).
    let mut p = p << 16;
    let mut n = 0;
    if p < 1 << 63 {
        p <<= 1;
        n = 1;
    }
    let (m, _) = mul_wide(TWO_PI_Q60, p);
    // m ∈ [2π·2^59, 2π·2^60) and x < π·2^62: the shift is at most 2 to the left.
    let shift = ef + et + 50 - n;
    let x = if shift >= 2 {
        m << 2
    } else if shift == 1 {
        m << 1
    } else {
        m.checked_shr(shift.unsigned_abs()).unwrap_or(0)
    };
    // x < π < 5 ln 2: at most four subtractions (a loop, not a division: no 64-bit divide).
    let (mut r, mut k) = (x, 0i32);
    for _ in 0..5 {
        if r >= LN2_Q62 {
            r -= LN2_Q62;
            k += 1;
        }
    }
    let s = r >> 3;
    let mut e = INV_FACTORIAL_Q62[10];
    for c in INV_FACTORIAL_Q62[..10].iter().rev() {
        e = c.wrapping_sub(mul_q62(e, s));
    }
    for _ in 0..3 {
        e = mul_q62(e, e);
    }
    // e ∈ (2^61, 2^62]: normalise it to [2^62, 2^63) (value e · 2^(-62-k) kept), then keep its
    // top 24 bits, rounded to nearest, ties to even.
    if e < 1 << 62 {
        e <<= 1;
        k += 1;
    }
    let mut mant = e >> 39;
    let rest = e & ((1 << 39) - 1);
    if rest > 1 << 38 || (rest == 1 << 38 && mant & 1 == 1) {
        mant += 1;
    }
    let exponent = 39 - 62 - k + 127;
    // mant ≤ 2^24: exact as a u32 and as an f32.
    mant as u32 as f32 * f32::from_bits((exponent as u32) << 23)
}

/// State of an estimator: the previous position and estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EstimatorState<R: Lane> {
    /// `x(n−1)`, m.
    pub position: R,
    /// `ẋ(n−1)`, m/s.
    pub velocity: R,
    /// False until the first sample after a reset.
    pub primed: R::Mask,
}

#[cfg(test)]
mod tests {
    use super::filter_pole_f32;

    /// The pole is the `f32` rounding of `e^{-2π f_c T}`; libm's `f64` `exp` (within 1 ulp of
    /// `f64`) rounded to `f32` gives the same, except where the exact value lies within about
    /// 2^-50 of a midpoint between two `f32`s: such points are counted and must be rare.
    #[test]
    fn pole_is_the_f32_rounding_of_the_f64_formula() {
        let (mut n, mut near_tie) = (0u32, 0u32);
        // Periods from 0.1 ms to 13 ms, cut-offs from 1 mHz up to just below 1/(2T) (where
        // f_c T is nearest 1/2 and the argument nearest π), in small ratios.
        let near_half = |period: f32| (1..24).map(move |j| (0.5 - 0.5f32.powi(j + 1)) / period);
        for period in (0..24).map(|i| 1e-4f32 * 1.234f32.powi(i)) {
            let mut fc = 1e-3f32;
            let grid = core::iter::from_fn(move || {
                fc *= 1.0137;
                Some(fc)
            });
            for fc in grid
                .take_while(|&fc| f64::from(fc) * f64::from(period) < 0.5)
                .chain(near_half(period))
            {
                let x = -2.0 * core::f64::consts::PI * f64::from(fc) * f64::from(period);
                let exact = libm::exp(x);
                let want = exact as f32;
                // Distance to the nearest midpoint, in units of the f32 ulp.
                let ulp = f64::from(f32::from_bits(want.to_bits() + 1)) - f64::from(want);
                let frac = (exact - f64::from(want)) / ulp;
                if (frac.abs() - 0.5).abs() < 1e-6 {
                    near_tie += 1;
                } else {
                    let got = filter_pole_f32(fc, period);
                    assert_eq!(got.to_bits(), want.to_bits(), "f_c = {fc}, T = {period}");
                }
                n += 1;
            }
        }
        assert!(n > 20_000 && near_tie < 5, "{n} {near_tie}");
    }

    #[test]
    fn pole_limits() {
        // e^0 = 1 for a vanishing product; e^{-π} at f_c T = 1/2.
        assert_eq!(filter_pole_f32(f32::MIN_POSITIVE, f32::MIN_POSITIVE), 1.0);
        let p = filter_pole_f32(500.0, 1e-3);
        let want = libm::exp(-2.0 * core::f64::consts::PI * 500.0 * f64::from(1e-3f32)) as f32;
        assert_eq!(p, want);
    }
}
