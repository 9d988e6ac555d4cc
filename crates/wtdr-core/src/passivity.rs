//! Passivity analysis of sampled-data haptic interfaces.
//!
//! - Eq. (13) (Colgate & Schenkel): the interface with device damping `b_d` is passive iff
//!   `b_d > T/2 · Re{(1 − e^{−jωT}) H(e^{jωT})} / (1 − cos ωT)` for `0 < ω < π/T`, with `H` the
//!   discrete transfer function from sampled position to force. Here `1 − cos ωT` is written
//!   `2 sin²(ωT/2)` and the 0/0 points `ω = 0` and `ω = π/T` are left out.
//! - Eq. (14): for the conventional wall `H = k` the right-hand side is `kT/2`, so with no
//!   damping the wall is never passive; Colgate's bound is `b_d > kT/2 + |B|`.
//! - Eq. (26): `Q(b, ω)` for WTDR, its maximum over `ω` (eqs. 27-28, with the case split
//!   corrected) and the passive band of eq. (29).
//!
//! The eq. (13) test applies to any system: a transfer function given by its coefficients
//! ([`TransferFunction`]) or a state-space model ([`StateSpace`]) probed from the implemented
//! step through [`LinearSampled`]. All analysis is `f64`.

// Matrix code indexes rows and columns by number, as the formulas do.
#![allow(clippy::needless_range_loop)]

use crate::error::{positive, Error, Param};
use crate::Real;
use core::f64::consts::PI;
use core::ops::{Add, Div, Mul, Sub};

/// A complex number, for frequency responses.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct C64 {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl C64 {
    /// `re + j·im`.
    pub const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    /// `e^{jθ}`.
    pub fn cis(theta: f64) -> Self {
        Self::new(libm::cos(theta), libm::sin(theta))
    }
    /// Scaled by a real.
    pub fn scale(self, s: f64) -> Self {
        Self::new(self.re * s, self.im * s)
    }
    /// `|z|²`.
    pub fn norm_sqr(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
}

impl Add for C64 {
    type Output = C64;
    fn add(self, o: C64) -> C64 {
        C64::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for C64 {
    type Output = C64;
    fn sub(self, o: C64) -> C64 {
        C64::new(self.re - o.re, self.im - o.im)
    }
}

impl Mul for C64 {
    type Output = C64;
    fn mul(self, o: C64) -> C64 {
        C64::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

impl Div for C64 {
    type Output = C64;
    fn div(self, o: C64) -> C64 {
        let d = o.re * o.re + o.im * o.im;
        C64::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
}

/// Eq. (13)'s right-hand side at `θ = ωT ∈ (0, π)` for a frequency response `h = H(e^{jθ})`
/// (N/m): the device damping (N·s/m) that makes the interface passive at that frequency.
pub fn eq13_rhs(h: C64, theta: f64, period: f64) -> f64 {
    let one_minus_z1 = C64::new(1.0 - libm::cos(theta), libm::sin(theta));
    let s = libm::sin(0.5 * theta);
    0.5 * period * (one_minus_z1 * h).re / (2.0 * s * s)
}

/// Largest eq. (13) right-hand side over `θ ∈ (0, π)`: a grid of `n` interior points, then a
/// golden-section refinement around the best one. The interface is passive with device damping
/// `b_d` iff `b_d` exceeds this (with `b_d = 0`: iff it is negative).
pub fn eq13_max(response: impl Fn(f64) -> C64, period: f64, n: usize) -> f64 {
    let n = n.max(8);
    let f = |th: f64| eq13_rhs(response(th), th, period);
    let step = PI / n as f64;
    // Both ends are 0/0 points; the sup there is approached from the grid and from points a
    // tenth and a hundredth of a step inside, where f64 still resolves the cancellation.
    let mut best = f64::NEG_INFINITY;
    for th in [0.1 * step, 0.01 * step, PI - 0.1 * step, PI - 0.01 * step] {
        best = best.max(f(th));
    }
    let mut best_i = 0usize;
    let mut grid_best = f64::NEG_INFINITY;
    for i in 0..n {
        let y = f((i as f64 + 0.5) * step);
        if y.is_nan() {
            return f64::NAN;
        }
        if y > grid_best {
            grid_best = y;
            best_i = i;
        }
    }
    // Golden section inside the grid's outer points only.
    let c = (best_i as f64 + 0.5) * step;
    let refined = golden_max(
        &f,
        (c - step).max(0.5 * step),
        (c + step).min(PI - 0.5 * step),
    );
    best.max(grid_best).max(refined)
}

/// Golden-section search for the maximum of `f` on `[lo, hi]` (one peak assumed there).
fn golden_max(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let g = 0.5 * (libm::sqrt(5.0) - 1.0);
    for _ in 0..80 {
        let x1 = hi - g * (hi - lo);
        let x2 = lo + g * (hi - lo);
        if f(x1) >= f(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    f(0.5 * (lo + hi))
}

/// A discrete transfer function `H(z) = Σ nᵢ z⁻ⁱ / Σ dᵢ z⁻ⁱ`.
#[derive(Clone, Copy, Debug)]
pub struct TransferFunction<'a> {
    /// Numerator coefficients of `z⁰, z⁻¹, …`.
    pub num: &'a [f64],
    /// Denominator coefficients of `z⁰, z⁻¹, …`.
    pub den: &'a [f64],
}

impl TransferFunction<'_> {
    /// `H(e^{jθ})`.
    pub fn response(&self, theta: f64) -> C64 {
        let eval = |c: &[f64]| {
            let mut acc = C64::default();
            for (i, &ci) in c.iter().enumerate() {
                acc = acc + C64::cis(-(i as f64) * theta).scale(ci);
            }
            acc
        };
        eval(self.num) / eval(self.den)
    }
}

/// Colgate's bound for a conventional wall, eq. (14) generalised: `b_d > kT/2 + |B|` (N·s/m).
pub fn colgate_min_damping(stiffness: f64, period: f64, wall_damping: f64) -> f64 {
    0.5 * stiffness * period + libm::fabs(wall_damping)
}

/// The largest stiffness Colgate's bound admits (N/m): `k < 2(b_d − |B|)/T` from
/// `b_d > kT/2 + |B|`; `None` when no `k > 0` passes (`b_d ≤ |B|`).
pub fn colgate_max_stiffness(device_damping: f64, period: f64, wall_damping: f64) -> Option<f64> {
    let k = 2.0 * (device_damping - libm::fabs(wall_damping)) / period;
    (k > 0.0).then_some(k)
}

/// Eq. (26): `Q(b, ω)`; WTDR with the wall of eq. (23) is passive at `ω` iff `Q < 0`.
pub fn q(b: f64, stiffness: f64, period: f64, omega: f64) -> f64 {
    q_of_cos(b, stiffness * period, libm::cos(omega * period))
}

/// `Q` as a function of `c = cos ωT` and `a = kT`: with `cos 2ωT = 2c² − 1` eq. (26) is
/// `(a − 2b)(a + (a − 2b)c) / (a² + (4b² − a²)c²) − 1`.
fn q_of_cos(b: f64, a: f64, c: f64) -> f64 {
    let num = 2.0 * (a - 2.0 * b) * (a + (a - 2.0 * b) * c);
    let den = 4.0 * b * b + a * a + (4.0 * b * b - a * a) * (2.0 * c * c - 1.0);
    num / den - 1.0
}

/// Maximum of `Q(b, ω)` over `0 ≤ ω ≤ π/T` on a grid of `n` points plus refinement.
pub fn q_max_numeric(b: f64, stiffness: f64, period: f64, n: usize) -> f64 {
    let a = stiffness * period;
    let n = n.max(8);
    let f = |th: f64| q_of_cos(b, a, libm::cos(th));
    let (mut best_i, mut best) = (0usize, f64::NEG_INFINITY);
    for i in 0..=n {
        let y = f(PI * i as f64 / n as f64);
        if y > best {
            best = y;
            best_i = i;
        }
    }
    let step = PI / n as f64;
    let c = best_i as f64 * step;
    best.max(golden_max(&f, (c - step).max(0.0), (c + step).min(PI)))
}

/// The critical points of eq. (27) and where they lie.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalPoints<R = f64> {
    /// Eq. (27a), `Q` at `ω = 0`: `kT(kT − 3b)/(2b²)`.
    pub at_zero: R,
    /// Eq. (27d), `Q` at `ω = π/T`: `(kT − 4b)/(2b)`.
    pub at_nyquist: R,
    /// Eq. (27b) and `cos ωT` where `∂Q/∂ω = 0` gives it.
    pub b_point: (R, R),
    /// Eq. (27c) and `cos ωT` where `∂Q/∂ω = 0` gives it.
    pub c_point: (R, R),
}

/// Eq. (27): the four critical values of `Q`. Setting `∂Q/∂c = 0` with `c = cos ωT` gives
/// `c = kT/(2b − kT) · (1 ∓ 2√(b/(2b + kT)))`; eq. (27b) is `Q` at the plus sign, (27c) at the minus sign.
/// A point is admissible only where `|c| ≤ 1`. Generic over the scalar: the device checks its
/// parameters with it in `f32`.
pub fn critical_points<R: Real>(b: R, stiffness: R, period: R) -> CriticalPoints<R> {
    let c = |x: f64| R::from_f64(x);
    let a = stiffness * period;
    let r = (b * (R::TWO * b + a)).sqrt();
    let num_common = c(4.0) * b * b - c(8.0) * b * a - a * a;
    let den_common = R::TWO * a * (R::TWO * b + a);
    let q27b = (num_common - c(4.0) * a * r) / (den_common + c(4.0) * a * r);
    let q27c = (num_common + c(4.0) * a * r) / (den_common - c(4.0) * a * r);
    let s = R::TWO * (b / (R::TWO * b + a)).sqrt();
    let k0 = a / (R::TWO * b - a);
    CriticalPoints {
        at_zero: a * (a - c(3.0) * b) / (R::TWO * b * b),
        at_nyquist: (a - c(4.0) * b) / (R::TWO * b),
        b_point: (q27b, k0 * (R::ONE + s)),
        c_point: (q27c, k0 * (R::ONE - s)),
    }
}

/// Eqs. (27)-(28): maximum of `Q(b, ω)` in closed form, from the boundary values and the
/// interior critical points that are admissible (`|cos ωT| ≤ 1`). The printed case split of
/// eq. (28) is not used: for `0.5 < b/(kT) < (1+√5)/2` the maximum is still eq. (27a).
/// Generic over the scalar (the device's band check runs it in `f32`); NaN if a critical value
/// that is admissible, or eq. (27a) or (27d), is NaN (only on overflow).
pub fn q_max_closed_form<R: Real>(b: R, stiffness: R, period: R) -> R {
    let a = stiffness * period;
    if (R::TWO * b - a).abs() <= R::from_f64(1e-12) * a {
        // Eq. (26) with 2b = kT: the numerator vanishes, Q ≡ −1.
        return -R::ONE;
    }
    let cp = critical_points(b, stiffness, period);
    // NaN propagates (`f64::max` would drop it): the device refuses a NaN maximum.
    let max = |m: R, v: R| {
        if v > m || v.partial_cmp(&v).is_none() {
            v
        } else {
            m
        }
    };
    let mut m = max(cp.at_zero, cp.at_nyquist);
    for (value, c) in [cp.b_point, cp.c_point] {
        if c.is_finite() && c.abs() <= R::ONE {
            m = max(m, value);
        }
    }
    m
}

/// A range of wave impedance, N·s/m; `hi = None` when it reaches the end of the search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Smallest passive `b`.
    pub lo: f64,
    /// Largest passive `b`, if found below the search limit.
    pub hi: Option<f64>,
}

impl Band {
    /// The band as ratios `b/(kT)` for a wall of `stiffness` (N/m) sampled at `period` (s): the
    /// dimensionless form in which eq. (29) and the stability maps state it.
    pub fn ratio(&self, stiffness: f64, period: f64) -> Band {
        let kt = stiffness * period;
        Band {
            lo: self.lo / kt,
            hi: self.hi.map(|h| h / kt),
        }
    }
}

/// Eq. (29): the band of `b` for which the closed-form `max_ω Q < 0`, found by bisection
/// on the closed form to relative precision 1e-12. For every `k, T > 0` it is
/// `0.3333·kT < b < 3.5796·kT` (the paper prints `0.333 < b/(kT) < 3.579`).
pub fn band_closed_form(stiffness: f64, period: f64) -> Result<Band, Error> {
    let k = positive(stiffness, Param::Stiffness)?;
    let t = positive(period, Param::Period)?;
    let a = k * t;
    band_by(|b| q_max_closed_form(b, k, t) < 0.0, a, 0.05, 30.0)
        .ok_or(Error::OutOfRange(Param::WaveImpedance))
}

/// The first contiguous range of `b` in `[lo_ratio·kT, hi_ratio·kT]` where `passive(b)` holds,
/// scanned on a log grid and refined by bisection; `kt = kT`. `None` if no grid point passes.
pub fn band_by(
    passive: impl Fn(f64) -> bool,
    kt: f64,
    lo_ratio: f64,
    hi_ratio: f64,
) -> Option<Band> {
    const N: usize = 240;
    let at = |i: usize| kt * lo_ratio * libm::pow(hi_ratio / lo_ratio, i as f64 / N as f64);
    let first = (0..=N).find(|&i| passive(at(i)))?;
    let lo = if first == 0 {
        at(0)
    } else {
        bisect(&passive, at(first - 1), at(first))
    };
    let last = (first..=N)
        .take_while(|&i| passive(at(i)))
        .last()
        .unwrap_or(first);
    let hi = if last == N {
        None
    } else {
        Some(bisect(&passive, at(last + 1), at(last)))
    };
    Some(Band { lo, hi })
}

/// Boundary between `fail` (not passive) and `pass` (passive), to relative precision 1e-12.
fn bisect(passive: &impl Fn(f64) -> bool, mut fail: f64, mut pass: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (fail + pass);
        if libm::fabs(pass - fail) <= 1e-12 * libm::fabs(pass) {
            break;
        }
        if passive(mid) {
            pass = mid;
        } else {
            fail = mid;
        }
    }
    pass
}

/// A sampled linear system probed from its implementation: `x(n+1) = A x(n) + B u(n)`,
/// `y(n) = C x(n) + D u(n)` at sample `n`, single input and output, of state dimension
/// [`StateSpace::n`] `≤ M`.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace<const M: usize> {
    /// State dimension.
    pub n: usize,
    /// `A`, row-major; only the leading `n × n` block is used.
    pub a: [[f64; M]; M],
    /// `B`.
    pub b: [f64; M],
    /// `C`.
    pub c: [f64; M],
    /// `D`.
    pub d: f64,
}

/// A system whose step is linear in its state and input, so that probing it with basis vectors
/// yields its `(A, B, C, D)`. Implemented by the renderer ([`crate::analysis::Linearised`]) and by the
/// closed loops of the simulator.
pub trait LinearSampled {
    /// State dimension.
    fn dim(&self) -> usize;
    /// Write the state into `out[..dim]`.
    fn read_state(&self, out: &mut [f64]);
    /// Set the state from `s[..dim]`.
    fn write_state(&mut self, s: &[f64]);
    /// One sample: input in, output out, state advanced.
    fn step_linear(&mut self, input: f64) -> f64;
}

/// Probes `(A, B, C, D)` of a linear system by stepping it from basis states and a unit input.
pub fn probe<const M: usize>(sys: &mut impl LinearSampled) -> Result<StateSpace<M>, Error> {
    let n = sys.dim();
    if n > M {
        return Err(Error::DimensionTooLarge {
            needed: n,
            capacity: M,
        });
    }
    let mut ss = StateSpace {
        n,
        a: [[0.0; M]; M],
        b: [0.0; M],
        c: [0.0; M],
        d: 0.0,
    };
    let mut s = [0.0; M];
    let mut next = [0.0; M];
    sys.write_state(&s[..n]);
    ss.d = sys.step_linear(1.0);
    sys.read_state(&mut next[..n]);
    ss.b[..n].copy_from_slice(&next[..n]);
    for j in 0..n {
        s[..n].fill(0.0);
        s[j] = 1.0;
        sys.write_state(&s[..n]);
        ss.c[j] = sys.step_linear(0.0);
        sys.read_state(&mut next[..n]);
        for i in 0..n {
            ss.a[i][j] = next[i];
        }
    }
    Ok(ss)
}

impl<const M: usize> StateSpace<M> {
    /// `H(e^{jθ}) = C (e^{jθ} I − A)⁻¹ B + D`, by Gaussian elimination with partial pivoting.
    pub fn response(&self, theta: f64) -> C64 {
        // `n <= M` by construction (`probe`); the bound lets the compiler drop every index check.
        let n = self.n.min(M);
        let z = C64::cis(theta);
        let mut m = [[C64::default(); M]; M];
        let mut rhs = [C64::default(); M];
        for i in 0..n {
            for j in 0..n {
                m[i][j] = C64::new(-self.a[i][j], 0.0);
            }
            m[i][i] = m[i][i] + z;
            rhs[i] = C64::new(self.b[i], 0.0);
        }
        for col in 0..n {
            let mut piv = col;
            for r in col + 1..n {
                if m[r][col].norm_sqr() > m[piv][col].norm_sqr() {
                    piv = r;
                }
            }
            m.swap(col, piv);
            rhs.swap(col, piv);
            let p = m[col][col];
            for r in col + 1..n {
                let f = m[r][col] / p;
                if f.norm_sqr() == 0.0 {
                    continue;
                }
                for c in col..n {
                    m[r][c] = m[r][c] - f * m[col][c];
                }
                rhs[r] = rhs[r] - f * rhs[col];
            }
        }
        let mut w = [C64::default(); M];
        for i in (0..n).rev() {
            let mut acc = rhs[i];
            for j in i + 1..n {
                acc = acc - m[i][j] * w[j];
            }
            w[i] = acc / m[i][i];
        }
        let mut y = C64::new(self.d, 0.0);
        for i in 0..n {
            y = y + w[i].scale(self.c[i]);
        }
        y
    }

    /// Spectral radius of `A` by Gelfand's formula `ρ = lim ‖Aⁿ‖^{1/n}`, with `n = 2⁴⁰` reached
    /// by normalised repeated squaring (robust to complex pairs and repeated eigenvalues).
    ///
    /// Always inlined (as is all of its code), so that a caller that compiles it for wider
    /// instructions, at a runtime dispatch, gets its squarings compiled for them too.
    #[inline(always)]
    pub fn spectral_radius(&self) -> f64 {
        spectral_radius(&self.a, self.n)
    }
}

/// Spectral radius of the leading `n × n` block of `a` (see [`StateSpace::spectral_radius`]).
///
/// The squarings run on the block padded with zeros to a fixed size, so that their loops have
/// constant bounds. The zeros add nothing (`q + 0·p = q` in the products, `s + 0 = s` in the
/// norm), so every padding gives the same bits.
#[inline(always)]
pub fn spectral_radius<const M: usize>(a: &[[f64; M]; M], n: usize) -> f64 {
    match n {
        0 => 0.0,
        1..=4 => gelfand::<4>(&leading_block(a, n)),
        5..=8 => gelfand::<8>(&leading_block(a, n)),
        9..=12 => gelfand::<12>(&leading_block(a, n)),
        13..=16 => gelfand::<16>(&leading_block(a, n)),
        17..=24 => gelfand::<24>(&leading_block(a, n)),
        _ => gelfand::<M>(&leading_block(a, n)),
    }
}

/// The leading `n × n` block of `a` in an `N × N` matrix of zeros.
#[inline(always)]
fn leading_block<const M: usize, const N: usize>(a: &[[f64; M]; M], n: usize) -> [[f64; N]; N] {
    let n = n.min(M).min(N);
    let mut p = [[0.0; N]; N];
    for (row, src) in p.iter_mut().zip(a).take(n) {
        row[..n].copy_from_slice(&src[..n]);
    }
    p
}

/// Gelfand's formula on all of `a` (see [`spectral_radius`]): `ρ = lim ‖A^m‖^(1/m)`, at
/// `m = 2^40` by 40 squarings.
///
/// Each power is kept as `2^E · P` with the Frobenius norm of `P` in [1/√2, √2): after each
/// squaring, `P` is multiplied by the power of two that brings `‖P‖²` into [1/2, 2). A power of
/// two scales exactly (IEEE 754 multiplication by `2^k` rounds only in the subnormal range), so
/// the only roundings are those of the products, and no entry can overflow or lose its
/// precision to a shrinking norm. Then `‖A^m‖ = 2^E · ‖P‖`, and `ρ ≈ 2^(E/m) · ‖P‖^(1/m)`.
#[inline(always)]
fn gelfand<const N: usize>(a: &[[f64; N]; N]) -> f64 {
    const SQUARINGS: i32 = 40;
    // The loop below squares twice a turn.
    const _: () = assert!(SQUARINGS % 2 == 0);
    /// `‖m‖²`, summed by columns and then across them: `N` chains of additions side by side
    /// (one SIMD register holds two), instead of one chain through all `N²` entries.
    #[inline(always)]
    fn norm2<const N: usize>(m: &[[f64; N]; N]) -> f64 {
        let mut columns = [0.0; N];
        for row in m {
            for (c, x) in columns.iter_mut().zip(row) {
                *c += x * x;
            }
        }
        columns.iter().fold(0.0, |s, c| s + c)
    }
    /// `m · 2^-k` with `‖m‖² = s`, `s = f · 2^e`, `f` in [1/2, 1) and `k = ⌊e/2⌋`; returns `k`.
    #[inline(always)]
    fn rescale<const N: usize>(m: &mut [[f64; N]; N], s: f64) -> f64 {
        let k = libm::frexp(s).1.div_euclid(2);
        // |k| <= 537 for any positive finite s, so 2^-k is a normal number.
        let f = libm::scalbn(1.0, -k);
        for row in m.iter_mut() {
            for x in row.iter_mut() {
                *x *= f;
            }
        }
        f64::from(k)
    }
    /// `to = from²`, rescaled; `e` becomes `2e + k`. `None` when the square is zero.
    #[inline(always)]
    fn square<const N: usize>(from: &[[f64; N]; N], to: &mut [[f64; N]; N], e: f64) -> Option<f64> {
        // Every entry is finite (|x| < 2 after rescaling), so a zero `pim` adds ±0 to a sum
        // that starts at +0 and is never −0: no entry changes, and no test is needed to skip it.
        for (qi, pi) in to.iter_mut().zip(from) {
            let mut row = [0.0; N];
            for (&pim, pm) in pi.iter().zip(from) {
                for (qij, &pmj) in row.iter_mut().zip(pm) {
                    *qij += pim * pmj;
                }
            }
            *qi = row;
        }
        let s = norm2(to);
        if s == 0.0 {
            return None;
        }
        Some(2.0 * e + rescale(to, s))
    }
    let mut p = *a;
    let s = norm2(&p);
    if s == 0.0 || !s.is_finite() {
        return if s == 0.0 { 0.0 } else { f64::NAN };
    }
    // ‖A^(2^i)‖ = 2^e · ‖p‖, e a whole number below 2^50.
    let mut e = rescale(&mut p, s);
    // Two squarings a turn, from `p` into `q` and back, so that no power is copied.
    let mut q = [[0.0; N]; N];
    for _ in 0..SQUARINGS / 2 {
        let Some(e1) = square(&p, &mut q, e) else {
            return 0.0;
        };
        let Some(e2) = square(&q, &mut p, e1) else {
            return 0.0;
        };
        e = e2;
    }
    // ρ ≈ (2^e · √s)^(1/2^40), s = ‖p‖²; e / 2^40 is exact.
    let s = norm2(&p);
    let m = libm::scalbn(1.0, SQUARINGS);
    libm::exp((e / m) * core::f64::consts::LN_2 + libm::log(s) / (2.0 * m))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Zeros padding a matrix add nothing to Gelfand's squarings: the radius of a block is the
    /// same, bit for bit, at every padded size. The block is block-diagonal, so its eigenvalues
    /// are those of its blocks: 0.9·e^{±0.3j} (a scaled rotation), 0.5, −0.7 and 0 (a −0.0 entry
    /// among them), and ρ = 0.9.
    #[test]
    fn padding_changes_no_bit_of_the_radius() {
        let (c, s) = (0.9 * libm::cos(0.3), 0.9 * libm::sin(0.3));
        let a = [
            [c, -s, 0.0, 0.0, 0.0],
            [s, c, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.5, 0.0, 0.0],
            [0.0, 0.0, 0.0, -0.7, 0.0],
            [0.0, 0.0, 0.0, 0.0, -0.0],
        ];
        let r5 = gelfand::<5>(&a);
        assert!((r5 - 0.9).abs() < 1e-9, "{r5}");
        for r in [
            gelfand::<8>(&leading_block(&a, 5)),
            gelfand::<12>(&leading_block(&a, 5)),
            gelfand::<24>(&leading_block(&a, 5)),
            spectral_radius(&a, 5),
        ] {
            assert_eq!(r.to_bits(), r5.to_bits());
        }
    }
}
