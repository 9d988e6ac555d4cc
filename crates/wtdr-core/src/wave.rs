//! Wave variables: the transform of eqs. (1)-(2), the sampled-data ports with unit-delayed
//! reflection of eqs. (15)-(18), the transmission delay line and its energy, eqs. (6)-(9).
//!
//! Sign convention (eq. 1): `u = (f + b·ẋ)/√(2b)` travels from the device (left port) to the
//! environment (right port), `v = (−f + b·ẋ)/√(2b)` travels back. Waves are in √(N·m/s) = √W:
//! `u²/2 − v²/2` is the power `f·ẋ` entering the port (eq. 7).

use crate::error::{positive, Error, Param};
use crate::{Lane, Real};

/// A validated wave impedance `b` (N·s/m) with the constants every port needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveImpedance<R> {
    b: R,
    s2b: R,
    inv_b: R,
    sqrt_2_over_b: R,
}

impl<R: Real> WaveImpedance<R> {
    /// `b` must be finite and > 0.
    pub fn new(b: R) -> Result<Self, Error> {
        let b = positive(b, Param::WaveImpedance)?;
        let s2b = (R::TWO * b).sqrt();
        Ok(Self {
            b,
            s2b,
            inv_b: R::ONE / b,
            sqrt_2_over_b: R::TWO / s2b,
        })
    }
}

impl<R: Lane> WaveImpedance<R> {
    /// The impedances of `LANES` scalar runs as the lanes of one.
    pub fn from_lanes(lane: impl Fn(usize) -> WaveImpedance<R::Scalar>) -> Self {
        Self {
            b: R::from_fn(|i| lane(i).b),
            s2b: R::from_fn(|i| lane(i).s2b),
            inv_b: R::from_fn(|i| lane(i).inv_b),
            sqrt_2_over_b: R::from_fn(|i| lane(i).sqrt_2_over_b),
        }
    }

    /// `b`, N·s/m.
    #[inline]
    pub fn b(&self) -> R {
        self.b
    }

    /// `√(2b)`.
    #[inline]
    pub fn sqrt_2b(&self) -> R {
        self.s2b
    }

    /// Eq. (1): power variables `(f, ẋ)` to waves `(u, v)`.
    #[inline]
    pub fn to_waves(&self, force: R, velocity: R) -> (R, R) {
        let bx = self.b * velocity;
        ((force + bx) / self.s2b, (bx - force) / self.s2b)
    }

    /// Eq. (2): waves `(u, v)` to power variables `(f, ẋ)`.
    #[inline]
    pub fn to_power(&self, u: R, v: R) -> (R, R) {
        let half_s2b = R::HALF * self.s2b;
        (half_s2b * (u - v), (u + v) / self.s2b)
    }
}

/// Eq. (6): power `f·ẋ` entering a port.
#[inline]
pub fn port_power<R: Lane>(force: R, velocity: R) -> R {
    force * velocity
}

/// Eq. (7): power entering a port in wave form, `(u² − v²)/2`.
#[inline]
pub fn wave_power<R: Lane>(u: R, v: R) -> R {
    R::HALF * (u * u - v * v)
}

/// Eq. (15): impedance-type port (device side) with delayed reflection.
///
/// Input: sampled velocity `ẋ_d(n)`; incoming wave `v_l(n)`. Output: `u_l(n) = √(2b)·ẋ_d(n) − v_l(n−1)`
/// and the force `f_d(n) = b·ẋ_d(n) − √(2b)·v_l(n)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImpedancePort<R> {
    /// `v_l(n−1)`: the reflection held from the previous sample.
    pub v_prev: R,
}

impl<R: Lane> ImpedancePort<R> {
    /// First half of a sample: the outgoing wave `u_l(n)` from the velocity and `v_l(n−1)`.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn wave_out(&self, z: &WaveImpedance<R>, velocity: R) -> R {
        z.s2b * velocity - self.v_prev
    }

    /// Second half of a sample: the force `f_d(n)` from the velocity and `v_l(n)`; stores `v_l(n)`.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn force(&mut self, z: &WaveImpedance<R>, velocity: R, v_in: R) -> R {
        self.v_prev = v_in;
        z.b * velocity - z.s2b * v_in
    }
}

/// Eq. (16): admittance-type port (environment side) with delayed reflection.
///
/// Input: incoming wave `u_r(n)` and environment force `f_e(n)`. Output: the velocity
/// `ẋ_e(n) = (√(2b)·u_r(n) − f_e(n))/b` and `v_r(n) = u_r(n−1) − √(2/b)·f_e(n)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AdmittancePort<R> {
    /// `u_r(n−1)`: the reflection held from the previous sample.
    pub u_prev: R,
}

impl<R: Lane> AdmittancePort<R> {
    /// The velocity commanded to the environment is `a − f_e / b` with `a` returned here:
    /// `a = √(2b)·u_r / b`. The environment solves `f_e` and `ẋ_e` together from it.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn free_velocity(&self, z: &WaveImpedance<R>, u_in: R) -> R {
        z.s2b * u_in * z.inv_b
    }

    /// `1/b`: how much the environment's own force slows it, `∂ẋ_e/∂f_e = −1/b`.
    #[inline]
    pub fn compliance(&self, z: &WaveImpedance<R>) -> R {
        z.inv_b
    }

    /// The outgoing wave `v_r(n)` once `f_e(n)` is known; stores `u_r(n)`.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn wave_out(&mut self, z: &WaveImpedance<R>, u_in: R, env_force: R) -> R {
        let v_r = self.u_prev - z.sqrt_2_over_b * env_force;
        self.u_prev = u_in;
        v_r
    }
}

/// A fixed-capacity delay line `y(n) = x(n − N)`, N runtime, `N ≤ CAP`; no allocation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DelayLine<R, const CAP: usize> {
    buf: [R; CAP],
    len: usize,
    head: usize,
}

impl<R: Lane, const CAP: usize> DelayLine<R, CAP> {
    /// A line of `n` samples, filled with zeros.
    pub fn new(n: usize) -> Result<Self, Error> {
        if n > CAP {
            return Err(Error::DelayTooLong {
                needed: n,
                capacity: CAP,
            });
        }
        Ok(Self {
            buf: [R::ZERO; CAP],
            len: n,
            head: 0,
        })
    }

    /// A line of `min(n, CAP)` samples.
    pub fn new_saturating(n: usize) -> Self {
        Self {
            buf: [R::ZERO; CAP],
            len: n.min(CAP),
            head: 0,
        }
    }

    /// Samples of delay, N.
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when N = 0 (the line passes its input through).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Push `x(n)`, return `x(n − N)`.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn push(&mut self, x: R) -> R {
        if self.len == 0 {
            return x;
        }
        // `head < len <= CAP` always holds: `get` keeps this panic-free even if it did not.
        let out = match self.buf.get_mut(self.head) {
            Some(slot) => core::mem::replace(slot, x),
            None => x,
        };
        self.head += 1;
        if self.head >= self.len {
            self.head = 0;
        }
        out
    }

    /// The samples in flight, in storage order (for sums).
    #[inline]
    pub fn in_flight(&self) -> &[R] {
        &self.buf[..self.len.min(CAP)]
    }

    /// The `i`-th sample in flight, oldest (next out) first; 0 past the end.
    pub fn get(&self, i: usize) -> R {
        if i >= self.len {
            return R::ZERO;
        }
        self.buf
            .get((self.head + i) % self.len)
            .copied()
            .unwrap_or(R::ZERO)
    }

    /// Overwrite the `i`-th sample in flight, oldest first; ignored past the end.
    pub fn set(&mut self, i: usize, x: R) {
        if i < self.len {
            if let Some(slot) = self.buf.get_mut((self.head + i) % self.len) {
                *slot = x;
            }
        }
    }

    /// Zero every sample in flight.
    pub fn clear(&mut self) {
        self.buf = [R::ZERO; CAP];
        self.head = 0;
    }

    /// Zeroes the samples in flight in the lanes where `mask` holds. A line of zeros is the same
    /// line wherever its head is, so those lanes continue as a cleared line would.
    pub fn clear_where(&mut self, mask: R::Mask) {
        let n = self.len.min(CAP);
        for x in &mut self.buf[..n] {
            *x = R::select(mask, R::ZERO, *x);
        }
    }
}

/// Number of whole samples in `delay / period` (both in s, as the parameters hold them), or an
/// error if it is not whole. `f32` arithmetic, the MCU's.
pub fn delay_samples(delay: f32, period: f32) -> Result<usize, Error> {
    if !delay.is_finite() {
        return Err(Error::NonFinite(Param::Delay));
    }
    if delay < 0.0 {
        return Err(Error::Negative(Param::Delay));
    }
    let n = libm::roundf(delay / period);
    // Tolerates the rounding of the f32 inputs (2^-24 relative on each of `delay` and `period`)
    // and of `n * period` (2^-24 of `delay`): about 1.8e-7 of `delay` in all, not a fraction of
    // a sample. Without the term in `delay`, 10 s at an f32 1 ms period (10 000 samples) reads
    // as "not whole".
    if libm::fabsf(n * period - delay) > 1e-4 * period + 2.5e-7 * delay {
        return Err(Error::DelayNotWholeSamples);
    }
    if n > (usize::MAX / 2) as f32 {
        return Err(Error::OutOfRange(Param::Delay));
    }
    Ok(n as usize)
}

/// The bilateral transmission line of fig. 2: `u_r(n) = u_l(n−N)`, `v_l(n) = v_r(n−N)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransmissionLine<R, const CAP: usize> {
    forward: DelayLine<R, CAP>,
    backward: DelayLine<R, CAP>,
}

impl<R: Lane, const CAP: usize> TransmissionLine<R, CAP> {
    /// A line of `n` samples each way.
    pub fn new(n: usize) -> Result<Self, Error> {
        Ok(Self {
            forward: DelayLine::new(n)?,
            backward: DelayLine::new(n)?,
        })
    }

    /// A line of `min(n, CAP)` samples each way.
    pub fn new_saturating(n: usize) -> Self {
        Self {
            forward: DelayLine::new_saturating(n),
            backward: DelayLine::new_saturating(n),
        }
    }

    /// Samples of delay each way.
    #[inline]
    pub fn len(&self) -> usize {
        self.forward.len()
    }

    /// True when there is no delay.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.forward.is_empty()
    }

    /// `u_r(n) = u_l(n − N)`.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn forward(&mut self, u_l: R) -> R {
        self.forward.push(u_l)
    }

    /// `v_l(n) = v_r(n − N)`.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    pub fn backward(&mut self, v_r: R) -> R {
        self.backward.push(v_r)
    }

    /// Eq. (9), sampled: the energy in flight, `T/2 · Σ (u_l² + v_r²)` over the last N samples.
    /// It equals the sum of `T·P_in(n)` of eq. (8) since the start; zero when N = 0.
    pub fn stored_energy(&self, period: R) -> R {
        let mut s = R::ZERO;
        for &x in self.forward.in_flight() {
            s = s + x * x;
        }
        for &x in self.backward.in_flight() {
            s = s + x * x;
        }
        R::HALF * period * s
    }

    /// Zero the waves in flight.
    pub fn clear(&mut self) {
        self.forward.clear();
        self.backward.clear();
    }

    /// [`TransmissionLine::clear`] in the lanes where `mask` holds.
    pub fn clear_where(&mut self, mask: R::Mask) {
        self.forward.clear_where(mask);
        self.backward.clear_where(mask);
    }

    /// The forward (`u`) and backward (`v`) lines.
    pub fn lines(&self) -> (&DelayLine<R, CAP>, &DelayLine<R, CAP>) {
        (&self.forward, &self.backward)
    }

    /// The forward (`u`) and backward (`v`) lines, mutable.
    pub fn lines_mut(&mut self) -> (&mut DelayLine<R, CAP>, &mut DelayLine<R, CAP>) {
        (&mut self.forward, &mut self.backward)
    }
}
