//! Four independent runs as the lanes of one SIMD vector: [`F32x4`] for the controller's `f32`
//! maths and [`F64x4`] for the plant's `f64` maths, both [`wtdr_core::Lane`]s, so the core's
//! per-sample steps compile for them as they do for `f32` and `f64`.
//!
//! Every lane operation is the IEEE operation of its scalar: `+ − × ÷` and the square root are
//! correctly rounded in both (SSE's `addps`/`sqrtps`, or the scalar operation on targets without
//! SIMD), negation flips the sign bit as the scalar `-x` does (not `0 − x`, which differs at
//! zero), and no multiply-add is fused. A lane therefore computes bit for bit what the scalar
//! run computes. The `f32` vectors come from the `wide` crate, the `f64` lanes are an array
//! that LLVM vectorises at the width of the code it is compiled into ([`array`], which follows
//! [`widest`]'s dispatch to x86-64-v3 and its AVX2), and the conversions between them come from
//! `safe_arch`, on which `wide` is built. Those crates, and `pulp` for the dispatch, hold all
//! of the `unsafe` code.

use core::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};
use std::sync::atomic::{AtomicBool, Ordering};
use wide::{f32x4, CmpGt, CmpLe, CmpLt};
use wtdr_core::{Lane, Mask};

/// Lanes per vector.
pub const LANES: usize = 4;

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

/// The storage of [`F64x4`]: four `f64` in an array, each operation a loop of the scalar
/// operation. LLVM compiles each loop to SIMD instructions of the width of the function it is
/// inlined into: two SSE2 halves in the portable build, one AVX register under [`widest`].
/// (`wide`'s `f64x4`, like the `f32x4` of [`F32x4`], fixes its instructions when the crate
/// is compiled, so it cannot follow a runtime dispatch.) Each lane's result is the scalar
/// operation's: IEEE `+ − × ÷ √` correctly rounded, sign and mask operations on the bits.
pub mod array {
    use core::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Sub};

    /// Four `f64`, aligned as one 256-bit vector.
    #[derive(Clone, Copy, Default, Debug, PartialEq)]
    #[repr(C, align(32))]
    pub struct Array4(pub [f64; 4]);

    /// The sign bit of an `f64`.
    const SIGN: u64 = 1 << 63;

    #[inline(always)]
    fn map2(a: Array4, b: Array4, f: impl Fn(f64, f64) -> f64) -> Array4 {
        Array4(core::array::from_fn(|i| f(a.0[i], b.0[i])))
    }

    #[inline(always)]
    fn bits2(a: Array4, b: Array4, f: impl Fn(u64, u64) -> u64) -> Array4 {
        map2(a, b, |x, y| f64::from_bits(f(x.to_bits(), y.to_bits())))
    }

    /// A mask lane: every bit set, or none.
    #[inline(always)]
    fn lane_mask(b: bool) -> f64 {
        f64::from_bits(if b { !0 } else { 0 })
    }

    impl Array4 {
        /// The lanes `a`.
        #[inline(always)]
        pub const fn new(a: [f64; 4]) -> Self {
            Array4(a)
        }
        /// `x` in every lane.
        #[inline(always)]
        pub fn splat(x: f64) -> Self {
            Array4([x; 4])
        }
        /// The lanes.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            self.0
        }
        /// Bit `i` is the sign bit of lane `i`.
        #[inline(always)]
        pub fn move_mask(self) -> i32 {
            (0..4).fold(0, |m, i| m | ((self.0[i].to_bits() >> 63) as i32) << i)
        }
        /// Some lane of this mask is set (a mask's lanes are all ones or zero, so any set bit
        /// is a set lane).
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
            Array4(self.0.map(f64::sqrt))
        }
        /// `|x|`: the sign bit cleared.
        #[inline(always)]
        pub fn abs(self) -> Self {
            Array4(self.0.map(|x| f64::from_bits(x.to_bits() & !SIGN)))
        }
        /// The magnitude of `self` with the sign bit of `sign`.
        #[inline(always)]
        pub fn copysign(self, sign: Self) -> Self {
            bits2(self, sign, |m, s| (m & !SIGN) | (s & SIGN))
        }
        /// `self < rhs` as a mask.
        #[inline(always)]
        pub fn cmp_lt(self, rhs: Self) -> Self {
            map2(self, rhs, |a, b| lane_mask(a < b))
        }
        /// `self <= rhs` as a mask.
        #[inline(always)]
        pub fn cmp_le(self, rhs: Self) -> Self {
            map2(self, rhs, |a, b| lane_mask(a <= b))
        }
        /// `self > rhs` as a mask.
        #[inline(always)]
        pub fn cmp_gt(self, rhs: Self) -> Self {
            map2(self, rhs, |a, b| lane_mask(a > b))
        }
        /// `t` where this mask's lane is set, `f` where it is not, bit by bit.
        #[inline(always)]
        pub fn blend(self, t: Self, f: Self) -> Self {
            Array4(core::array::from_fn(|i| {
                let m = self.0[i].to_bits();
                f64::from_bits((t.0[i].to_bits() & m) | (f.0[i].to_bits() & !m))
            }))
        }
        /// `self < rhs ? self : rhs` in every lane (MINPD's rule).
        #[inline(always)]
        pub fn fast_min(self, rhs: Self) -> Self {
            map2(self, rhs, |a, b| if a < b { a } else { b })
        }
        /// `self > rhs ? self : rhs` in every lane (MAXPD's rule).
        #[inline(always)]
        pub fn fast_max(self, rhs: Self) -> Self {
            map2(self, rhs, |a, b| if a > b { a } else { b })
        }
    }

    macro_rules! binary {
        ($tr:ident, $f:ident, $op:tt, $via:ident) => {
            impl $tr for Array4 {
                type Output = Self;
                #[inline(always)]
                fn $f(self, rhs: Self) -> Self {
                    $via(self, rhs, |a, b| a $op b)
                }
            }
        };
    }
    binary!(Add, add, +, map2);
    binary!(Sub, sub, -, map2);
    binary!(Mul, mul, *, map2);
    binary!(Div, div, /, map2);
    binary!(BitAnd, bitand, &, bits2);
    binary!(BitOr, bitor, |, bits2);
    binary!(BitXor, bitxor, ^, bits2);
}
use array::Array4;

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
            #[inline]
            pub fn bits(self) -> u32 {
                self.0.move_mask() as u32
            }

            /// Lane `i` holds.
            #[inline]
            pub fn test(self, i: usize) -> bool {
                self.bits() >> i & 1 == 1
            }

            /// Lane `i` holds where bit `i` of `bits` is set.
            #[inline]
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
            #[inline]
            fn bitand(self, rhs: Self) -> Self {
                $mask(self.0 & rhs.0)
            }
        }

        impl BitOr for $mask {
            type Output = Self;
            #[inline]
            fn bitor(self, rhs: Self) -> Self {
                $mask(self.0 | rhs.0)
            }
        }

        impl Not for $mask {
            type Output = Self;
            #[inline]
            fn not(self) -> Self {
                $mask(self.0 ^ $simd::splat(<$t>::from_bits(!0)))
            }
        }

        impl Mask for $mask {
            #[inline]
            fn splat(b: bool) -> Self {
                $mask($simd::splat(<$t>::from_bits(if b { !0 } else { 0 })))
            }
            #[inline]
            fn any(self) -> bool {
                self.0.any()
            }
            #[inline]
            fn all(self) -> bool {
                self.0.all()
            }
        }

        impl Add for $name {
            type Output = Self;
            #[inline]
            fn add(self, rhs: Self) -> Self {
                $name(self.0 + rhs.0)
            }
        }

        impl Sub for $name {
            type Output = Self;
            #[inline]
            fn sub(self, rhs: Self) -> Self {
                $name(self.0 - rhs.0)
            }
        }

        impl Mul for $name {
            type Output = Self;
            #[inline]
            fn mul(self, rhs: Self) -> Self {
                $name(self.0 * rhs.0)
            }
        }

        impl Div for $name {
            type Output = Self;
            #[inline]
            fn div(self, rhs: Self) -> Self {
                $name(self.0 / rhs.0)
            }
        }

        impl Neg for $name {
            type Output = Self;
            /// The sign bit flipped, as the scalar `-x`.
            #[inline]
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
            #[inline]
            fn splat(x: $t) -> Self {
                $name($simd::splat(x))
            }
            #[inline]
            fn from_fn(f: impl FnMut(usize) -> $t) -> Self {
                $name($simd::new(core::array::from_fn(f)))
            }
            #[inline]
            fn lane(self, i: usize) -> $t {
                self.0
                    .to_array()
                    .get(i)
                    .copied()
                    .unwrap_or(self.0.to_array()[0])
            }
            #[inline]
            fn sqrt(self) -> Self {
                $name(self.0.sqrt())
            }
            #[inline]
            fn abs(self) -> Self {
                $name(self.0.abs())
            }
            #[inline]
            fn copysign(self, sign: Self) -> Self {
                $name(self.0.copysign(sign.0))
            }
            #[inline]
            fn less(self, rhs: Self) -> $mask {
                $mask(self.0.cmp_lt(rhs.0))
            }
            #[inline]
            fn less_eq(self, rhs: Self) -> $mask {
                $mask(self.0.cmp_le(rhs.0))
            }
            #[inline]
            fn greater(self, rhs: Self) -> $mask {
                $mask(self.0.cmp_gt(rhs.0))
            }
            /// `|x| < ∞`, false for NaN (one compare: `wide`'s `is_finite` takes integer
            /// compares that SSE2 lacks for 64-bit lanes).
            #[inline]
            fn finite(self) -> $mask {
                $mask(self.0.abs().cmp_lt($simd::splat(<$t>::INFINITY)))
            }
            #[inline]
            fn select(mask: $mask, t: Self, f: Self) -> Self {
                $name(mask.0.blend(t.0, f.0))
            }
            /// [`Lane::min`] as one instruction: SSE's `min(a, b)` is `a < b ? a : b` (Intel
            /// SDM, MINPS/MINPD: the second operand where either is NaN or both are zeros), so
            /// `min(rhs, self)` is the trait's `select(rhs < self, rhs, self)`, lane by lane.
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            #[inline]
            fn min(self, rhs: Self) -> Self {
                $name(rhs.0.fast_min(self.0))
            }
            /// [`Lane::max`] as one instruction, as [`Lane::min`] (MAXPS/MAXPD: `a > b ? a : b`).
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            #[inline]
            fn max(self, rhs: Self) -> Self {
                $name(rhs.0.fast_max(self.0))
            }
        }
    };
}

lanes!(
    F32x4,
    M32x4,
    f32x4,
    f32,
    "Four `f32` lanes.",
    "A comparison of [`F32x4`]s: every bit of a lane set, or none."
);
lanes!(
    F64x4,
    M64x4,
    Array4,
    f64,
    "Four `f64` lanes.",
    "A comparison of [`F64x4`]s: every bit of a lane set, or none."
);

impl M32x4 {
    /// The same lanes as a mask of [`F64x4`].
    #[inline]
    pub fn widen(self) -> M64x4 {
        #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
        {
            M64x4(sse2::widen_mask(self.0))
        }
        #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
        {
            // A lane of all ones or none, as a 32-bit integer, sign-extended to 64 bits.
            M64x4(Array4::new(self.0.to_array().map(|m| {
                f64::from_bits(i64::from(m.to_bits() as i32) as u64)
            })))
        }
    }
}

/// The `f32` lanes of `x`, exactly, as `f64` lanes.
#[inline]
pub fn widen(x: F32x4) -> F64x4 {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    {
        F64x4(sse2::widen(x.0))
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    {
        F64x4(Array4::new(x.0.to_array().map(f64::from)))
    }
}

/// The scalar conversion that [`counts`] does in every lane: `r as i32` (Rust's cast: toward
/// zero, saturating at the `i32` range), except that NaN reads as `i32::MAX`.
#[inline]
pub fn count_of(r: f64) -> i32 {
    if r.is_nan() {
        i32::MAX
    } else {
        r as i32
    }
}

/// [`count_of`] in every lane, then that whole number as `f32` (`as f32`: to nearest, ties to
/// even).
#[inline]
pub fn counts(r: F64x4) -> F32x4 {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    {
        F32x4(sse2::counts(r.0))
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    {
        F32x4::from_fn(|l| count_of(r.lane(l)) as f32)
    }
}

/// The conversions between the `f32` and the `f64` lanes as SSE2's own instructions (through
/// `safe_arch`, which holds their `unsafe`): `wide` converts lane by lane there. Each is the
/// scalar conversion in every lane, as `tests` check on the edge cases of each.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
mod sse2 {
    use super::Array4;
    use safe_arch::{
        convert_to_m128_from_i32_m128i, convert_to_m128d_from_lower2_m128, m128, m128d, m128i,
        max_m128d, min_m128d, move_high_low_m128, truncate_m128d_to_m128i, unpack_high_i32_m128i,
        unpack_low_i32_m128i, unpack_low_i64_m128i,
    };
    use wide::f32x4;

    /// CVTPS2PD of the low and (moved down by MOVHLPS) the high two lanes: exact, as
    /// `f64::from(f32)`, which is CVTSS2SD.
    #[inline]
    pub(super) fn widen(x: f32x4) -> Array4 {
        let x: m128 = bytemuck::cast(x);
        join([
            convert_to_m128d_from_lower2_m128(x),
            convert_to_m128d_from_lower2_m128(move_high_low_m128(x, x)),
        ])
    }

    /// The two SSE2 halves as one value of four lanes.
    #[inline(always)]
    fn join(h: [m128d; 2]) -> Array4 {
        let [a, b] = h.map(|h| h.to_array());
        Array4::new([a[0], a[1], b[0], b[1]])
    }

    /// Four lanes as two SSE2 halves.
    #[inline(always)]
    fn split(x: Array4) -> [m128d; 2] {
        let a = x.to_array();
        [
            m128d::from_array([a[0], a[1]]),
            m128d::from_array([a[2], a[3]]),
        ]
    }

    /// Each 32-bit lane of all ones or none, twice: the 64-bit lane of all ones or none.
    #[inline]
    pub(super) fn widen_mask(m: f32x4) -> Array4 {
        let m: m128i = bytemuck::cast(m);
        let halves: [m128d; 2] =
            [unpack_low_i32_m128i(m, m), unpack_high_i32_m128i(m, m)].map(bytemuck::cast);
        join(halves)
    }

    /// [`super::count_of`] as f32 in every lane. MINPD returns its second operand when either
    /// is NaN (Intel SDM), so NaN becomes `i32::MAX` first; the clamp to the `i32` range is
    /// Rust's saturation; CVTTPD2DQ truncates toward zero, exact inside that range; CVTDQ2PS
    /// rounds to nearest, ties to even (MXCSR's default, which Rust's `as f32` assumes too).
    #[inline]
    pub(super) fn counts(r: Array4) -> f32x4 {
        let halves = split(r);
        let hi = m128d::from_array([i32::MAX as f64; 2]);
        let lo = m128d::from_array([i32::MIN as f64; 2]);
        let [a, b] = halves.map(|h| truncate_m128d_to_m128i(max_m128d(min_m128d(h, hi), lo)));
        bytemuck::cast(convert_to_m128_from_i32_m128i(unpack_low_i64_m128i(a, b)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negation_flips_the_sign_of_zero_as_the_scalar_does() {
        // IEEE 754 §5.5.1: negate flips the sign bit, so −(+0) = −0, while 0 − (+0) = +0.
        let z = -F32x4::ZERO;
        assert!((0..LANES).all(|i| z.lane(i).to_bits() == (-0.0f32).to_bits()));
        // And in the f64 lanes (an array of their own): negation and the absolute value are
        // the scalar's operations on the sign bit, NaNs and zeros included (§5.5.1).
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
            let x = F64x4::from_fn(|i| chunk[i]);
            let (n, a) = (-x, x.abs());
            for (i, &c) in chunk.iter().enumerate() {
                assert_eq!(n.lane(i).to_bits(), (-c).to_bits(), "-{c}");
                assert_eq!(a.lane(i).to_bits(), c.abs().to_bits(), "|{c}|");
            }
        }
    }

    #[test]
    fn a_mask_holds_in_the_lanes_whose_comparison_holds() {
        // Every set of lanes (the 16 subsets of 4), built by a comparison: `bits`, `any` and
        // `all` read back that set, in both widths.
        for set in 0u32..16 {
            let x = F64x4::from_fn(|i| if set >> i & 1 == 1 { -1.0 } else { 1.0 });
            let m = x.less(F64x4::ZERO);
            let y = F32x4::from_fn(|i| if set >> i & 1 == 1 { -1.0 } else { 1.0 });
            let m32 = y.less(F32x4::ZERO);
            for (bits, any, all) in [
                (m.bits(), m.any(), m.all()),
                (m32.bits(), m32.any(), m32.all()),
            ] {
                assert_eq!(bits, set);
                assert_eq!(any, set != 0);
                assert_eq!(all, set == 15);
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
                let got = F64x4::splat(m).copysign(F64x4::from_fn(|i| chunk[i]));
                let got32 = F32x4::splat(m as f32).copysign(F32x4::from_fn(|i| chunk[i] as f32));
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
        let a = F64x4::from_fn(|i| i as f64);
        let m = a.less(F64x4::splat(1.5));
        assert_eq!(m.bits(), 0b0011);
        let s = F64x4::select(m, F64x4::splat(-1.0), a);
        assert_eq!(s.0.to_array(), [-1.0, -1.0, 2.0, 3.0]);
        assert_eq!((!m).bits(), 0b1100);
        assert_eq!(M64x4::from_bits(0b0101).bits(), 0b0101);
        assert!(F32x4::splat(f32::NAN).finite().bits() == 0);
        // IEEE 754 §5.7.2 isFinite: zero, subnormal or normal; not infinite, not NaN.
        let v = [f64::MAX, f64::INFINITY, f64::NAN, -f64::from_bits(1)];
        let m = F64x4::from_fn(|i| v[i]).finite();
        assert!((0..LANES).all(|i| m.test(i) == v[i].is_finite()));
        assert_eq!(m.bits(), 0b1001);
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
                let b = F64x4::from_fn(|i| chunk[i]);
                let (lo, hi) = (F64x4::splat(a).min(b), F64x4::splat(a).max(b));
                let (lo32, hi32) = {
                    let b32 = F32x4::from_fn(|i| chunk[i] as f32);
                    (
                        F32x4::splat(a as f32).min(b32),
                        F32x4::splat(a as f32).max(b32),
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
            let r = F64x4::from_fn(|i| chunk.get(i).copied().unwrap_or(0.0));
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
        let x = [f32::from_bits(1), -0.0, f32::INFINITY, -3.25e38];
        let y = [1.5, f32::NEG_INFINITY, f32::MAX, -f32::MIN_POSITIVE];
        for x in [x, y] {
            let w = widen(F32x4::from_fn(|i| x[i]));
            for (i, &xi) in x.iter().enumerate() {
                assert_eq!(w.lane(i).to_bits(), (xi as f64).to_bits());
            }
        }
        for bits in 0..16 {
            let m = M32x4::from_bits(bits).widen();
            assert_eq!(m.bits(), bits);
            let s = F64x4::select(m, F64x4::ONE, F64x4::ZERO);
            assert!((0..LANES).all(|i| s.lane(i) == f64::from(bits >> i & 1)));
        }
    }
}
