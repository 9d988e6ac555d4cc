//! The scalar type of the maths: `f32` on the control path (the MCU's float), `f64` for analysis.
//!
//! Every port, wall and estimator is generic over [`Real`], so the analysis probes in `f64`
//! exactly the code that runs in `f32` on the device. The per-sample steps ask only for
//! [`Lane`], which a SIMD vector of several independent runs (the lanes of a batched sweep) can
//! implement as well: a branch on a value is a comparison that yields a [`Mask`] and a
//! [`Lane::select`]. For `f32` and `f64` the mask is `bool` and `select` is an `if`, so the
//! scalar code does the same arithmetic in the same order as a written-out branch.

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
    #[inline]
    fn or_else(self, f: impl FnOnce() -> Self) -> Self {
        self | f()
    }
    /// `self & f()`; a scalar evaluates `f` only when `self` is true (`&&`).
    #[inline]
    fn and_also(self, f: impl FnOnce() -> Self) -> Self {
        self & f()
    }
    /// Runs `f(self)` if any lane holds: a scalar's `if`, for lanes an update that `f` limits to
    /// the lanes of the mask it is given (with [`Lane::select`]).
    #[inline]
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
    #[inline]
    fn choose(mask: Self::Mask, t: impl FnOnce() -> Self, f: impl FnOnce() -> Self) -> Self {
        Self::select(mask, t(), f())
    }
    /// `rhs` where `rhs < self`, else `self` (so `self` where either is NaN).
    #[inline]
    fn min(self, rhs: Self) -> Self {
        Self::select(rhs.less(self), rhs, self)
    }
    /// `rhs` where `rhs > self`, else `self` (so `self` where either is NaN).
    #[inline]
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
    ($t:ty, $sqrt:path, $abs:path, $exp:path) => {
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

impl_real!(f32, libm::sqrtf, libm::fabsf, libm::expf);
impl_real!(f64, libm::sqrt, libm::fabs, libm::exp);
