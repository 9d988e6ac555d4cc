//! The per-sample controller that the simulator and the firmware both call: a validated
//! [`Config`] that dispatches on the [`Device`], and a small [`State`].
//!
//! One API for every method and device: the method and the [`Params`] in, encoder counts (`i32`)
//! and a hand channel per [`Sample`], an actuator [`Command`] and [`Status`] flags out. Integer
//! counts in and `f32` maths make host and MCU results bit-identical.
//!
//! Reset rules: a sample whose position is beyond the position limit, or whose hand channel is not
//! finite, gives zero output and [`Status::FAULT`], and resets the estimator and wave state so the
//! next good sample starts clean. A change of `b` resets the wave state (waves scale with `√b`).
//!
//! The types of the controller's API are re-exported here from the modules that define them
//! ([`crate::sample`], [`crate::params`], [`crate::renderer`]).

use crate::error::{check_in_order, Bound, Error, Param};
use crate::renderer::{Renderer, RendererState};
use crate::sum::CompensatedSum;
use crate::tdpa::TdpaState;
use crate::two_link::{TwoLinkConfig, TwoLinkState, TwoLinkTelemetry};
use crate::{Lane, Mask};

pub use crate::params::{Device, OneDofParams, Params};
pub use crate::renderer::{Method, MAX_DELAY_SAMPLES};
pub use crate::sample::{Command, Sample, Status, Telemetry, AXES};

/// A validated controller configuration (`f32`, the MCU path).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    params: Params,
    renderer: Renderer<f32>,
    device: DeviceConfig,
}

/// The validated device part of a [`Config`].
#[derive(Clone, Copy, Debug, PartialEq)]
enum DeviceConfig {
    OneDof {
        metres_per_count: f32,
        position_limit: f32,
    },
    TwoLink(TwoLinkConfig),
}

/// Controller state: small, `Copy`, no allocation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    render: RendererState<f32>,
    impedance: f32,
    /// The telemetry holds the last good sample's position and force (energy account).
    have_last: bool,
    /// The 1-DOF energy account, `Σ f(n)(x(n+1) − x(n))` (J), compensated in `f32` (the
    /// two-link device keeps its own in its state).
    energy: CompensatedSum,
    telemetry: Telemetry,
    two_link: TwoLinkState,
}

impl Config {
    /// Validates every parameter for `method`; the error names the first one at fault.
    pub fn new(method: Method, p: &Params) -> Result<Self, Error> {
        check_in_order(
            &[p.force_limit, p.delay],
            &[
                (Param::ForceLimit, Bound::Positive),
                (Param::Delay, Bound::Finite),
            ],
        )?;
        let shared = p.renderer_params();
        let renderer = Renderer::new(method, &shared)?;
        let device = match &p.device {
            Device::OneDof(d) => {
                check_in_order(
                    &[
                        d.counts_per_metre,
                        d.position_limit,
                        d.position_limit * d.counts_per_metre,
                    ],
                    &[
                        (Param::CountsPerMetre, Bound::Positive),
                        (Param::PositionLimit, Bound::Positive),
                        (Param::PositionLimit, Bound::ExactCounts),
                    ],
                )?;
                let cpm = d.counts_per_metre;
                DeviceConfig::OneDof {
                    metres_per_count: 1.0 / cpm,
                    position_limit: d.position_limit,
                }
            }
            Device::TwoLink(tl) => DeviceConfig::TwoLink(TwoLinkConfig::new(&shared, tl)?),
        };
        Ok(Self {
            params: *p,
            renderer,
            device,
        })
    }

    /// The rendering method.
    pub fn method(&self) -> Method {
        self.renderer.method()
    }

    /// The parameters this configuration was built from.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The `f32` renderer.
    pub fn renderer(&self) -> &Renderer<f32> {
        &self.renderer
    }

    /// The 1-DOF axis: metres per encoder count and the position limit (m); `None` for the
    /// two-link device.
    pub fn one_dof_axis(&self) -> Option<(f32, f32)> {
        match self.device {
            DeviceConfig::OneDof {
                metres_per_count,
                position_limit,
            } => Some((metres_per_count, position_limit)),
            DeviceConfig::TwoLink(_) => None,
        }
    }

    /// A clean state.
    pub fn new_state(&self) -> State {
        State {
            render: self.renderer.new_state(),
            impedance: self.params.wave_impedance,
            have_last: false,
            energy: CompensatedSum::default(),
            telemetry: Telemetry::default(),
            two_link: TwoLinkState::default(),
        }
    }

    /// One sample. Never fails, never panics, never allocates.
    #[inline]
    pub fn step(&self, st: &mut State, sample: &Sample) -> Command {
        if st.impedance != self.params.wave_impedance {
            st.render.reset_waves();
            st.impedance = self.params.wave_impedance;
        }
        let (metres_per_count, position_limit) = match &self.device {
            DeviceConfig::OneDof {
                metres_per_count,
                position_limit,
            } => (*metres_per_count, *position_limit),
            DeviceConfig::TwoLink(tl) => {
                let (tel, tls) = (&mut st.telemetry, &mut st.two_link);
                return tl.step(
                    &self.renderer,
                    &mut st.render,
                    tls,
                    tel,
                    sample.counts,
                    sample.hand,
                );
            }
        };
        let x = sample.counts[0] as f32 * metres_per_count;
        let hand_ok = sample.hand.iter().all(|h| h.is_finite());
        let in_range = libm::fabsf(x) <= position_limit;
        if !hand_ok || !in_range {
            st.render.reset();
            st.have_last = false;
            st.telemetry = Telemetry::fault(st.telemetry.energy);
            return Command::FAULT;
        }
        if st.have_last {
            let last = &st.telemetry;
            st.energy.add(last.force * (x - last.position));
        }
        let r = self.renderer.render(&mut st.render, x);
        let limit = self.params.force_limit;
        let mut status = Status::default();
        let mut force = r.force;
        if !force.is_finite() {
            st.render.reset();
            force = 0.0;
            status = status.with(Status::FAULT);
        } else if libm::fabsf(force) > limit {
            force = if force > 0.0 { limit } else { -limit };
            status = status.with(Status::SATURATED);
        }
        if r.env_force > 0.0 {
            status = status.with(Status::CONTACT);
        }
        st.have_last = true;
        st.telemetry = Telemetry {
            position: x,
            velocity: r.velocity,
            force,
            forward_wave: r.forward_wave,
            backward_wave: r.backward_wave,
            env_position: r.env_position,
            env_force: r.env_force,
            energy: st.energy.value(),
            status,
        };
        Command {
            output: [force, 0.0],
            status,
        }
    }
}

/// The 1-DOF axis's reading of an encoder count `counts` (a whole number): the position
/// `counts · metres_per_count` (m), and whether it lies within `±position_limit` (a sample
/// beyond it is a fault). [`Config::step`] writes the scalar's branches out (the MCU's code,
/// as it was before the lanes); a batched run's lanes step through this form, and
/// device-sim's `tests/lanes.rs` holds the two bit for bit.
#[cfg_attr(not(target_os = "none"), inline(always))]
#[cfg_attr(target_os = "none", inline)]
pub fn axis_position<R: Lane>(counts: R, metres_per_count: R, position_limit: R) -> (R, R::Mask) {
    let x = counts * metres_per_count;
    (x, x.abs().less_eq(position_limit))
}

/// The output stage of a rendered force `force` (N): a non-finite force is refused (0 N out and
/// `fault`), a force beyond `±limit` is clipped to the limit (`saturated`). The lanes' form of
/// [`Config::step`]'s output stage (see [`axis_position`]).
#[cfg_attr(not(target_os = "none"), inline(always))]
#[cfg_attr(target_os = "none", inline)]
pub fn output_stage<R: Lane>(force: R, limit: R) -> Output<R> {
    let fault = !force.finite();
    let saturated = (!fault).and_also(|| force.abs().greater(limit));
    let mut out = force;
    fault.any_then(|fault| out = R::select(fault, R::ZERO, out));
    saturated.any_then(|saturated| {
        let clipped = R::choose(force.greater(R::ZERO), || limit, || -limit);
        out = R::select(saturated, clipped, out);
    });
    Output {
        force: out,
        fault,
        saturated,
    }
}

/// What [`output_stage`] commands.
#[derive(Clone, Copy, Debug)]
pub struct Output<R: Lane> {
    /// The force to hold, N.
    pub force: R,
    /// The rendered force was not finite.
    pub fault: R::Mask,
    /// The rendered force was clipped to the limit.
    pub saturated: R::Mask,
}

impl State {
    /// What the last sample saw and computed.
    pub fn telemetry(&self) -> Telemetry {
        self.telemetry
    }

    /// What the last two-link sample computed (all zero for the 1-DOF device).
    pub fn two_link(&self) -> &TwoLinkTelemetry {
        self.two_link.detail()
    }

    /// The passivity observer's state (all zero unless the method is [`Method::Tdpa`]).
    pub fn tdpa(&self) -> TdpaState<f32> {
        self.render.tdpa()
    }

    /// Zero the wave variables only (what a change of `b` does).
    pub fn reset_waves(&mut self) {
        self.render.reset_waves();
    }

    /// Forget everything but the energy account: the next sample starts clean.
    pub fn reset(&mut self) {
        self.two_link.reset();
        self.render.reset();
        self.have_last = false;
    }
}
