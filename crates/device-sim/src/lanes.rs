//! Eight independent runs as the lanes of SIMD vectors: [`F32x8`] for the controller's `f32`
//! maths and [`F64x8`] for the plant's `f64` maths, both [`wtdr_core::Lane`]s, so the core's
//! per-sample steps compile for them as they do for `f32` and `f64`.
//!
//! Every lane operation is the IEEE operation of its scalar: `+ − × ÷` and the square root are
//! correctly rounded in both (SSE's and AVX's `addps`/`sqrtpd`, or the scalar operation on
//! targets without SIMD), negation flips the sign bit as the scalar `-x` does (not `0 − x`,
//! which differs at zero), and no multiply-add is fused. A lane therefore computes bit for bit
//! what the scalar run computes. Both are arrays that LLVM vectorises at the width of the code
//! they are compiled into ([`array`](mod@array), which follows [`widest`]'s dispatch to
//! x86-64-v3): one AVX register holds the eight `f32` lanes, two hold the `f64` lanes. The
//! crate has no `unsafe` code; `pulp`, for the dispatch, holds its one call.

use core::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};
use std::sync::atomic::{AtomicBool, Ordering};
use wtdr_core::{Lane, Mask};

/// Lanes per vector.
pub const LANES: usize = 8;

/// Set by [`set_portable`].
static PORTABLE: AtomicBool = AtomicBool::new(false);

/// Whether [`widest`] runs its second compilation on this processor (and [`set_portable`] does
/// not hold it back).
pub fn runs_wide() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        !PORTABLE.load(Ordering::Relaxed) && pulp::x86::V3::is_available()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Makes [`widest`] run the portable build's code even where the processor has x86-64-v3
/// (`true`), or choose again (`false`): for tests and benches that compare the two, which give
/// the same bits.
pub fn set_portable(on: bool) {
    PORTABLE.store(on, Ordering::Relaxed);
}

/// Work that [`widest`] runs. Only code inlined into the dispatched function is compiled for
/// the wider instructions, so [`Widest::run`] is `#[inline(always)]` (a closure would be a
/// function of its own), and so should be what it calls: `#[inline]` leaves that to LLVM (the
/// bits are the same either way, only the instructions differ).
pub trait Widest {
    /// What the work returns.
    type Output;
    /// Does the work.
    fn run(self) -> Self::Output;
}

/// `work.run()`, compiled a second time for x86-64-v3 (AVX, AVX2, FMA, BMI1/2, LZCNT and the
/// SSE levels below them: `pulp`'s `V3`) and run so where the processor has all of them (a
/// runtime check, through `pulp`, which holds the one `unsafe` call); elsewhere as the portable
/// build compiles it. `pulp`'s `x86-v4` feature stays off, so AVX-512 is never chosen.
///
/// The two compilations compute the same bits: LLVM fuses no multiply-add that the source does
/// not ask for (Rust sets no contraction flag), so the x86-64-v3 code does the same correctly
/// rounded IEEE operations in the same order, only more of them per instruction.
#[inline(always)]
pub fn widest<W: Widest>(work: W) -> W::Output {
    if PORTABLE.load(Ordering::Relaxed) {
        return work.run();
    }
    #[cfg(target_arch = "x86_64")]
    {
        struct Op<W>(W);
        impl<W: Widest> pulp::WithSimd for Op<W> {
            type Output = W::Output;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _: S) -> W::Output {
                self.0.run()
            }
        }
        pulp::Arch::new().dispatch(Op(work))
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        work.run()
    }
}

/// The storage of [`F32x8`] and [`F64x8`]: [`LANES`] floats in an array, each operation a loop
/// of the scalar operation. LLVM compiles each loop to SIMD instructions of the width of the
/// function it is inlined into: SSE2 registers in the portable build, AVX registers under
/// [`widest`]. (A SIMD crate's vector types fix their instructions when the crate is compiled,
/// so they cannot follow a runtime dispatch.) Each lane's result is the scalar operation's:
/// IEEE `+ − × ÷ √` correctly rounded, sign and mask operations on the bits.
pub mod array {
    use super::LANES;
    use core::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Sub};

    macro_rules! array {
        ($name:ident, $t:ty, $bits:ty, $align:literal, $doc:literal) => {
            #[doc = $doc]
            #[derive(Clone, Copy, Default, Debug, PartialEq)]
            #[repr(C, align($align))]
            pub struct $name(pub [$t; LANES]);

            impl $name {
                /// The sign bit.
                const SIGN: $bits = 1 << (<$bits>::BITS - 1);

                #[inline(always)]
                fn map2(a: Self, b: Self, f: impl Fn($t, $t) -> $t) -> Self {
                    $name(core::array::from_fn(|i| f(a.0[i], b.0[i])))
                }

                #[inline(always)]
                fn bits2(a: Self, b: Self, f: impl Fn($bits, $bits) -> $bits) -> Self {
                    Self::map2(a, b, |x, y| <$t>::from_bits(f(x.to_bits(), y.to_bits())))
                }

                /// A mask lane: every bit set, or none.
                #[inline(always)]
                fn lane_mask(b: bool) -> $t {
                    <$t>::from_bits(if b { !0 } else { 0 })
                }

                /// The lanes `a`.
                #[inline(always)]
                pub const fn new(a: [$t; LANES]) -> Self {
                    $name(a)
                }
                /// `x` in every lane.
                #[inline(always)]
                pub fn splat(x: $t) -> Self {
                    $name([x; LANES])
                }
                /// The lanes.
                #[inline(always)]
                pub fn to_array(self) -> [$t; LANES] {
                    self.0
                }
                /// Bit `i` is the sign bit of lane `i`.
                #[inline(always)]
                pub fn move_mask(self) -> u32 {
                    (0..LANES).fold(0, |m, i| {
                        m | ((self.0[i].to_bits() >> (<$bits>::BITS - 1)) as u32) << i
                    })
                }
                /// Some lane of this mask is set (a mask's lanes are all ones or zero, so any
                /// set bit is a set lane).
                #[inline(always)]
                pub fn any(self) -> bool {
                    self.0.iter().fold(0, |a, x| a | x.to_bits()) != 0
                }
                /// Every lane of this mask is set.
                #[inline(always)]
                pub fn all(self) -> bool {
                    self.0.iter().fold(!0, |a, x| a & x.to_bits()) == !0
                }
                /// `√x` in every lane, correctly rounded.
                #[inline(always)]
                pub fn sqrt(self) -> Self {
                    $name(self.0.map(<$t>::sqrt))
                }
                /// `|x|`: the sign bit cleared.
                #[inline(always)]
                pub fn abs(self) -> Self {
                    $name(self.0.map(|x| <$t>::from_bits(x.to_bits() & !Self::SIGN)))
                }
                /// The magnitude of `self` with the sign bit of `sign`.
                #[inline(always)]
                pub fn copysign(self, sign: Self) -> Self {
                    Self::bits2(self, sign, |m, s| (m & !Self::SIGN) | (s & Self::SIGN))
                }
                /// `self < rhs` as a mask.
                #[inline(always)]
                pub fn cmp_lt(self, rhs: Self) -> Self {
                    Self::map2(self, rhs, |a, b| Self::lane_mask(a < b))
                }
                /// `self <= rhs` as a mask.
                #[inline(always)]
                pub fn cmp_le(self, rhs: Self) -> Self {
                    Self::map2(self, rhs, |a, b| Self::lane_mask(a <= b))
                }
                /// `self > rhs` as a mask.
                #[inline(always)]
                pub fn cmp_gt(self, rhs: Self) -> Self {
                    Self::map2(self, rhs, |a, b| Self::lane_mask(a > b))
                }
                /// `t` where this mask's lane is set, `f` where it is not, bit by bit.
                #[inline(always)]
                pub fn blend(self, t: Self, f: Self) -> Self {
                    $name(core::array::from_fn(|i| {
                        let m = self.0[i].to_bits();
                        <$t>::from_bits((t.0[i].to_bits() & m) | (f.0[i].to_bits() & !m))
                    }))
                }
                /// `self < rhs ? self : rhs` in every lane (MINPS's and MINPD's rule).
                #[inline(always)]
                pub fn fast_min(self, rhs: Self) -> Self {
                    Self::map2(self, rhs, |a, b| if a < b { a } else { b })
                }
                /// `self > rhs ? self : rhs` in every lane (MAXPS's and MAXPD's rule).
                #[inline(always)]
                pub fn fast_max(self, rhs: Self) -> Self {
                    Self::map2(self, rhs, |a, b| if a > b { a } else { b })
                }
            }

            array!(@op $name, Add, add, +, map2);
            array!(@op $name, Sub, sub, -, map2);
            array!(@op $name, Mul, mul, *, map2);
            array!(@op $name, Div, div, /, map2);
            array!(@op $name, BitAnd, bitand, &, bits2);
            array!(@op $name, BitOr, bitor, |, bits2);
            array!(@op $name, BitXor, bitxor, ^, bits2);
        };
        (@op $name:ident, $tr:ident, $f:ident, $op:tt, $via:ident) => {
            impl $tr for $name {
                type Output = Self;
                #[inline(always)]
                fn $f(self, rhs: Self) -> Self {
                    Self::$via(self, rhs, |a, b| a $op b)
                }
            }
        };
    }

    array!(
        ArrayF32,
        f32,
        u32,
        32,
        "`LANES` `f32`, aligned as one 256-bit vector."
    );
    array!(
        ArrayF64,
        f64,
        u64,
        64,
        "`LANES` `f64`, aligned as two 256-bit vectors."
    );
}
use array::{ArrayF32, ArrayF64};

macro_rules! lanes {
    ($name:ident, $mask:ident, $simd:ident, $t:ty, $doc:literal, $mask_doc:literal) => {
        #[doc = $doc]
        #[derive(Clone, Copy, Default)]
        pub struct $name(pub $simd);

        #[doc = $mask_doc]
        #[derive(Clone, Copy, Default)]
        pub struct $mask($simd);

        impl core::fmt::Debug for $name {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                self.0.to_array().fmt(f)
            }
        }

        impl core::fmt::Debug for $mask {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                (0..LANES).map(|i| self.test(i)).collect::<Vec<_>>().fmt(f)
            }
        }

        impl PartialEq for $mask {
            fn eq(&self, other: &Self) -> bool {
                self.bits() == other.bits()
            }
        }

        impl $mask {
            /// Bit `i` is lane `i`.
            #[inline(always)]
            pub fn bits(self) -> u32 {
                self.0.move_mask()
            }

            /// Lane `i` holds.
            #[inline(always)]
            pub fn test(self, i: usize) -> bool {
                self.bits() >> i & 1 == 1
            }

            /// Lane `i` holds where bit `i` of `bits` is set.
            #[inline(always)]
            pub fn from_bits(bits: u32) -> Self {
                let on = <$t>::from_bits(!0);
                $mask($simd::new(core::array::from_fn(|i| {
                    if bits >> i & 1 == 1 {
                        on
                    } else {
                        0.0
                    }
                })))
            }
        }

        impl BitAnd for $mask {
            type Output = Self;
            #[inline(always)]
            fn bitand(self, rhs: Self) -> Self {
                $mask(self.0 & rhs.0)
            }
        }

        impl BitOr for $mask {
            type Output = Self;
            #[inline(always)]
            fn bitor(self, rhs: Self) -> Self {
                $mask(self.0 | rhs.0)
            }
        }

        impl Not for $mask {
            type Output = Self;
            #[inline(always)]
            fn not(self) -> Self {
                $mask(self.0 ^ $simd::splat(<$t>::from_bits(!0)))
            }
        }

        impl Mask for $mask {
            #[inline(always)]
            fn splat(b: bool) -> Self {
                $mask($simd::splat(<$t>::from_bits(if b { !0 } else { 0 })))
            }
            #[inline(always)]
            fn any(self) -> bool {
                self.0.any()
            }
            #[inline(always)]
            fn all(self) -> bool {
                self.0.all()
            }
        }

        impl Add for $name {
            type Output = Self;
            #[inline(always)]
            fn add(self, rhs: Self) -> Self {
                $name(self.0 + rhs.0)
            }
        }

        impl Sub for $name {
            type Output = Self;
            #[inline(always)]
            fn sub(self, rhs: Self) -> Self {
                $name(self.0 - rhs.0)
            }
        }

        impl Mul for $name {
            type Output = Self;
            #[inline(always)]
            fn mul(self, rhs: Self) -> Self {
                $name(self.0 * rhs.0)
            }
        }

        impl Div for $name {
            type Output = Self;
            #[inline(always)]
            fn div(self, rhs: Self) -> Self {
                $name(self.0 / rhs.0)
            }
        }

        impl Neg for $name {
            type Output = Self;
            /// The sign bit flipped, as the scalar `-x`.
            #[inline(always)]
            fn neg(self) -> Self {
                $name(self.0 ^ $simd::splat(-0.0))
            }
        }

        impl Lane for $name {
            type Scalar = $t;
            type Mask = $mask;
            const LANES: usize = LANES;
            const ZERO: Self = $name($simd::new([0.0; LANES]));
            const ONE: Self = $name($simd::new([1.0; LANES]));
            const TWO: Self = $name($simd::new([2.0; LANES]));
            const HALF: Self = $name($simd::new([0.5; LANES]));
            #[inline(always)]
            fn splat(x: $t) -> Self {
                $name($simd::splat(x))
            }
            #[inline(always)]
            fn from_fn(f: impl FnMut(usize) -> $t) -> Self {
                $name($simd::new(core::array::from_fn(f)))
            }
            #[inline(always)]
            fn lane(self, i: usize) -> $t {
                self.0
                    .to_array()
                    .get(i)
                    .copied()
                    .unwrap_or(self.0.to_array()[0])
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                $name(self.0.sqrt())
            }
            #[inline(always)]
            fn abs(self) -> Self {
                $name(self.0.abs())
            }
            #[inline(always)]
            fn copysign(self, sign: Self) -> Self {
                $name(self.0.copysign(sign.0))
            }
            #[inline(always)]
            fn less(self, rhs: Self) -> $mask {
                $mask(self.0.cmp_lt(rhs.0))
            }
            #[inline(always)]
            fn less_eq(self, rhs: Self) -> $mask {
                $mask(self.0.cmp_le(rhs.0))
            }
            #[inline(always)]
            fn greater(self, rhs: Self) -> $mask {
                $mask(self.0.cmp_gt(rhs.0))
            }
            /// `|x| < ∞`, false for NaN: one compare (a test of the exponent bits would take
            /// 64-bit integer compares, which SSE2 lacks).
            #[inline(always)]
            fn finite(self) -> $mask {
                $mask(self.0.abs().cmp_lt($simd::splat(<$t>::INFINITY)))
            }
            #[inline(always)]
            fn select(mask: $mask, t: Self, f: Self) -> Self {
                $name(mask.0.blend(t.0, f.0))
            }
            /// [`Lane::min`] as the array's `rhs < self ? rhs : self`, the trait's
            /// `select(rhs < self, rhs, self)` lane by lane, which x86 compiles to one
            /// instruction: SSE's `min(a, b)` is `a < b ? a : b` (Intel SDM, MINPS/MINPD: the
            /// second operand where either is NaN or both are zeros).
            #[inline(always)]
            fn min(self, rhs: Self) -> Self {
                $name(rhs.0.fast_min(self.0))
            }
            /// [`Lane::max`] as [`Lane::min`] (MAXPS/MAXPD: `a > b ? a : b`).
            #[inline(always)]
            fn max(self, rhs: Self) -> Self {
                $name(rhs.0.fast_max(self.0))
            }
        }
    };
}

lanes!(
    F32x8,
    M32x8,
    ArrayF32,
    f32,
    "Eight `f32` lanes.",
    "A comparison of [`F32x8`]s: every bit of a lane set, or none."
);
lanes!(
    F64x8,
    M64x8,
    ArrayF64,
    f64,
    "Eight `f64` lanes.",
    "A comparison of [`F64x8`]s: every bit of a lane set, or none."
);

impl M32x8 {
    /// The same lanes as a mask of [`F64x8`]: each 32-bit lane of all ones or none,
    /// sign-extended to 64 bits.
    #[inline(always)]
    pub fn widen(self) -> M64x8 {
        M64x8(ArrayF64::new(self.0.to_array().map(|m| {
            f64::from_bits(i64::from(m.to_bits() as i32) as u64)
        })))
    }
}

/// The `f32` lanes of `x`, exactly, as `f64` lanes (CVTPS2PD).
#[inline(always)]
pub fn widen(x: F32x8) -> F64x8 {
    F64x8(ArrayF64::new(x.0.to_array().map(f64::from)))
}

/// The scalar conversion that [`counts`] does in every lane: `r as i32` (Rust's cast: toward
/// zero, saturating at the `i32` range), except that NaN reads as `i32::MAX`.
#[inline(always)]
pub fn count_of(r: f64) -> i32 {
    if r.is_nan() {
        i32::MAX
    } else {
        r as i32
    }
}

/// [`count_of`] in every lane, then that whole number as `f32` (`as f32`: to nearest, ties to
/// even), in operations that vectorise (a float-to-integer cast does not, for its saturation):
/// - the clamp to the `i32` range, by MINPD's rule `a < b ? a : b` and MAXPD's `a > b ? a : b`
///   (the range's end where the value is NaN), which takes NaN to `i32::MAX`;
/// - the truncation toward zero, exact: for `|c| ≤ 2^31`, `(|c| + 2^52) − 2^52` is `|c|`
///   rounded to a whole number (the ulp in `[2^52, 2^53)` is 1), and one less where that
///   rounded up; the sign put back, and `+ 0` turns the `−0` of `c` in `(−1, 0]` into the `+0`
///   that the integer 0 gives;
/// - that whole number, exact in `f64`, to `f32` (CVTPD2PS, to nearest, ties to even: what
///   `as f32` does to the same value as an `i32`).
#[inline(always)]
pub fn counts(r: F64x8) -> F32x8 {
    let (hi, lo) = (i32::MAX as f64, i32::MIN as f64);
    let c = F64x8(
        r.0.fast_min(ArrayF64::splat(hi))
            .fast_max(ArrayF64::splat(lo)),
    );
    let a = c.abs();
    let big = F64x8::splat(4_503_599_627_370_496.0); // 2^52
    let n = (a + big) - big;
    let whole = n - F64x8::select(n.greater(a), F64x8::ONE, F64x8::ZERO);
    let t = whole.copysign(c) + F64x8::ZERO;
    F32x8(ArrayF32::new(t.0.to_array().map(|x| x as f32)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negation_flips_the_sign_of_zero_as_the_scalar_does() {
        // IEEE 754 §5.5.1: negate flips the sign bit, so −(+0) = −0, while 0 − (+0) = +0.
        let z = -F32x8::ZERO;
        assert!((0..LANES).all(|i| z.lane(i).to_bits() == (-0.0f32).to_bits()));
        // And in the f64 lanes: negation and the absolute value are the scalar's operations on
        // the sign bit, NaNs and zeros included (§5.5.1).
        let v = [
            0.0,
            -0.0,
            f64::NAN,
            -f64::NAN,
            -1.5,
            f64::INFINITY,
            1e-310,
            -f64::MAX,
        ];
        for chunk in v.chunks(LANES) {
            let x = F64x8::from_fn(|i| chunk[i]);
            let (n, a) = (-x, x.abs());
            for (i, &c) in chunk.iter().enumerate() {
                assert_eq!(n.lane(i).to_bits(), (-c).to_bits(), "-{c}");
                assert_eq!(a.lane(i).to_bits(), c.abs().to_bits(), "|{c}|");
            }
        }
    }

    #[test]
    fn a_mask_holds_in_the_lanes_whose_comparison_holds() {
        // Every set of lanes (the 256 subsets of 8), built by a comparison: `bits`, `any` and
        // `all` read back that set, in both widths.
        for set in 0u32..256 {
            let x = F64x8::from_fn(|i| if set >> i & 1 == 1 { -1.0 } else { 1.0 });
            let m = x.less(F64x8::ZERO);
            let y = F32x8::from_fn(|i| if set >> i & 1 == 1 { -1.0 } else { 1.0 });
            let m32 = y.less(F32x8::ZERO);
            for (bits, any, all) in [
                (m.bits(), m.any(), m.all()),
                (m32.bits(), m32.any(), m32.all()),
            ] {
                assert_eq!(bits, set);
                assert_eq!(any, set != 0);
                assert_eq!(all, set == 255);
            }
            assert_eq!(m32.widen().bits(), set);
        }
    }

    #[test]
    fn copysign_takes_the_sign_bit_as_the_scalar_does() {
        // IEEE 754 §5.5.1 copySign: the magnitude of the first operand, the sign bit of the
        // second, zeros and NaNs included; the scalar is std's `f64::copysign`.
        let v = [
            0.5,
            -0.0,
            0.0,
            -3.0,
            f64::NAN,
            -f64::NAN,
            f64::NEG_INFINITY,
            1e-310,
        ];
        for &m in &v {
            for chunk in v.chunks(LANES) {
                let got = F64x8::splat(m).copysign(F64x8::from_fn(|i| chunk[i]));
                let got32 = F32x8::splat(m as f32).copysign(F32x8::from_fn(|i| chunk[i] as f32));
                for (i, &s) in chunk.iter().enumerate() {
                    assert_eq!(got.lane(i).to_bits(), m.copysign(s).to_bits());
                    assert_eq!(
                        got32.lane(i).to_bits(),
                        (m as f32).copysign(s as f32).to_bits()
                    );
                    assert_eq!(m.copysign(s).to_bits(), Lane::copysign(m, s).to_bits());
                    let (m32, s32) = (m as f32, s as f32);
                    assert_eq!(
                        m32.copysign(s32).to_bits(),
                        Lane::copysign(m32, s32).to_bits()
                    );
                }
            }
        }
    }

    #[test]
    fn masks_select_lane_by_lane() {
        let a = F64x8::from_fn(|i| i as f64);
        let m = a.less(F64x8::splat(1.5));
        assert_eq!(m.bits(), 0b0000_0011);
        let s = F64x8::select(m, F64x8::splat(-1.0), a);
        assert_eq!(s.0.to_array(), [-1.0, -1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        assert_eq!((!m).bits(), 0b1111_1100);
        assert_eq!(M64x8::from_bits(0b0101_1010).bits(), 0b0101_1010);
        assert!(F32x8::splat(f32::NAN).finite().bits() == 0);
        // IEEE 754 §5.7.2 isFinite: zero, subnormal or normal; not infinite, not NaN.
        let v = [
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
            -f64::from_bits(1),
            -0.0,
            f64::NEG_INFINITY,
            -f64::NAN,
            1e300,
        ];
        let m = F64x8::from_fn(|i| v[i]).finite();
        assert!((0..LANES).all(|i| m.test(i) == v[i].is_finite()));
        assert_eq!(m.bits(), 0b1001_1001);
        let m32 = F32x8::from_fn(|i| v[i] as f32).finite();
        assert!((0..LANES).all(|i| m32.test(i) == (v[i] as f32).is_finite()));
    }

    #[test]
    fn min_and_max_are_the_selects_the_trait_defines() {
        // `Lane::min(a, b)` is `b < a ? b : a` and `max` is `b > a ? b : a`: where IEEE 754's
        // minimum would pick by sign (±0) or propagate NaN, these keep `a`. Every ordered pair
        // of the values below, the scalar definition computed here beside the lanes.
        let v = [
            0.0,
            -0.0,
            1.5,
            -2.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::from_bits(1),
        ];
        for &a in &v {
            for chunk in v.chunks(LANES) {
                let b = F64x8::from_fn(|i| chunk[i]);
                let (lo, hi) = (F64x8::splat(a).min(b), F64x8::splat(a).max(b));
                let (lo32, hi32) = {
                    let b32 = F32x8::from_fn(|i| chunk[i] as f32);
                    (
                        F32x8::splat(a as f32).min(b32),
                        F32x8::splat(a as f32).max(b32),
                    )
                };
                for (i, &bi) in chunk.iter().enumerate() {
                    let want_lo = if bi < a { bi } else { a };
                    let want_hi = if bi > a { bi } else { a };
                    assert_eq!(lo.lane(i).to_bits(), want_lo.to_bits(), "min({a}, {bi})");
                    assert_eq!(hi.lane(i).to_bits(), want_hi.to_bits(), "max({a}, {bi})");
                    let (a32, b32) = (a as f32, bi as f32);
                    let want_lo32 = if b32 < a32 { b32 } else { a32 };
                    let want_hi32 = if b32 > a32 { b32 } else { a32 };
                    assert_eq!(lo32.lane(i).to_bits(), want_lo32.to_bits());
                    assert_eq!(hi32.lane(i).to_bits(), want_hi32.to_bits());
                }
            }
        }
    }

    #[test]
    fn counts_are_the_scalar_cast_in_every_lane() {
        // `count_of` is Rust's `as i32` (the Reference, "numeric cast": toward zero, saturating,
        // NaN as 0) but for NaN, read as i32::MAX; then `as f32`. Computed here from those rules
        // for the range's edges, halves, signed zeros, the infinities and NaN.
        let edges = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            0.999_999_999_999,
            -1.5,
            2.5,
            16_777_217.0,
            -16_777_219.0,
            2_147_483_647.0,
            2_147_483_647.9,
            2_147_483_648.0,
            -2_147_483_648.0,
            -2_147_483_648.9,
            -2_147_483_649.0,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::from_bits(1),
            f64::MIN_POSITIVE,
        ];
        let rule = |r: f64| -> i32 {
            if r.is_nan() || r >= 2_147_483_648.0 {
                i32::MAX
            } else if r <= -2_147_483_649.0 {
                i32::MIN
            } else {
                r.trunc() as i32
            }
        };
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let random = (0..400).map(|_| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            // Magnitudes from 1e-3 to 1e12 counts, both signs.
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
            let m = 10f64.powf(-3.0 + 15.0 * u);
            if seed & 1 == 0 {
                m
            } else {
                -m
            }
        });
        let all: Vec<f64> = edges.into_iter().chain(random).collect();
        for chunk in all.chunks(LANES) {
            let r = F64x8::from_fn(|i| chunk.get(i).copied().unwrap_or(0.0));
            let c = counts(r);
            for i in 0..LANES {
                let want = rule(r.lane(i));
                assert_eq!(count_of(r.lane(i)), want, "count_of({})", r.lane(i));
                assert_eq!(
                    c.lane(i).to_bits(),
                    (want as f32).to_bits(),
                    "counts({})",
                    r.lane(i)
                );
            }
        }
    }

    #[test]
    fn widening_keeps_every_lane_as_the_scalar_cast_does() {
        // f32 -> f64 is exact (IEEE 754 §5.4.2): subnormals, −0 and infinities included.
        let x = [
            f32::from_bits(1),
            -0.0,
            f32::INFINITY,
            -3.25e38,
            1.5,
            f32::NEG_INFINITY,
            f32::MAX,
            -f32::MIN_POSITIVE,
        ];
        let mut y = x;
        y.reverse();
        for x in [x, y] {
            let w = widen(F32x8::from_fn(|i| x[i]));
            for (i, &xi) in x.iter().enumerate() {
                assert_eq!(w.lane(i).to_bits(), (xi as f64).to_bits());
            }
        }
        for bits in 0..256 {
            let m = M32x8::from_bits(bits).widen();
            assert_eq!(m.bits(), bits);
            let s = F64x8::select(m, F64x8::ONE, F64x8::ZERO);
            assert!((0..LANES).all(|i| s.lane(i) == f64::from(bits >> i & 1)));
        }
    }
}
