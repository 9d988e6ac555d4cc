//! `sin` and `cos` in `f32` for the control path: libm 0.2.16's `sinf` and `cosf` (musl, from
//! FreeBSD's msun: `s_sinf.c`, `s_cosf.c`, `k_sinf.c`, `k_cosf.c`, `e_rem_pio2f.c`; Sun
//! Microsystems' permissive licence, libm's MIT), operation for operation, so every result is
//! bit-identical to libm's for `|x| < 2^28 π/2` (about 4.2e8 rad). Beyond that libm reduces the
//! argument with a 2/π table of 1 584 digits (`rem_pio2_large`, 2.5 KB of flash on the MCU);
//! no joint angle comes near it (the shaft-angle limit stops a run long before), so these
//! return NaN there, which the controller answers with its safe state like any non-finite
//! value. The arithmetic is `f64`, as in libm, done by the crate's `soft64` module: IEEE 754
//! sums and products in integer arithmetic (the Cortex-M4F's FPU has no `f64`), the same bits
//! as the hardware's, in a quarter of the flash of the compiler's soft-float routines.

// The coefficients are written as in libm's source (more digits than an f64 holds; each rounds
// to the same f64 as libm's).
#![allow(clippy::excessive_precision)]

use crate::soft64::F64;
use core::f64::consts::FRAC_PI_2;

const S1_PIO2: F64 = F64::new(FRAC_PI_2);
const S2_PIO2: F64 = F64::new(2. * FRAC_PI_2);
const S3_PIO2: F64 = F64::new(3. * FRAC_PI_2);
const S4_PIO2: F64 = F64::new(4. * FRAC_PI_2);

/// `sin(x)` of `|x| <= π/4` (`|sin(x)/x - s(x)| < 2^-37.5`).
fn k_sinf(x: F64) -> f32 {
    let [s1, s2, s3, s4] = [
        -0.166666666416265235595,
        0.0083333293858894631756,
        -0.000198393348360966317347,
        0.0000027183114939898219064,
    ]
    .map(F64::new);
    let (z, s) = (x * x, x * x * x);
    ((x + s * (s1 + z * s2)) + s * (z * z) * (s3 + z * s4)).to_f32()
}

/// `cos(x)` of `|x| <= π/4` (`|cos(x) - c(x)| < 2^-34.1`).
fn k_cosf(x: F64) -> f32 {
    let c = [
        -0.499999997251031003120,
        0.0416666233237390631894,
        -0.00138867637746099294692,
        0.0000243904487962774090654,
    ]
    .map(F64::new);
    let z = x * x;
    let w = z * z;
    (((F64::new(1.0) + z * c[0]) + w * c[1]) + (w * z) * (c[2] + z * c[3])).to_f32()
}

/// `x` less the nearest multiple `n π/2`, and `n`, for `|x| < 2^28 π/2` (25 + 53 bits of π);
/// `None` beyond.
fn rem_pio2f(x: f32) -> Option<(i32, F64)> {
    const TOINT: F64 = F64::new(1.5 / f64::EPSILON);
    // 53 bits of 2/π (libm's 0x3FE45F30_6DC9C883).
    const INV_PIO2: F64 = F64::new(core::f64::consts::FRAC_2_PI);
    const PIO2_1: F64 = F64::new(1.57079631090164184570e+00);
    const PIO2_1T: F64 = F64::new(1.58932547735281966916e-08);
    let x64 = F64::from_f32(x);
    if x.to_bits() & 0x7fff_ffff < 0x4dc9_0fdb {
        let f_n = x64 * INV_PIO2 + TOINT - TOINT;
        return Some((f_n.to_i32(), x64 - f_n * PIO2_1 - f_n * PIO2_1T));
    }
    None
}

/// `sin(x)`, as libm's `sinf` for `|x| < 2^28 π/2`, NaN beyond.
pub fn sinf(x: f32) -> f32 {
    let x64 = F64::from_f32(x);
    let mut ix = x.to_bits();
    let sign = (ix >> 31) != 0;
    ix &= 0x7fff_ffff;
    if ix <= 0x3f49_0fda {
        if ix < 0x3980_0000 {
            return x;
        }
        return k_sinf(x64);
    }
    if ix <= 0x407b_53d1 {
        if ix <= 0x4016_cbe3 {
            return if sign {
                -k_cosf(x64 + S1_PIO2)
            } else {
                k_cosf(x64 - S1_PIO2)
            };
        }
        return k_sinf(if sign {
            -(x64 + S2_PIO2)
        } else {
            -(x64 - S2_PIO2)
        });
    }
    if ix <= 0x40e2_31d5 {
        if ix <= 0x40af_eddf {
            return if sign {
                k_cosf(x64 + S3_PIO2)
            } else {
                -k_cosf(x64 - S3_PIO2)
            };
        }
        return k_sinf(if sign { x64 + S4_PIO2 } else { x64 - S4_PIO2 });
    }
    if ix >= 0x7f80_0000 {
        return f32::NAN;
    }
    match rem_pio2f(x) {
        Some((n, y)) => match n & 3 {
            0 => k_sinf(y),
            1 => k_cosf(y),
            2 => k_sinf(-y),
            _ => -k_cosf(y),
        },
        None => f32::NAN,
    }
}

/// `cos(x)`, as libm's `cosf` for `|x| < 2^28 π/2`, NaN beyond.
pub fn cosf(x: f32) -> f32 {
    let x64 = F64::from_f32(x);
    let mut ix = x.to_bits();
    let sign = (ix >> 31) != 0;
    ix &= 0x7fff_ffff;
    if ix <= 0x3f49_0fda {
        if ix < 0x3980_0000 {
            return 1.;
        }
        return k_cosf(x64);
    }
    if ix <= 0x407b_53d1 {
        if ix > 0x4016_cbe3 {
            return -k_cosf(if sign { x64 + S2_PIO2 } else { x64 - S2_PIO2 });
        } else if sign {
            return k_sinf(x64 + S1_PIO2);
        } else {
            return k_sinf(S1_PIO2 - x64);
        }
    }
    if ix <= 0x40e2_31d5 {
        if ix > 0x40af_eddf {
            return k_cosf(if sign { x64 + S4_PIO2 } else { x64 - S4_PIO2 });
        } else if sign {
            return k_sinf(-x64 - S3_PIO2);
        } else {
            return k_sinf(x64 - S3_PIO2);
        }
    }
    if ix >= 0x7f80_0000 {
        return f32::NAN;
    }
    match rem_pio2f(x) {
        Some((n, y)) => match n & 3 {
            0 => k_cosf(y),
            1 => k_sinf(-y),
            2 => -k_cosf(y),
            _ => k_sinf(y),
        },
        None => f32::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Arguments across every branch: the small-angle shortcut, each octant up to 9π/4, the
    /// reduction, up to the limit, as bit patterns stepped finely through the exponent range,
    /// both signs, plus zeros and the non-finite values.
    fn arguments() -> impl Iterator<Item = f32> {
        let limit = 0x4dc9_0fdbu32;
        (0..limit)
            .step_by(3001)
            .chain([
                0,
                0x3980_0000,
                0x3f49_0fda,
                0x4016_cbe3,
                0x407b_53d1,
                0x40e2_31d5,
                limit - 1,
            ])
            .flat_map(|b| [f32::from_bits(b), -f32::from_bits(b)])
            .chain([f32::INFINITY, f32::NEG_INFINITY, f32::NAN])
    }

    /// The reference is libm itself (the crate the host and MCU shared before).
    #[test]
    fn sin_and_cos_are_libms_bit_for_bit_below_the_reduction_limit() {
        let mut n = 0u32;
        for x in arguments() {
            let (s, c) = (sinf(x), cosf(x));
            let (ls, lc) = (libm::sinf(x), libm::cosf(x));
            assert!(
                s.to_bits() == ls.to_bits() || (s.is_nan() && ls.is_nan()),
                "sin({x:e}) = {s:e}, libm {ls:e}"
            );
            assert!(
                c.to_bits() == lc.to_bits() || (c.is_nan() && lc.is_nan()),
                "cos({x:e}) = {c:e}, libm {lc:e}"
            );
            n += 1;
        }
        assert!(n > 800_000, "{n}");
    }

    #[test]
    fn beyond_the_limit_the_result_is_nan() {
        let x = f32::from_bits(0x4dc9_0fdb);
        assert!(sinf(x).is_nan() && cosf(-x).is_nan() && sinf(f32::MAX).is_nan());
    }
}
