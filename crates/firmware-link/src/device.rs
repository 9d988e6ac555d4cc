//! Device-side request handler, shared by the firmware and the host tests: decode a request,
//! validate, step the controller, encode the reply; watchdog and safe state.
//!
//! Safe state = zero outputs. It is entered, latched and reported (unsolicited
//! [`Response::Fault`] or an [`ErrorCode::SafeState`] reply) when
//! - no valid frame arrives for the watchdog period while the controller is running,
//! - a sample or a controller output is not finite,
//! - a parameter set is refused (the old parameters are kept and an error names the reason).
//!
//! It is left by `Reset` or by an accepted `SetParams`; both restart the controller state.

use crate::frame::{self, Counters, Decoder, Frame, SeqTracker, MAX_FRAME};
use crate::wire::{
    DeviceInfo, DeviceStatus, ErrorCode, Fault, Request, Response, WireCommand, WireParams,
    WireSample, WireTelemetry, WireTwoLinkTelemetry, AXES, PROTOCOL_VERSION,
};

/// Default watchdog period, ms.
pub const DEFAULT_WATCHDOG_MS: u16 = 100;

/// A per-sample controller as the device runs it: built from wire parameters (validated),
/// stepped with wire samples. Implemented for every `wtdr-core` controller configuration.
pub trait Controller: Sized {
    /// The controller's mutable state.
    type State;
    /// Validates `p` and builds the configuration.
    fn configure(p: &WireParams) -> Result<Self, ErrorCode>;
    /// The active parameters.
    fn params(&self) -> WireParams;
    /// A fresh state.
    fn new_state(&self) -> Self::State;
    /// One control step; infallible.
    fn step(&self, state: &mut Self::State, sample: &WireSample) -> WireCommand;
    /// Telemetry of the state.
    fn telemetry(state: &Self::State) -> WireTelemetry;
    /// The two-link detail of the state, `None` when the controller drives another device.
    fn two_link_telemetry(&self, state: &Self::State) -> Option<WireTwoLinkTelemetry>;
}

/// The device: controller, link state, watchdog and fault latch.
pub struct Device<C: Controller> {
    ctrl: C,
    state: C::State,
    decoder: Decoder<MAX_FRAME>,
    seq: SeqTracker,
    counters: Counters,
    info: DeviceInfo,
    fault: Option<Fault>,
    running: bool,
    last_rx_ms: u32,
    last_seq: u32,
    output: [f32; AXES],
}

impl<C: Controller> Device<C> {
    /// A device running `ctrl`; `info.watchdog_ms` is the initial watchdog period.
    pub fn new(ctrl: C, info: DeviceInfo) -> Self {
        let state = ctrl.new_state();
        Self {
            ctrl,
            state,
            decoder: Decoder::new(),
            seq: SeqTracker::new(),
            counters: Counters::default(),
            info,
            fault: None,
            running: false,
            last_rx_ms: 0,
            last_seq: 0,
            output: [0.0; AXES],
        }
    }

    /// Feeds one received byte at time `now_ms`. When it completes a valid request, the reply is
    /// encoded into `out` and returned for sending. Corrupt frames are counted, not answered.
    pub fn on_byte<'a>(&mut self, byte: u8, now_ms: u32, out: &'a mut [u8]) -> Option<&'a [u8]> {
        let result = self.decoder.push::<Frame<Request>>(byte)?;
        self.counters.received = self.decoder.received();
        self.counters.corrupt = self.decoder.corrupt();
        let request = result.ok()?;
        let reply = self.handle(request, now_ms);
        self.send(&reply, out)
    }

    /// Checks the watchdog at time `now_ms`; returns an unsolicited fault report when it trips.
    pub fn poll<'a>(&mut self, now_ms: u32, out: &'a mut [u8]) -> Option<&'a [u8]> {
        let period = u32::from(self.info.watchdog_ms);
        if self.running
            && self.fault.is_none()
            && period > 0
            && now_ms.wrapping_sub(self.last_rx_ms) > period
        {
            self.enter_safe_state(Fault::Watchdog);
            let report = Frame {
                seq: self.last_seq,
                body: Response::Fault(Fault::Watchdog),
            };
            return self.send(&report, out);
        }
        None
    }

    /// Answers one decoded request (the whole protocol logic, independent of bytes).
    pub fn handle(&mut self, request: Frame<Request>, now_ms: u32) -> Frame<Response> {
        if let Request::Hello { .. } = request.body {
            // A handshake opens a new session: its sequence numbers start afresh.
            self.seq.reset();
        }
        self.seq.check(request.seq, &mut self.counters);
        self.last_rx_ms = now_ms;
        self.last_seq = request.seq;
        let body = match request.body {
            Request::Hello { protocol } if protocol == PROTOCOL_VERSION => {
                Response::Hello(self.info)
            }
            Request::Hello { .. } => Response::Error(ErrorCode::VersionMismatch {
                device: PROTOCOL_VERSION,
            }),
            Request::SetParams(p) => match C::configure(&p) {
                Ok(ctrl) => {
                    self.state = ctrl.new_state();
                    self.ctrl = ctrl;
                    self.clear_fault();
                    Response::Ack
                }
                Err(e) => {
                    self.enter_safe_state(Fault::RefusedParams);
                    Response::Error(e)
                }
            },
            Request::GetParams => Response::Params(self.ctrl.params()),
            Request::Sample(s) => self.sample(&s),
            Request::GetTelemetry => Response::Status(DeviceStatus {
                telemetry: C::telemetry(&self.state),
                fault: self.fault,
                counters: self.counters,
                two_link: self.ctrl.two_link_telemetry(&self.state),
            }),
            Request::SetWatchdog { period_ms } => {
                self.info.watchdog_ms = period_ms;
                Response::Ack
            }
            Request::Reset => {
                self.state = self.ctrl.new_state();
                self.clear_fault();
                Response::Ack
            }
        };
        Frame {
            seq: request.seq,
            body,
        }
    }

    fn sample(&mut self, s: &WireSample) -> Response {
        if let Some(f) = self.fault {
            return Response::Error(ErrorCode::SafeState(f));
        }
        if !s.hand.iter().all(|h| h.is_finite()) {
            self.enter_safe_state(Fault::NonFinite);
            return Response::Error(ErrorCode::SafeState(Fault::NonFinite));
        }
        let cmd = self.ctrl.step(&mut self.state, s);
        if !cmd.output.iter().all(|o| o.is_finite()) {
            self.enter_safe_state(Fault::NonFinite);
            return Response::Error(ErrorCode::SafeState(Fault::NonFinite));
        }
        self.running = true;
        self.output = cmd.output;
        Response::Command(cmd)
    }

    fn enter_safe_state(&mut self, why: Fault) {
        self.fault = Some(why);
        self.running = false;
        self.output = [0.0; AXES];
    }

    fn clear_fault(&mut self) {
        self.fault = None;
        self.running = false;
        self.output = [0.0; AXES];
    }

    fn send<'a>(&mut self, reply: &Frame<Response>, out: &'a mut [u8]) -> Option<&'a [u8]> {
        let bytes = frame::encode(reply, out).ok()?;
        self.counters.sent = self.counters.sent.wrapping_add(1);
        Some(bytes)
    }

    /// The outputs the actuators must hold now (zero in the safe state and before the first step).
    pub fn output(&self) -> [f32; AXES] {
        self.output
    }

    /// Why the device is in its safe state, if it is.
    pub fn fault(&self) -> Option<Fault> {
        self.fault
    }

    /// Link counters of the device side.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The active controller.
    pub fn controller(&self) -> &C {
        &self.ctrl
    }
}

/// Board name as the fixed-size field of [`DeviceInfo`] (truncated to 16 bytes).
pub const fn board_name(name: &str) -> [u8; 16] {
    let mut out = [0u8; 16];
    let b = name.as_bytes();
    let mut i = 0;
    while i < b.len() && i < 16 {
        out[i] = b[i];
        i += 1;
    }
    out
}
