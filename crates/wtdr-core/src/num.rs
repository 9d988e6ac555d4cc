//! The scalar type of the maths: `f32` on the control path (the MCU's float), `f64` for analysis.
//!
//! Every port, wall and estimator is generic over [`Real`], so the analysis probes in `f64`
//! exactly the code that runs in `f32` on the device.

use core::ops::{Add, Div, Mul, Neg, Sub};

/// A floating-point scalar with the few functions the core needs (from `libm`).
pub trait Real:
    Copy
    + PartialOrd
    + Default
    + core::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 2.
    const TWO: Self;
    /// 1/2.
    const HALF: Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// e^self.
    fn exp(self) -> Self;
    /// True unless NaN or infinite.
    fn is_finite(self) -> bool;
    /// Conversion from `f64` (rounded to nearest).
    fn from_f64(x: f64) -> Self;
    /// Conversion to `f64` (exact).
    fn to_f64(self) -> f64;
}

macro_rules! impl_real {
    ($t:ty, $sqrt:path, $abs:path, $exp:path) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const TWO: Self = 2.0;
            const HALF: Self = 0.5;
            #[inline]
            fn sqrt(self) -> Self {
                $sqrt(self)
            }
            #[inline]
            fn abs(self) -> Self {
                $abs(self)
            }
            #[inline]
            fn exp(self) -> Self {
                $exp(self)
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
        }
    };
}

impl_real!(f32, sqrtf, libm::fabsf, libm::expf);
impl_real!(f64, libm::sqrt, libm::fabs, libm::exp);

/// `√x` in `f32`, correctly rounded (round to nearest, ties to even), so equal bit for bit to
/// libm's `sqrtf` and to the FPU's `VSQRT.F32`: the digit-by-digit square root of the
/// significand (fdlibm's `e_sqrtf.c`, Sun Microsystems' permissive licence), one result bit
/// per iteration and the remainder's sign for the last rounding. About 150 bytes on the
/// Cortex-M4F in place of libm's 520 (a 256-byte table and Goldschmidt iterations), for the
/// few square roots of parameter validation; NaN for `x < 0` and NaN, `x` for `±0` and `+∞`.
pub(crate) fn sqrtf(x: f32) -> f32 {
    let bits = x.to_bits();
    if bits & 0x7f80_0000 == 0x7f80_0000 {
        // NaN stays NaN, +inf stays +inf, -inf gives NaN.
        return x * x + x;
    }
    if bits & 0x7fff_ffff == 0 {
        return x;
    }
    if bits >> 31 != 0 {
        return f32::NAN;
    }
    let mut m = (bits >> 23) as i32;
    let mut ix = bits & 0x007f_ffff;
    if m == 0 {
        // Subnormal: normalise the significand.
        while ix & 0x0080_0000 == 0 {
            ix <<= 1;
            m -= 1;
        }
        m += 1;
    }
    ix |= 0x0080_0000;
    m -= 127;
    if m & 1 != 0 {
        ix += ix;
    }
    m >>= 1;
    // Digit by digit: q is the root so far, s = 2q, r the bit being tried.
    ix += ix;
    let (mut q, mut s, mut r) = (0u32, 0u32, 0x0100_0000u32);
    while r != 0 {
        let t = s + r;
        if t <= ix {
            s = t + r;
            ix -= t;
            q += r;
        }
        ix += ix;
        r >>= 1;
    }
    // q carries one guard bit below the last one kept. A non-zero remainder means the root is
    // inexact: round to nearest by adding the guard bit (an exact tie cannot occur for a
    // square root).
    if ix != 0 {
        q += q & 1;
    }
    f32::from_bits(((q >> 1) + 0x3f00_0000).wrapping_add((m << 23) as u32))
}

#[cfg(test)]
mod tests {
    use super::sqrtf;

    #[test]
    fn sqrt_is_correctly_rounded_like_libm() {
        // libm's sqrtf is correctly rounded (IEEE 754 requires it of a square root), so a
        // correctly rounded sqrt equals it bit for bit: every exponent, subnormals, stepped
        // finely through the significands, and the special values.
        let mut n = 0u32;
        for b in (0..0x7f80_0000u32)
            .step_by(257)
            .chain([1, 0x007f_ffff, 0x0080_0000, 0x7f7f_ffff])
        {
            let x = f32::from_bits(b);
            assert_eq!(sqrtf(x).to_bits(), libm::sqrtf(x).to_bits(), "sqrt({x:e})");
            n += 1;
        }
        assert!(n > 8_000_000);
        for x in [0.0f32, -0.0, f32::INFINITY] {
            assert_eq!(sqrtf(x).to_bits(), libm::sqrtf(x).to_bits());
        }
        for x in [-1.0f32, -f32::MIN_POSITIVE, f32::NEG_INFINITY, f32::NAN] {
            assert!(sqrtf(x).is_nan());
        }
    }
}
