//! Eq. (13) applied to the implemented controller: its `(A, B, C, D)` probed from
//! [`Renderer::render`](crate::controller::Renderer::render) in `f64`, then the
//! sampled-data passivity test and the band of `b` that passes it.

use crate::controller::{Linearised, Method, Params, Renderer};
use crate::passivity::{band_by, eq13_max, probe, Band, StateSpace};
use crate::Error;

/// Largest state dimension the analysis probes (6 + 2·N for WTDR with N samples of delay).
pub const PROBE_CAPACITY: usize = 48;

/// Frequency grid of the eq. (13) tests (interior points of `(0, π)`, refined after).
pub const GRID: usize = 1500;

/// `(A, B, C, D)` of the implemented renderer for `p`, with the wall bilateral (the linear
/// system the paper analyses); input: sampled position (m), output: force (N).
///
/// The wall is moved to the origin first: with its surface at `x_w ≠ 0` the bilateral wall is
/// affine in the position (`f = k(x − x_w) + …`), and the probe needs it linear. Passivity does
/// not depend on where the surface is.
pub fn state_space(p: &Params) -> Result<StateSpace<PROBE_CAPACITY>, Error> {
    Renderer::<f64>::new(p)?;
    let at_origin = Params {
        wall_position: 0.0,
        ..*p
    };
    let r = Renderer::<f64>::new(&at_origin)?.bilateral();
    probe(&mut Linearised::new(r))
}

/// Eq. (13)'s largest right-hand side over frequency for the implemented renderer (N·s/m):
/// the device damping `b_d` it needs to be passive. Negative: passive with no damping.
pub fn required_damping(p: &Params) -> Result<f64, Error> {
    let ss = state_space(p)?;
    Ok(eq13_max(|th| ss.response(th), p.period as f64, GRID))
}

/// The band of wave impedance `b` over `b/(kT) ∈ [0.05, 30]` for which the implemented WTDR
/// with `p`'s estimator, integrator and delay passes eq. (13) with no device damping.
/// `Ok(None)` when no `b` passes.
pub fn implemented_band(p: &Params) -> Result<Option<Band>, Error> {
    let mut p = *p;
    p.method = Method::Wtdr;
    // Validate everything but b once, so that the scan below only meets valid b.
    required_damping(&p)?;
    let kt = p.stiffness as f64 * p.period as f64;
    Ok(band_by(
        |b| {
            let mut q = p;
            q.wave_impedance = b as f32;
            required_damping(&q).map(|m| m < 0.0).unwrap_or(false)
        },
        kt,
        0.05,
        30.0,
    ))
}
