//! Eq. (13) applied to the implemented renderer: its `(A, B, C, D)` probed from
//! [`Renderer::render`] in `f64` through [`Linearised`], then the sampled-data passivity test
//! and the band of `b` that passes it.

use crate::passivity::{
    band_by, band_closed_form, eq13_max, probe, Band, LinearSampled, StateSpace,
};
use crate::renderer::{Method, Renderer, RendererParams, RendererState};
use crate::velocity::Estimator;
use crate::wall::Integrator;
use crate::Error;

/// Largest state dimension the analysis probes (6 + 2·N for WTDR with N samples of delay).
pub const PROBE_CAPACITY: usize = 48;

/// Frequency grid of the eq. (13) tests (interior points of `(0, π)`, refined after).
pub const GRID: usize = 1500;

/// State dimension of the delay-free WTDR renderer (estimator 2, ports 2, environment 2).
pub const UNDELAYED_DIM: usize = 6;

/// The renderer as a linear system (position in, force out), for [`crate::passivity::probe`].
/// Use a [`Renderer::bilateral`] renderer: the unilateral wall is not linear.
pub struct Linearised<R: crate::Lane> {
    /// The renderer.
    pub renderer: Renderer<R>,
    /// Its state.
    pub state: RendererState<R>,
}

impl Linearised<f64> {
    /// A linear view of `renderer` from a primed state.
    pub fn new(renderer: Renderer<f64>) -> Self {
        let mut state = renderer.new_state();
        state.estimator.primed = true;
        Self { renderer, state }
    }
}

impl LinearSampled for Linearised<f64> {
    fn dim(&self) -> usize {
        match self.renderer.method() {
            Method::Conventional | Method::Tdpa | Method::TdpaVelocity => 2,
            Method::Wtdr => 6 + 2 * self.renderer.delay_samples(),
        }
    }

    fn read_state(&self, out: &mut [f64]) {
        let s = &self.state;
        let head = [
            s.estimator.position,
            s.estimator.velocity,
            s.device_port.v_prev,
            s.env_port.u_prev,
            s.env.position,
            s.env.velocity,
        ];
        let n = self.renderer.delay_samples();
        let (fw, bw) = s.line.lines();
        for (i, o) in out.iter_mut().enumerate().take(self.dim()) {
            *o = match i {
                0..=5 => head[i],
                _ if i < 6 + n => fw.get(i - 6),
                _ => bw.get(i - 6 - n),
            };
        }
    }

    fn write_state(&mut self, src: &[f64]) {
        let n = self.renderer.delay_samples();
        let dim = self.dim();
        let g = |i: usize| src.get(i).copied().unwrap_or(0.0);
        let s = &mut self.state;
        s.estimator.position = g(0);
        s.estimator.velocity = g(1);
        s.estimator.primed = true;
        if dim > 2 {
            s.device_port.v_prev = g(2);
            s.env_port.u_prev = g(3);
            s.env.position = g(4);
            s.env.velocity = g(5);
            let (fw, bw) = s.line.lines_mut();
            for i in 0..n {
                fw.set(i, g(6 + i));
                bw.set(i, g(6 + n + i));
            }
        }
    }

    fn step_linear(&mut self, input: f64) -> f64 {
        self.renderer.render(&mut self.state, input).force
    }
}

/// `(A, B, C, D)` of the implemented renderer for `method` and `p`, with the wall bilateral (the
/// linear system the paper analyses); input: sampled position (m), output: force (N).
///
/// The wall is moved to the origin first: with its surface at `x_w ≠ 0` the bilateral wall is
/// affine in the position (`f = k(x − x_w) + …`), and the probe needs it linear. Passivity does
/// not depend on where the surface is.
pub fn state_space(
    method: Method,
    p: &RendererParams,
) -> Result<StateSpace<PROBE_CAPACITY>, Error> {
    state_space_within(method, p)
}

/// [`state_space`] into buffers of dimension `M` (the 6 of the undelayed WTDR renderer keep the
/// probe small enough for a device's stack).
pub fn state_space_within<const M: usize>(
    method: Method,
    p: &RendererParams,
) -> Result<StateSpace<M>, Error> {
    Renderer::<f64>::new(method, p)?;
    let at_origin = RendererParams {
        wall_position: 0.0,
        ..*p
    };
    let r = Renderer::<f64>::new(method, &at_origin)?.bilateral();
    probe(&mut Linearised::new(r))
}

/// Eq. (13)'s largest right-hand side over frequency for the implemented renderer (N·s/m):
/// the device damping `b_d` it needs to be passive. Negative: passive with no damping.
pub fn required_damping(method: Method, p: &RendererParams) -> Result<f64, Error> {
    let ss = state_space(method, p)?;
    Ok(eq13_max(|th| ss.response(th), p.period as f64, GRID))
}

/// [`required_damping`] of WTDR with `p`'s b, k, T, estimator and integrator and no transmission
/// delay: the band of eq. (29)'s setting (no delay) for the configured estimator and
/// integrator, in `UNDELAYED_DIM` states (the delayed system has 6 + 2N). Negative: `b` lies
/// inside that band. The delay of `p` is left out, not checked.
pub fn required_damping_undelayed(p: &RendererParams) -> Result<f64, Error> {
    let q = RendererParams { delay: 0.0, ..*p };
    let ss = state_space_within::<UNDELAYED_DIM>(Method::Wtdr, &q)?;
    Ok(eq13_max(|th| ss.response(th), q.period as f64, GRID))
}

/// The band of wave impedance `b` over `b/(kT) ∈ [0.05, 30]` for which the implemented WTDR
/// with `p`'s estimator, integrator and delay passes eq. (13) with no device damping.
/// `Ok(None)` when no `b` passes.
pub fn implemented_band(p: &RendererParams) -> Result<Option<Band>, Error> {
    // Validate everything but b once, so that the scan below only meets valid b.
    required_damping(Method::Wtdr, p)?;
    let kt = p.stiffness as f64 * p.period as f64;
    Ok(band_by(
        |b| {
            let q = RendererParams {
                wave_impedance: b as f32,
                ..*p
            };
            required_damping(Method::Wtdr, &q)
                .map(|m| m < 0.0)
                .unwrap_or(false)
        },
        kt,
        0.05,
        30.0,
    ))
}

/// Which computation gave a WTDR band ([`wtdr_band`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BandSource {
    /// Eqs. (27)-(29) in closed form ([`band_closed_form`]): the spring of eq. (23) alone.
    ClosedForm,
    /// Eq. (13) on the implemented WTDR ([`implemented_band`]): its estimator, integrator,
    /// wall damping and delay.
    Eq13,
}

/// True when eq. (29)'s closed form is the band of the implemented WTDR with `p`: no wall
/// damping (eq. 26 is derived for the spring of eq. 23 alone), no delay, the Tustin estimate and
/// the trapezoidal environment (the pair for which eq. (13) on the implementation reproduces
/// eq. 29).
pub fn closed_form_applies(p: &RendererParams) -> bool {
    p.wall_damping == 0.0
        && p.delay == 0.0
        && p.estimator == Estimator::Tustin
        && p.integrator == Integrator::Trapezoidal
}

/// The passive band of `b` for the wall of `p` (its `b` is validated, not used): eq. (29)'s closed form
/// where it applies ([`closed_form_applies`]) and `eq13` is false, otherwise eq. (13) on the
/// implemented WTDR ([`implemented_band`]), which holds for any wall damping `B`. Both are in the
/// controller's `f32` parameters. `Ok((_, None))`: no `b` passes.
pub fn wtdr_band(p: &RendererParams, eq13: bool) -> Result<(BandSource, Option<Band>), Error> {
    if eq13 || !closed_form_applies(p) {
        return Ok((BandSource::Eq13, implemented_band(p)?));
    }
    // Everything the closed form does not read is validated as the renderer would.
    Renderer::<f64>::new(Method::Wtdr, p)?;
    let band = band_closed_form(p.stiffness as f64, p.period as f64)?;
    Ok((BandSource::ClosedForm, Some(band)))
}

/// The impedance the implemented renderer presents at angular frequencies `omegas` (rad/s,
/// each in `(0, π/T)`), into `out` (N·s/m): `|Z(ω)| = |H(e^{jωT})| / ω`, with `H` the discrete
/// transfer function from sampled position to force of [`state_space`] (a position `x` is a
/// velocity `ẋ/(jω)`). The axis of Weir, Colgate and Peshkin's passive-impedance envelope.
/// Only `min(omegas.len(), out.len())` values are written.
pub fn impedance_magnitudes(
    method: Method,
    p: &RendererParams,
    omegas: &[f64],
    out: &mut [f64],
) -> Result<(), Error> {
    let ss = state_space(method, p)?;
    let t = p.period as f64;
    for (o, &w) in out.iter_mut().zip(omegas) {
        *o = libm::sqrt(ss.response(w * t).norm_sqr()) / w;
    }
    Ok(())
}
