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

impl_real!(f32, libm::sqrtf, libm::fabsf, libm::expf);
impl_real!(f64, libm::sqrt, libm::fabs, libm::exp);
