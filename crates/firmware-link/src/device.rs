//! Device-side request handler, shared by the firmware and the host tests: decode a request,
//! validate, step the controller, encode the reply; watchdog, safe state and the bounded pass
//! of a main loop.
//!
//! Safe state = zero outputs (no force, brakes released). It is entered, latched and reported
//! (unsolicited [`Response::Fault`], then [`ErrorCode::SafeState`] replies to samples) when
//! - the watchdog runs out: no fresh sample request for longer than the period, once armed by
//!   the first accepted parameter set or the first sample. Only sample requests feed it; a
//!   host that sends telemetry requests alone, or repeats an old sample, is a host that is not
//!   controlling the device;
//! - a sample or a controller output is not finite;
//! - a parameter set is refused (the old parameters are kept and an error names the reason).
//!
//! It is left by `Reset` or by an accepted `SetParams`; both restart the controller state and
//! the watchdog period.
//!
//! The watchdog period lies in [`WATCHDOG_MIN_MS`]`..=`[`WATCHDOG_MAX_MS`]. Only a build with
//! the feature `bench-no-watchdog` has none (for bench work with a debugger; it reports a
//! period of 0 in `Hello`): the wire cannot disable it.

use crate::frame::{self, Counters, Decoder, Frame, SeqCheck, SeqTracker, MAX_FRAME};
use crate::wire::{
    DeviceInfo, DeviceStatus, ErrorCode, Fault, Request, Response, TestFault, WireCommand,
    WireParams, WireSample, WireTelemetry, WireTwoLinkTelemetry, AXES, PROTOCOL_VERSION,
    WATCHDOG_MAX_MS, WATCHDOG_MIN_MS,
};

/// Default watchdog period, ms.
pub const DEFAULT_WATCHDOG_MS: u16 = 100;

/// Whether this build has the software watchdog (every build but `bench-no-watchdog`).
pub const WATCHDOG_ENABLED: bool = !cfg!(feature = "bench-no-watchdog");

/// Most received bytes one [`Device::pass`] handles. With at most one reply per pass as well,
/// a pass does bounded work, so the watchdog check and the actuator update after it run at the
/// loop's rate however fast bytes arrive: 64 bytes hold three sample frames of 20 B.
pub const RX_BYTES_PER_PASS: usize = 64;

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

/// The byte link a main loop serves: a non-blocking read and a blocking write.
pub trait Port {
    /// One received byte, if any (never blocks).
    fn read(&mut self) -> Option<u8>;
    /// Sends all bytes.
    fn write_all(&mut self, bytes: &[u8]);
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
    fault_ms: u32,
    report_pending: bool,
    armed: bool,
    fed_ms: u32,
    last_seq: u32,
    last_cmd: WireCommand,
    output: [f32; AXES],
    uart_overruns: u32,
    test_fault: Option<TestFault>,
}

impl<C: Controller> Device<C> {
    /// A device running `ctrl`; `info.watchdog_ms` is the initial watchdog period, brought into
    /// `WATCHDOG_MIN_MS..=WATCHDOG_MAX_MS` (0 in a `bench-no-watchdog` build).
    pub fn new(ctrl: C, mut info: DeviceInfo) -> Self {
        info.watchdog_ms = if WATCHDOG_ENABLED {
            info.watchdog_ms.clamp(WATCHDOG_MIN_MS, WATCHDOG_MAX_MS)
        } else {
            0
        };
        let state = ctrl.new_state();
        Self {
            ctrl,
            state,
            decoder: Decoder::new(),
            seq: SeqTracker::new(),
            counters: Counters::default(),
            info,
            fault: None,
            fault_ms: 0,
            report_pending: false,
            armed: false,
            fed_ms: 0,
            last_seq: 0,
            last_cmd: WireCommand::default(),
            output: [0.0; AXES],
            uart_overruns: 0,
            test_fault: None,
        }
    }

    /// One pass of a main loop at time `now_ms`: reads at most [`RX_BYTES_PER_PASS`] bytes and
    /// sends at most one reply, then checks the watchdog (sending its report if it trips). The
    /// caller applies [`Device::output`] after every pass.
    pub fn pass(&mut self, port: &mut impl Port, now_ms: u32, out: &mut [u8; MAX_FRAME]) {
        for _ in 0..RX_BYTES_PER_PASS {
            let Some(byte) = port.read() else { break };
            if let Some(reply) = self.on_byte(byte, now_ms, out) {
                port.write_all(reply);
                break;
            }
        }
        if let Some(report) = self.poll(now_ms, out) {
            port.write_all(report);
        }
    }

    /// Feeds one received byte at time `now_ms`. When it ends a frame, the reply is encoded into
    /// `out` and returned for sending: the answer to a valid request, or
    /// `Error(Malformed(why))` for bytes that are not one (with the sequence number the device
    /// expected next, since the frame's own cannot be trusted).
    pub fn on_byte<'a>(&mut self, byte: u8, now_ms: u32, out: &'a mut [u8]) -> Option<&'a [u8]> {
        let result = self.decoder.push::<Frame<Request>>(byte)?;
        self.counters.received = self.decoder.received();
        self.counters.corrupt = self.decoder.corrupt();
        let reply = match result {
            Ok(request) => self.handle(request, now_ms),
            Err(e) => Frame {
                seq: self.seq.expected(),
                body: Response::Error(ErrorCode::Malformed(e)),
            },
        };
        self.send(&reply, out)
    }

    /// Checks the watchdog at time `now_ms`; returns the unsolicited fault report when it has
    /// tripped since the last call.
    pub fn poll<'a>(&mut self, now_ms: u32, out: &'a mut [u8]) -> Option<&'a [u8]> {
        self.check_watchdog(now_ms);
        if !core::mem::replace(&mut self.report_pending, false) {
            return None;
        }
        let report = Frame {
            seq: self.last_seq,
            body: Response::Fault(Fault::Watchdog),
        };
        self.send(&report, out)
    }

    fn check_watchdog(&mut self, now_ms: u32) {
        let period = u32::from(self.info.watchdog_ms);
        if WATCHDOG_ENABLED
            && self.armed
            && self.fault.is_none()
            && now_ms.wrapping_sub(self.fed_ms) > period
        {
            self.enter_safe_state(Fault::Watchdog, now_ms);
            self.report_pending = true;
        }
    }

    /// Answers one decoded request (the whole protocol logic, independent of bytes).
    #[inline(never)]
    pub fn handle(&mut self, request: Frame<Request>, now_ms: u32) -> Frame<Response> {
        // A request that arrives after the period ran out finds the device already safe.
        self.check_watchdog(now_ms);
        if let Request::Hello { .. } = request.body {
            // A handshake opens a new session: its sequence numbers start afresh.
            self.seq.reset();
        }
        let fresh = self.seq.check(request.seq, &mut self.counters) != SeqCheck::Stale;
        if fresh {
            self.last_seq = request.seq;
        }
        let body = match request.body {
            Request::Hello { protocol } if protocol == PROTOCOL_VERSION => {
                Response::Hello(self.info)
            }
            Request::Hello { .. } => Response::Error(ErrorCode::VersionMismatch {
                device: PROTOCOL_VERSION,
            }),
            Request::SetParams(p) => match C::configure(&p) {
                Ok(ctrl) => {
                    self.ctrl = ctrl;
                    self.restart(now_ms);
                    Response::Ack
                }
                Err(e) => {
                    self.enter_safe_state(Fault::RefusedParams, now_ms);
                    Response::Error(e)
                }
            },
            Request::GetParams => Response::Params(self.ctrl.params()),
            Request::Sample(s) => self.sample(&s, fresh, now_ms),
            Request::GetTelemetry => Response::Status(DeviceStatus {
                telemetry: C::telemetry(&self.state),
                fault: self.fault,
                counters: self.counters,
                two_link: self.ctrl.two_link_telemetry(&self.state),
                output: self.output,
                uart_overruns: self.uart_overruns,
                now_ms,
                fed_ms: self.fed_ms,
                fault_ms: self.fault_ms,
            }),
            Request::SetWatchdog { period_ms } => {
                if !WATCHDOG_ENABLED {
                    Response::Error(ErrorCode::Unsupported)
                } else if (WATCHDOG_MIN_MS..=WATCHDOG_MAX_MS).contains(&period_ms) {
                    self.info.watchdog_ms = period_ms;
                    Response::Ack
                } else {
                    Response::Error(ErrorCode::WatchdogPeriod {
                        min_ms: WATCHDOG_MIN_MS,
                        max_ms: WATCHDOG_MAX_MS,
                    })
                }
            }
            Request::Reset => {
                self.restart(now_ms);
                Response::Ack
            }
            Request::TestFault(f) if cfg!(feature = "test-faults") => {
                self.test_fault = Some(f);
                Response::Ack
            }
            Request::TestFault(_) => Response::Error(ErrorCode::Unsupported),
        };
        Frame {
            seq: request.seq,
            body,
        }
    }

    #[inline(never)]
    fn sample(&mut self, s: &WireSample, fresh: bool, now_ms: u32) -> Response {
        if let Some(f) = self.fault {
            return Response::Error(ErrorCode::SafeState(f));
        }
        if !fresh {
            // A duplicate or late request: the controller must not step twice on one sample,
            // nor step back in time. The answer is the command the outputs hold (zero before
            // the first step), and the watchdog is not fed.
            return Response::Command(self.last_cmd);
        }
        if !s.hand.iter().all(|h| h.is_finite()) {
            self.enter_safe_state(Fault::NonFinite, now_ms);
            return Response::Error(ErrorCode::SafeState(Fault::NonFinite));
        }
        self.armed = true;
        self.fed_ms = now_ms;
        let cmd = self.ctrl.step(&mut self.state, s);
        if !cmd.output.iter().all(|o| o.is_finite()) {
            self.enter_safe_state(Fault::NonFinite, now_ms);
            return Response::Error(ErrorCode::SafeState(Fault::NonFinite));
        }
        self.output = cmd.output;
        self.last_cmd = cmd;
        Response::Command(cmd)
    }

    fn enter_safe_state(&mut self, why: Fault, now_ms: u32) {
        self.fault = Some(why);
        self.fault_ms = now_ms;
        self.output = [0.0; AXES];
        self.last_cmd = WireCommand::default();
    }

    /// Leaves the safe state with a fresh controller state; arms the watchdog and starts its
    /// period now. Out of line: `SetParams` and `Reset` share it (the firmware's flash).
    #[inline(never)]
    fn restart(&mut self, now_ms: u32) {
        self.state = self.ctrl.new_state();
        self.fault = None;
        self.fault_ms = 0;
        self.report_pending = false;
        self.output = [0.0; AXES];
        self.last_cmd = WireCommand::default();
        self.armed = true;
        self.fed_ms = now_ms;
    }

    fn send<'a>(&mut self, reply: &Frame<Response>, out: &'a mut [u8]) -> Option<&'a [u8]> {
        let bytes = frame::encode(reply, out).ok()?;
        self.counters.sent = self.counters.sent.wrapping_add(1);
        Some(bytes)
    }

    /// Counts `n` receive overruns the UART reported (reported in the telemetry reply).
    pub fn note_uart_overruns(&mut self, n: u32) {
        self.uart_overruns = self.uart_overruns.wrapping_add(n);
    }

    /// The failure an acknowledged `TestFault` request asked for (test builds only): the main
    /// loop brings it about after sending the acknowledgement.
    pub fn test_fault(&self) -> Option<TestFault> {
        self.test_fault
    }

    /// The outputs the actuators must hold now (zero in the safe state and before the first step).
    pub fn output(&self) -> [f32; AXES] {
        self.output
    }

    /// Why the device is in its safe state, if it is.
    pub fn fault(&self) -> Option<Fault> {
        self.fault
    }

    /// Whether the watchdog runs (from the first accepted parameter set or sample on).
    pub fn armed(&self) -> bool {
        self.armed
    }

    /// The watchdog period, ms (0 in a `bench-no-watchdog` build).
    pub fn watchdog_ms(&self) -> u16 {
        self.info.watchdog_ms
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
