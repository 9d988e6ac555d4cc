//! The scalar type of the maths: `f32` on the control path (the MCU's float), `f64` for analysis.
//!
//! Every port, wall and estimator is generic over [`Real`], so the analysis probes in `f64`
//! exactly the code that runs in `f32` on the device. The per-sample steps ask only for
//! [`Lane`], which a SIMD vector of several independent runs (the lanes of a batched sweep) can
//! implement as well: a branch on a value is a comparison that yields a [`Mask`] and a
//! [`Lane::select`]. For `f32` and `f64` the mask is `bool` and `select` is an `if`, so the
//! scalar code does the same arithmetic in the same order as a written-out branch.
//!
//! The same arithmetic is not yet the same machine code: at the firmware's `opt-level = "z"`
//! LLVM simplifies each closure-taking helper on its own before inlining it, and the branches
//! come out as selects or in another order. Where that changed the MCU's code, a step writes
//! the scalar's branches out under `if R::LANES == 1` (a constant, folded before any other
//! pass) with the lanes' form beside it; device-sim's `tests/lanes.rs` holds the two bit for
//! bit, and the firmware's disassembly is compared with the build before the lanes.

use core::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// The outcome of a comparison, one truth value per lane (`bool` for a scalar).
pub trait Mask:
    Copy
    + Default
    + PartialEq
    + core::fmt::Debug
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + Not<Output = Self>
{
    /// `b` in every lane.
    fn splat(b: bool) -> Self;
    /// True in at least one lane.
    fn any(self) -> bool;
    /// True in every lane.
    fn all(self) -> bool;
    /// `self | f()`; a scalar evaluates `f` only when `self` is false (`||`).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    fn or_else(self, f: impl FnOnce() -> Self) -> Self {
        self | f()
    }
    /// `self & f()`; a scalar evaluates `f` only when `self` is true (`&&`).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    fn and_also(self, f: impl FnOnce() -> Self) -> Self {
        self & f()
    }
    /// Runs `f(self)` if any lane holds: a scalar's `if`, for lanes an update that `f` limits to
    /// the lanes of the mask it is given (with [`Lane::select`]).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    fn any_then(self, f: impl FnOnce(Self)) {
        if self.any() {
            f(self)
        }
    }
}

impl Mask for bool {
    #[inline]
    fn splat(b: bool) -> Self {
        b
    }
    #[inline]
    fn or_else(self, f: impl FnOnce() -> Self) -> Self {
        self || f()
    }
    #[inline]
    fn and_also(self, f: impl FnOnce() -> Self) -> Self {
        self && f()
    }
    #[inline]
    fn any(self) -> bool {
        self
    }
    #[inline]
    fn all(self) -> bool {
        self
    }
}

/// One value per lane of IEEE binary floating point, with IEEE's correctly rounded `+ − × ÷`
/// and square root in every lane (what makes a lane bit-identical to the scalar run).
pub trait Lane:
    Copy
    + Default
    + core::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The scalar of one lane.
    type Scalar: Real;
    /// What a comparison yields.
    type Mask: Mask;
    /// Number of lanes.
    const LANES: usize;
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 2.
    const TWO: Self;
    /// 1/2.
    const HALF: Self;
    /// `x` in every lane.
    fn splat(x: Self::Scalar) -> Self;
    /// Lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> Self::Scalar) -> Self;
    /// Lane `i` (`< LANES`; lane 0 otherwise).
    fn lane(self, i: usize) -> Self::Scalar;
    /// Square root (correctly rounded).
    fn sqrt(self) -> Self;
    /// Absolute value (the sign bit cleared).
    fn abs(self) -> Self;
    /// The magnitude of `self` with the sign bit of `sign` (IEEE 754 copySign).
    fn copysign(self, sign: Self) -> Self;
    /// `self < rhs` (false where either is NaN).
    fn less(self, rhs: Self) -> Self::Mask;
    /// `self <= rhs` (false where either is NaN).
    fn less_eq(self, rhs: Self) -> Self::Mask;
    /// `self > rhs` (false where either is NaN).
    fn greater(self, rhs: Self) -> Self::Mask;
    /// Neither NaN nor infinite.
    fn finite(self) -> Self::Mask;
    /// `t` where `mask` holds, else `f`.
    fn select(mask: Self::Mask, t: Self, f: Self) -> Self;
    /// `f(i)` if it is the same for every lane `i`, else `None`: what lanes must share (a
    /// method, a kind of estimator) to be stepped together.
    fn uniform<T: PartialEq>(f: impl Fn(usize) -> T) -> Option<T> {
        let first = f(0);
        (1..Self::LANES).all(|i| f(i) == first).then_some(first)
    }
    /// `t()` where `mask` holds, else `f()`: a scalar computes only the side it takes (the
    /// branch written out), lanes compute both and [`Lane::select`].
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    fn choose(mask: Self::Mask, t: impl FnOnce() -> Self, f: impl FnOnce() -> Self) -> Self {
        Self::select(mask, t(), f())
    }
    /// `rhs` where `rhs < self`, else `self` (so `self` where either is NaN).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    fn min(self, rhs: Self) -> Self {
        Self::select(rhs.less(self), rhs, self)
    }
    /// `rhs` where `rhs > self`, else `self` (so `self` where either is NaN).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    fn max(self, rhs: Self) -> Self {
        Self::select(rhs.greater(self), rhs, self)
    }
}

/// `Self` of the lanes `$lane(i)`: each field listed before `;` gathered lane by lane
/// ([`Lane::from_fn`]), each field after it the same in every lane ([`Lane::uniform`], `None`
/// from the enclosing function otherwise).
macro_rules! gather_lanes {
    ($lane:ident: $($f:ident),*; $($u:ident),*) => {
        Self {
            $($f: R::from_fn(|i| $lane(i).$f),)*
            $($u: R::uniform(|i| $lane(i).$u)?,)*
        }
    };
}
pub(crate) use gather_lanes;

/// A floating-point scalar with the few functions the core needs (from `libm`).
pub trait Real: Lane<Scalar = Self, Mask = bool> + PartialOrd {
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
    ($t:ty, $sqrt:path, $abs:path, $copysign:path, $exp:path) => {
        impl Lane for $t {
            type Scalar = $t;
            type Mask = bool;
            const LANES: usize = 1;
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const TWO: Self = 2.0;
            const HALF: Self = 0.5;
            #[inline]
            fn splat(x: Self) -> Self {
                x
            }
            #[inline]
            fn from_fn(mut f: impl FnMut(usize) -> Self) -> Self {
                f(0)
            }
            #[inline]
            fn lane(self, _: usize) -> Self {
                self
            }
            #[inline]
            fn sqrt(self) -> Self {
                $sqrt(self)
            }
            #[inline]
            fn abs(self) -> Self {
                $abs(self)
            }
            #[inline]
            fn copysign(self, sign: Self) -> Self {
                $copysign(self, sign)
            }
            #[inline]
            fn less(self, rhs: Self) -> bool {
                self < rhs
            }
            #[inline]
            fn less_eq(self, rhs: Self) -> bool {
                self <= rhs
            }
            #[inline]
            fn greater(self, rhs: Self) -> bool {
                self > rhs
            }
            #[inline]
            fn finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline]
            fn select(mask: bool, t: Self, f: Self) -> Self {
                if mask {
                    t
                } else {
                    f
                }
            }
            #[inline]
            fn choose(mask: bool, t: impl FnOnce() -> Self, f: impl FnOnce() -> Self) -> Self {
                if mask {
                    t()
                } else {
                    f()
                }
            }
        }

        impl Real for $t {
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

impl_real!(f32, sqrtf, libm::fabsf, copysignf, libm::expf);
impl_real!(f64, libm::sqrt, libm::fabs, copysign, libm::exp);

/// IEEE 754 copySign on the bits, always inlined (`libm`'s is a call where it is not inlined).
#[inline(always)]
fn copysignf(x: f32, sign: f32) -> f32 {
    f32::from_bits((x.to_bits() & !(1 << 31)) | (sign.to_bits() & (1 << 31)))
}

/// IEEE 754 copySign on the bits (see [`copysignf`]).
#[inline(always)]
fn copysign(x: f64, sign: f64) -> f64 {
    f64::from_bits((x.to_bits() & !(1 << 63)) | (sign.to_bits() & (1 << 63)))
}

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
