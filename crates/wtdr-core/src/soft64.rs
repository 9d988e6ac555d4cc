//! IEEE 754 binary64 addition and multiplication in integer arithmetic, rounded to nearest
//! (ties to even), for the few `f64` operations of [`crate::trig`]: exactly the results of a
//! hardware `f64` (tests below compare them bit for bit), in about 0.6 KB of Cortex-M4F code
//! where the compiler's general soft-float routines (every special case) take 2.6 KB.
//!
//! Domain: finite operands and results whose magnitudes lie in the normal range (the trig
//! kernels' values lie within 2^-100..2^32). Zero results are +0; infinities, NaNs and
//! subnormals are outside the domain (a result that would underflow is 0, one that would
//! overflow is infinite); no panic in any case.

use core::ops::{Add, Mul, Neg, Sub};

/// An `f64` by its bits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct F64(u64);

const FRAC_BITS: u32 = 52;
const IMPLICIT: u64 = 1 << FRAC_BITS;

/// `(a · b) / 2^64` and `(a · b) mod 2^64`, from 32-bit halves (no 128-bit library call).
pub(crate) fn mul_wide(a: u64, b: u64) -> (u64, u64) {
    let (a1, a0) = (a >> 32, a & 0xFFFF_FFFF);
    let (b1, b0) = (b >> 32, b & 0xFFFF_FFFF);
    let (lo, m1, m2, hi) = (a0 * b0, a0 * b1, a1 * b0, a1 * b1);
    let mid = (lo >> 32) + (m1 & 0xFFFF_FFFF) + (m2 & 0xFFFF_FFFF);
    let high = hi + (m1 >> 32) + (m2 >> 32) + (mid >> 32);
    (high, (mid << 32) | (lo & 0xFFFF_FFFF))
}

impl F64 {
    /// The value of `x` (exact).
    pub(crate) const fn new(x: f64) -> Self {
        Self(x.to_bits())
    }

    /// Sign, exponent `e` and 53-bit significand `m` with value `m · 2^e`; `m = 0` for zero.
    fn unpack(self) -> (bool, i32, u64) {
        let sign = self.0 >> 63 != 0;
        let biased = ((self.0 >> FRAC_BITS) & 0x7FF) as i32;
        let frac = self.0 & (IMPLICIT - 1);
        if biased == 0 {
            (sign, -1074, frac)
        } else {
            (sign, biased - 1075, frac | IMPLICIT)
        }
    }

    /// `±m · 2^e` for `m` in `[2^52, 2^53)` (already rounded).
    fn pack(sign: bool, e: i32, m: u64) -> Self {
        let s = u64::from(sign) << 63;
        let biased = e + 1075;
        if m == 0 || biased <= 0 {
            Self(s)
        } else if biased >= 0x7FF {
            Self(s | 0x7FF0_0000_0000_0000)
        } else {
            Self(s | (biased as u64) << FRAC_BITS | (m & (IMPLICIT - 1)))
        }
    }

    /// `±v · 2^e` rounded to 53 bits, `v` with its top bit at bit 63 (its low 11 bits round).
    fn round(sign: bool, e: i32, v: u64) -> Self {
        let mut m = v >> 11;
        let rest = v & 0x7FF;
        if rest > 0x400 || (rest == 0x400 && m & 1 == 1) {
            m += 1;
        }
        if m == IMPLICIT << 1 {
            Self::pack(sign, e + 12, m >> 1)
        } else {
            Self::pack(sign, e + 11, m)
        }
    }

    /// The `f32` nearest (ties to even), for a value in the normal `f32` range.
    pub(crate) fn to_f32(self) -> f32 {
        let (sign, e, m) = self.unpack();
        if m == 0 {
            return if sign { -0.0 } else { 0.0 };
        }
        let mut m32 = m >> 29;
        let rest = m & ((1 << 29) - 1);
        if rest > 1 << 28 || (rest == 1 << 28 && m32 & 1 == 1) {
            m32 += 1;
        }
        let mut e32 = e + 29;
        if m32 == 1 << 24 {
            m32 >>= 1;
            e32 += 1;
        }
        let biased = e32 + 150;
        let s = u32::from(sign) << 31;
        if biased <= 0 {
            f32::from_bits(s)
        } else if biased >= 0xFF {
            f32::from_bits(s | 0x7F80_0000)
        } else {
            f32::from_bits(s | (biased as u32) << 23 | (m32 as u32 & 0x7F_FFFF))
        }
    }

    /// The value of a finite `f32` (exact).
    pub(crate) fn from_f32(x: f32) -> Self {
        let b = x.to_bits();
        let sign = b >> 31 != 0;
        let biased = ((b >> 23) & 0xFF) as i32;
        let frac = u64::from(b & 0x7F_FFFF);
        if biased == 0 && frac == 0 {
            return Self(u64::from(sign) << 63);
        }
        let (e, m) = if biased == 0 {
            (-149, frac)
        } else {
            (biased - 150, frac | 1 << 23)
        };
        // Normalise to 53 bits.
        let shift = m.leading_zeros() - 11;
        Self::pack(sign, e - shift as i32, m << shift)
    }

    /// The integer value of an integral `f64` of magnitude below 2^31 (truncated otherwise).
    pub(crate) fn to_i32(self) -> i32 {
        let (sign, e, m) = self.unpack();
        let v = if e >= 0 {
            0
        } else {
            m.checked_shr(e.unsigned_abs()).unwrap_or(0) as i32
        };
        if sign {
            -v
        } else {
            v
        }
    }
}

impl Neg for F64 {
    type Output = Self;
    fn neg(self) -> Self {
        Self(self.0 ^ 1 << 63)
    }
}

impl Add for F64 {
    type Output = Self;
    fn add(self, other: Self) -> Self {
        let (sa, ea, ma) = self.unpack();
        let (sb, eb, mb) = other.unpack();
        if mb == 0 {
            return if ma == 0 { Self(0) } else { self };
        }
        if ma == 0 {
            return other;
        }
        // (s, e, m) of the larger magnitude first; 10 guard bits below the significands.
        let ((s1, e1, m1), (s2, e2, m2)) = if (ea, ma) >= (eb, mb) {
            ((sa, ea, ma), (sb, eb, mb))
        } else {
            ((sb, eb, mb), (sa, ea, ma))
        };
        let (big, small) = (m1 << 10, m2 << 10);
        let d = (e1 - e2) as u32;
        let aligned = match small.checked_shr(d) {
            Some(v) if d < 64 => v | u64::from(v << d != small),
            _ => 1,
        };
        let sum = if s1 == s2 {
            big + aligned
        } else {
            big - aligned
        };
        if sum == 0 {
            return Self(0);
        }
        let lz = sum.leading_zeros();
        // sum · 2^(e1 − 10) with its top bit moved to bit 63.
        Self::round(s1, e1 - 10 - lz as i32, sum << lz)
    }
}

impl Sub for F64 {
    type Output = Self;
    fn sub(self, other: Self) -> Self {
        self + -other
    }
}

impl Mul for F64 {
    type Output = Self;
    fn mul(self, other: Self) -> Self {
        let (sa, ea, ma) = self.unpack();
        let (sb, eb, mb) = other.unpack();
        let sign = sa != sb;
        if ma == 0 || mb == 0 {
            return Self(u64::from(sign) << 63);
        }
        // The 105- or 106-bit product hi · 2^64 + lo, its top bit moved to bit 63 of `v` with
        // everything below folded into a sticky bit.
        let (hi, lo) = mul_wide(ma, mb);
        let lz = hi.leading_zeros();
        let v = hi.checked_shl(lz).unwrap_or(0) | lo.checked_shr(64 - lz).unwrap_or(0);
        let sticky = u64::from(lo.checked_shl(lz).unwrap_or(0) != 0);
        Self::round(sign, ea + eb + 64 - lz as i32, v | sticky)
    }
}

#[cfg(test)]
mod tests {
    use super::F64;

    /// A small deterministic generator (xorshift64*).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
        }
        /// A normal f64 of magnitude 2^-80..2^40, either sign.
        fn value(&mut self) -> f64 {
            let r = self.next();
            let e = 1023 - 80 + (r >> 52) % 121;
            f64::from_bits((r & (1 << 63)) | e << 52 | (self.next() & ((1 << 52) - 1)))
        }
    }

    /// The hardware's (IEEE 754) sum and product, bit for bit, over 10^6 random operands:
    /// close and far exponents, both signs, cancellations (b near -a) and ties.
    #[test]
    fn sums_and_products_are_the_hardware_ones() {
        let mut r = Rng(0x9E37_79B9_7F4A_7C15);
        for i in 0..1_000_000 {
            let a = r.value();
            let b = match i % 4 {
                0 => r.value(),
                1 => -a * (1.0 + (r.next() % 64) as f64 * f64::EPSILON),
                2 => a * f64::from_bits(0x3FF0_0000_0000_0000 | (r.next() & 0xF)),
                _ => f64::from_bits(a.to_bits() ^ (r.next() & 0xFFFF)),
            };
            let (x, y) = (F64::new(a), F64::new(b));
            assert_eq!((x + y).0, (a + b).to_bits(), "{a:e} + {b:e}");
            assert_eq!((x - y).0, (a - b).to_bits(), "{a:e} - {b:e}");
            assert_eq!((x * y).0, (a * b).to_bits(), "{a:e} * {b:e}");
        }
    }

    #[test]
    fn conversions_are_the_hardware_ones() {
        let mut r = Rng(7);
        for _ in 0..1_000_000 {
            let a = r.value() * 1e-12;
            assert_eq!(
                F64::new(a).to_f32().to_bits(),
                (a as f32).to_bits(),
                "{a:e}"
            );
            let x = f32::from_bits(r.next() as u32 & 0x7F7F_FFFF | (r.next() as u32 & 1 << 31));
            assert_eq!(F64::from_f32(x).0, f64::from(x).to_bits(), "{x:e}");
            let n = (r.next() % (1 << 30)) as i32 - (1 << 29);
            assert_eq!(F64::new(f64::from(n)).to_i32(), n);
        }
        assert_eq!(F64::from_f32(0.0).0, 0);
    }
}
