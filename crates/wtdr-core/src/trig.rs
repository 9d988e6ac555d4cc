//! `sin` and `cos` in `f32` for the control path (the two-link kinematics), in `f32` arithmetic
//! only, so the Cortex-M4F's single-precision FPU evaluates them without a software `f64` call,
//! and host and MCU results are bit-identical (the same `f32` operations in the same order).
//!
//! The method is Cephes' `sinf.c`/`cosf.c` (S. L. Moshier, Cephes Math Library 2.2): the
//! argument is reduced to `|r| ≤ π/4` around the nearest even multiple `j` of `π/4` by
//! Cody-Waite subtraction of `π/4` in three parts (`DP1 + DP2 + DP3`, whose products with `j`
//! are exact for `|x| ≤ 8192`), then a degree-7 odd polynomial gives `sin r` and a degree-8 even
//! polynomial `cos r`. Cephes documents a peak relative error of 3.0e-7 over `±8192`. Beyond
//! `|x| = 8192` rad (far beyond any joint angle: the shaft-angle limit stops a run long before)
//! and for non-finite `x` these return NaN, which the controller answers with its safe state
//! like any non-finite value.

// The coefficients are written as in Cephes' source.
#![allow(clippy::excessive_precision)]

/// Largest `|x|` reduced (rad): the three-part `π/4` subtraction is exact up to here.
pub const MAX_ARGUMENT: f32 = 8192.0;

/// `4/π`.
const FOPI: f32 = 1.27323954473516;
/// `π/4 = DP1 + DP2 + DP3`, each with few enough bits that `j · DPi` is exact.
const DP1: f32 = 0.78515625;
const DP2: f32 = 2.4187564849853515625e-4;
const DP3: f32 = 3.77489497744594108e-8;

/// `|x| = j π/4 + r` with `j` even (`0, 2, 4, 6` modulo 8) and `|r| ≤ π/4`, for
/// `|x| ≤` [`MAX_ARGUMENT`]; `None` beyond and for NaN.
#[inline]
fn reduce(x: f32) -> Option<(u32, f32)> {
    let a = libm::fabsf(x);
    if !(a <= MAX_ARGUMENT) {
        return None;
    }
    // Saturating and exact: `a · 4/π < 2^14`.
    let mut j = (a * FOPI) as u32;
    j += j & 1;
    let y = j as f32;
    Some((j & 7, ((a - y * DP1) - y * DP2) - y * DP3))
}

/// `sin r` for `|r| ≤ π/4`.
#[inline]
fn sin_kernel(r: f32) -> f32 {
    let z = r * r;
    ((-1.9515295891e-4 * z + 8.3321608736e-3) * z - 1.6666654611e-1) * z * r + r
}

/// `cos r` for `|r| ≤ π/4`.
#[inline]
fn cos_kernel(r: f32) -> f32 {
    let z = r * r;
    ((2.443315711809948e-5 * z - 1.388731625493765e-3) * z + 4.166664568298827e-2) * z * z - 0.5 * z
        + 1.0
}

/// `sin(x)` for `|x| ≤` [`MAX_ARGUMENT`], NaN beyond.
pub fn sinf(x: f32) -> f32 {
    let Some((j, r)) = reduce(x) else {
        return f32::NAN;
    };
    let s = match j {
        0 => sin_kernel(r),
        2 => cos_kernel(r),
        4 => -sin_kernel(r),
        _ => -cos_kernel(r),
    };
    if x.is_sign_negative() {
        -s
    } else {
        s
    }
}

/// `cos(x)` for `|x| ≤` [`MAX_ARGUMENT`], NaN beyond.
pub fn cosf(x: f32) -> f32 {
    let Some((j, r)) = reduce(x) else {
        return f32::NAN;
    };
    match j {
        0 => cos_kernel(r),
        2 => -sin_kernel(r),
        4 => -cos_kernel(r),
        _ => sin_kernel(r),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Arguments across every branch: each octant up to the limit, as bit patterns stepped
    /// finely through the exponent range, both signs, the octant edges, plus zeros.
    fn arguments() -> impl Iterator<Item = f32> {
        let limit = MAX_ARGUMENT.to_bits();
        let edges = (1..=(MAX_ARGUMENT * FOPI) as u32)
            .step_by(97)
            .flat_map(|j| {
                let e = j as f64 * core::f64::consts::FRAC_PI_4;
                [
                    f32::from_bits((e as f32).to_bits() - 1),
                    e as f32,
                    f32::from_bits((e as f32).to_bits() + 1),
                ]
            });
        (0..=limit)
            .step_by(1201)
            .map(f32::from_bits)
            .chain(edges)
            .chain([0.0, MAX_ARGUMENT])
            .flat_map(|x| [x, -x])
    }

    /// Reference: libm's `f64` `sin`/`cos` of the same (exact) argument. Bound: Cephes' peak
    /// relative error 3.0e-7 of `cosf` over ±8192 (and 1.2e-7 of `sinf`'s over ±4096), as an
    /// absolute error on values `≤ 1` (where sin or cos is near zero the reduction leaves an
    /// absolute, not a relative, error).
    #[test]
    fn sin_and_cos_are_within_cephes_error_of_the_f64_functions() {
        let (mut n, mut worst) = (0u32, 0f64);
        for x in arguments() {
            let (s, c) = (sinf(x) as f64, cosf(x) as f64);
            let (ls, lc) = (libm::sin(x as f64), libm::cos(x as f64));
            let e = (s - ls).abs().max((c - lc).abs());
            assert!(
                e <= 3.0e-7,
                "x = {x:e}: sin {s:e} vs {ls:e}, cos {c:e} vs {lc:e}"
            );
            worst = worst.max(e);
            n += 1;
        }
        assert!(n > 1_500_000, "{n}");
        assert!(worst > 0.0);
    }

    #[test]
    fn small_arguments_have_small_relative_error() {
        // Below π/4 no reduction happens: the kernels alone, relative error within Cephes'
        // 3.0e-7 (sin x ~ x, so the bound is relative to x down to the smallest normal).
        let mut x = f32::MIN_POSITIVE;
        while x < 0.78 {
            let s = sinf(x) as f64;
            let r = libm::sin(x as f64);
            assert!(((s - r) / r).abs() <= 3.0e-7, "sin({x:e}) = {s:e} vs {r:e}");
            x *= 1.001;
        }
        assert_eq!(sinf(-0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!(cosf(0.0), 1.0);
    }

    #[test]
    fn beyond_the_limit_and_non_finite_the_result_is_nan() {
        let x = f32::from_bits(MAX_ARGUMENT.to_bits() + 1);
        assert!(sinf(x).is_nan() && cosf(-x).is_nan() && sinf(f32::MAX).is_nan());
        for x in [f32::INFINITY, f32::NEG_INFINITY, f32::NAN] {
            assert!(sinf(x).is_nan() && cosf(x).is_nan());
        }
    }
}
