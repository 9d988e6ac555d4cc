//! The session log of `wtdr pil --log`: the parameters the controller was given and, sample by
//! sample, what was sent to it and what it answered, so that `wtdr replay` can run the host's
//! controller over the same samples and compare every command bit for bit.
//!
//! The file is text: header lines starting with `#`, then a CSV.
//!
//! ```text
//! # wtdr session log 1
//! # scene: wall1d
//! # controller: host controller
//! # params: Wtdr Params { .. }            (for people; not read back)
//! # params-frame: 0b01...                 (read back: the SetParams frame as the wire sends it)
//! n,counts0,counts1,hand0,hand1,output0,output1,status
//! 0,0,0,3,0,0,0,0
//! ```
//!
//! `params-frame` is the hexadecimal of the encoded `SetParams` frame (postcard, CRC, COBS), the
//! very bytes a device is sent, so the parameters come back bit for bit and a damaged header
//! fails its CRC. Each `f32` is written as the shortest decimal that reads back as the same `f32`;
//! a NaN as its bits (`0x7fc00000`), so that even its payload is kept.

use firmware_link::frame::{self, Frame, MAX_FRAME};
use firmware_link::pil::Stepper;
use firmware_link::wire::{Request, WireParams};
use std::fmt;
use std::io::{self, BufRead, Write};
use wtdr_core::controller::{Command, Method, Params, Sample, Status, Telemetry, AXES};
use wtdr_core::two_link::TwoLinkTelemetry;

/// First line of a log, with the format's version.
pub const MAGIC: &str = "# wtdr session log 1";

/// Column names of the log's CSV, in order.
pub const COLUMNS: [&str; 8] = [
    "n", "counts0", "counts1", "hand0", "hand1", "output0", "output1", "status",
];

/// What a log's header records.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// The scene on the host (`wall1d`, `wall_follow`).
    pub scene: String,
    /// Where the steps were computed (`host controller`, `... on QEMU`).
    pub controller: String,
    /// The method the controller was set to.
    pub method: Method,
    /// The parameters the controller was set to.
    pub params: Params,
}

/// One logged sample: what was sent and what came back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// Sample index, from 0.
    pub n: u64,
    /// The sample sent.
    pub sample: Sample,
    /// The command received.
    pub command: Command,
}

/// An `f32` as the log writes it (see the module doc).
struct F32(f32);

impl fmt::Display for F32 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_nan() {
            write!(f, "{:#010x}", self.0.to_bits())
        } else {
            write!(f, "{}", self.0)
        }
    }
}

/// Hexadecimal of `bytes`.
fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Writes the header of `h` to `w`.
pub fn write_header(w: &mut dyn Write, h: &Header) -> io::Result<()> {
    let mut buf = [0u8; MAX_FRAME];
    let frame = Frame {
        seq: 0,
        body: Request::SetParams(WireParams::from((h.method, h.params))),
    };
    let bytes = frame::encode(&frame, &mut buf)
        .map_err(|e| io::Error::other(format!("cannot encode the parameters: {e:?}")))?;
    writeln!(w, "{MAGIC}")?;
    writeln!(w, "# scene: {}", h.scene)?;
    writeln!(w, "# controller: {}", h.controller)?;
    writeln!(w, "# params: {:?} {:?}", h.method, h.params)?;
    writeln!(w, "# params-frame: {}", hex(bytes))?;
    writeln!(w, "{}", COLUMNS.join(","))
}

/// Writes one entry as a CSV line.
pub fn write_entry(w: &mut dyn Write, e: &Entry) -> io::Result<()> {
    let (s, c) = (&e.sample, &e.command);
    writeln!(
        w,
        "{},{},{},{},{},{},{},{}",
        e.n,
        s.counts[0],
        s.counts[1],
        F32(s.hand[0]),
        F32(s.hand[1]),
        F32(c.output[0]),
        F32(c.output[1]),
        c.status.0
    )
}

/// Why a log could not be read: the line (from 1) and what is wrong with it.
#[derive(Debug)]
pub struct LogError {
    /// Line number, from 1 (0: the file as a whole).
    pub line: usize,
    /// What is wrong.
    pub kind: LogErrorKind,
}

/// What is wrong with a line of a log.
#[derive(Debug)]
#[non_exhaustive]
pub enum LogErrorKind {
    /// The file could not be read.
    Io(io::Error),
    /// The first line is not [`MAGIC`].
    NotALog,
    /// A header line (`# NAME: ...`) is missing before the columns.
    MissingHeader(&'static str),
    /// The `params-frame` is not hexadecimal, or not a valid `SetParams` frame.
    BadParamsFrame(String),
    /// The column line is not [`COLUMNS`].
    BadColumns,
    /// A line has `found` fields instead of [`COLUMNS`]`.len()`.
    FieldCount {
        /// Fields found.
        found: usize,
    },
    /// The field of `column` does not read as its type.
    BadField {
        /// The column.
        column: &'static str,
        /// The text found.
        text: String,
    },
    /// The sample index is not the one after the previous line's.
    OutOfOrder {
        /// The index expected.
        expected: u64,
        /// The index found.
        found: u64,
    },
}

impl fmt::Display for LogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "line {}: ", self.line)?;
        }
        match &self.kind {
            LogErrorKind::Io(e) => write!(f, "{e}"),
            LogErrorKind::NotALog => write!(f, "not a wtdr session log (expected '{MAGIC}')"),
            LogErrorKind::MissingHeader(h) => {
                write!(f, "header '# {h}: ...' missing before the columns")
            }
            LogErrorKind::BadParamsFrame(why) => write!(f, "params-frame: {why}"),
            LogErrorKind::BadColumns => {
                write!(f, "expected the column line '{}'", COLUMNS.join(","))
            }
            LogErrorKind::FieldCount { found } => write!(
                f,
                "{found} fields, expected {} ({})",
                COLUMNS.len(),
                COLUMNS.join(",")
            ),
            LogErrorKind::BadField { column, text } => {
                write!(f, "column {column}: '{text}' does not read as its value")
            }
            LogErrorKind::OutOfOrder { expected, found } => {
                write!(f, "column n: sample {found} where {expected} was expected")
            }
        }
    }
}

impl std::error::Error for LogError {}

/// Reads a log's entries after its header, one line at a time (memory stays bounded).
pub struct Reader<R> {
    lines: io::Lines<R>,
    line: usize,
    next: u64,
    stopped: Option<String>,
}

fn err(line: usize, kind: LogErrorKind) -> LogError {
    LogError { line, kind }
}

impl<R: BufRead> Reader<R> {
    /// Reads and checks the header of `r`.
    pub fn new(r: R) -> Result<(Header, Self), LogError> {
        let mut me = Self {
            lines: r.lines(),
            line: 0,
            next: 0,
            stopped: None,
        };
        let first = me.read_line()?.unwrap_or_default();
        if first != MAGIC {
            return Err(err(me.line, LogErrorKind::NotALog));
        }
        let (mut scene, mut controller, mut frame) = (None, None, None);
        loop {
            let Some(l) = me.read_line()? else {
                return Err(err(me.line, LogErrorKind::BadColumns));
            };
            let Some(rest) = l.strip_prefix("# ") else {
                if l != COLUMNS.join(",") {
                    return Err(err(me.line, LogErrorKind::BadColumns));
                }
                break;
            };
            if let Some((key, value)) = rest.split_once(": ") {
                match key {
                    "scene" => scene = Some(value.to_string()),
                    "controller" => controller = Some(value.to_string()),
                    "params-frame" => frame = Some((me.line, value.to_string())),
                    _ => {}
                }
            }
        }
        let missing = |h| err(me.line, LogErrorKind::MissingHeader(h));
        let scene = scene.ok_or_else(|| missing("scene"))?;
        let controller = controller.ok_or_else(|| missing("controller"))?;
        let (at, frame) = frame.ok_or_else(|| missing("params-frame"))?;
        let (method, params) =
            decode_params(&frame).map_err(|why| err(at, LogErrorKind::BadParamsFrame(why)))?;
        Ok((
            Header {
                scene,
                controller,
                method,
                params,
            },
            me,
        ))
    }

    fn read_line(&mut self) -> Result<Option<String>, LogError> {
        self.line += 1;
        match self.lines.next() {
            None => Ok(None),
            Some(Ok(l)) => Ok(Some(l)),
            Some(Err(e)) => Err(err(self.line, LogErrorKind::Io(e))),
        }
    }

    /// The line number of the entry last returned.
    pub fn line(&self) -> usize {
        self.line
    }

    /// Why the session stopped, when its log says so (a `# stopped: ...` line read so far).
    pub fn stopped(&self) -> Option<&str> {
        self.stopped.as_deref()
    }

    /// The next entry; `Ok(None)` at the end. Comment lines (`#`) are skipped.
    pub fn next_entry(&mut self) -> Result<Option<Entry>, LogError> {
        loop {
            let Some(l) = self.read_line()? else {
                return Ok(None);
            };
            if let Some(why) = l.strip_prefix("# stopped: ") {
                self.stopped = Some(why.to_string());
            }
            if l.starts_with('#') || l.is_empty() {
                continue;
            }
            let e = parse_entry(&l).map_err(|kind| err(self.line, kind))?;
            if e.n != self.next {
                return Err(err(
                    self.line,
                    LogErrorKind::OutOfOrder {
                        expected: self.next,
                        found: e.n,
                    },
                ));
            }
            self.next += 1;
            return Ok(Some(e));
        }
    }
}

/// The method and parameters of a `params-frame` header value.
fn decode_params(hex_text: &str) -> Result<(Method, Params), String> {
    if hex_text.len() % 2 != 0 || hex_text.len() > 2 * MAX_FRAME {
        return Err("not the hexadecimal of a frame".into());
    }
    let mut bytes = Vec::with_capacity(hex_text.len() / 2);
    for i in (0..hex_text.len()).step_by(2) {
        let byte = hex_text
            .get(i..i + 2)
            .and_then(|h| u8::from_str_radix(h, 16).ok())
            .ok_or_else(|| "not the hexadecimal of a frame".to_string())?;
        bytes.push(byte);
    }
    // The frame ends in its 0x00 delimiter; the decoder takes what is before it.
    let Some((0, body)) = bytes.split_last_mut().map(|(d, b)| (*d, b)) else {
        return Err("the frame does not end in its 0x00 delimiter".into());
    };
    match frame::decode_in_place::<Frame<Request>>(body) {
        Ok(Frame {
            body: Request::SetParams(p),
            ..
        }) => Ok(p.into()),
        Ok(_) => Err("the frame is not a SetParams request".into()),
        Err(e) => Err(e.to_string()),
    }
}

/// One CSV line of entries.
fn parse_entry(l: &str) -> Result<Entry, LogErrorKind> {
    let fields: Vec<&str> = l.split(',').collect();
    if fields.len() != COLUMNS.len() {
        return Err(LogErrorKind::FieldCount {
            found: fields.len(),
        });
    }
    let bad = |i: usize| LogErrorKind::BadField {
        column: COLUMNS[i],
        text: fields[i].to_string(),
    };
    let int = |i: usize| fields[i].parse::<i32>().map_err(|_| bad(i));
    let float = |i: usize| parse_f32(fields[i]).ok_or_else(|| bad(i));
    let mut counts = [0; AXES];
    let mut hand = [0.0; AXES];
    let mut output = [0.0; AXES];
    for a in 0..AXES {
        counts[a] = int(1 + a)?;
        hand[a] = float(3 + a)?;
        output[a] = float(5 + a)?;
    }
    Ok(Entry {
        n: fields[0].parse().map_err(|_| bad(0))?,
        sample: Sample { counts, hand },
        command: Command {
            output,
            status: Status(fields[7].parse().map_err(|_| bad(7))?),
        },
    })
}

/// An `f32` as [`F32`] writes it: a decimal (or `inf`), or `0x` and its bits.
fn parse_f32(s: &str) -> Option<f32> {
    match s.strip_prefix("0x") {
        Some(bits) => u32::from_str_radix(bits, 16).ok().map(f32::from_bits),
        None => s.parse().ok(),
    }
}

/// A [`Stepper`] that writes every sample it sends and command it receives to a log.
pub struct Logged<'a, S> {
    inner: &'a mut S,
    log: Option<&'a mut dyn Write>,
    n: u64,
}

impl<'a, S> Logged<'a, S> {
    /// `inner`, logging to `log` (nothing with `None`).
    pub fn new(inner: &'a mut S, log: Option<&'a mut dyn Write>) -> Self {
        Self { inner, log, n: 0 }
    }
}

impl<S: Stepper<Error = String>> Stepper for Logged<'_, S> {
    type Error = String;

    fn step(&mut self, sample: &Sample) -> Result<Command, String> {
        let command = self.inner.step(sample)?;
        if let Some(w) = self.log.as_deref_mut() {
            let e = Entry {
                n: self.n,
                sample: *sample,
                command,
            };
            write_entry(w, &e).map_err(|e| format!("cannot write the log: {e}"))?;
        }
        self.n += 1;
        Ok(command)
    }

    fn telemetry(&mut self) -> Result<Telemetry, String> {
        self.inner.telemetry()
    }

    fn two_link_telemetry(&mut self) -> Result<(Telemetry, TwoLinkTelemetry), String> {
        self.inner.two_link_telemetry()
    }
}

/// Runs `body` with `stepper`, logged to `path` when given (header `header`). The log is written
/// atomically ([`device_sim::atomic::write_with`]) and also when the run fails: it then ends in a
/// `# stopped: ...` line, and the run's error is returned.
pub fn with_log<S, T>(
    path: Option<&std::path::Path>,
    header: &Header,
    stepper: &mut S,
    body: impl FnOnce(&mut Logged<'_, S>) -> Result<T, String>,
) -> Result<T, String>
where
    S: Stepper<Error = String>,
{
    let Some(path) = path else {
        return body(&mut Logged::new(stepper, None));
    };
    let mut result = None;
    device_sim::atomic::write_with(path, |w| {
        write_header(w, header)?;
        let r = body(&mut Logged::new(stepper, Some(w)));
        if let Err(e) = &r {
            writeln!(w, "# stopped: {}", e.replace('\n', " "))?;
        }
        result = Some(r);
        Ok(())
    })
    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    result.unwrap_or_else(|| Err(format!("cannot write {}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every `f32` the log writes reads back with the same bits: decimals, infinities, signed
    /// zeros, subnormals and NaNs with a payload.
    #[test]
    fn f32_fields_read_back_bit_for_bit() {
        for x in [
            0.0f32,
            -0.0,
            1e-3,
            3.1,
            f32::MIN_POSITIVE / 3.0,
            f32::MAX,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::from_bits(0x7fc0_1234),
            f32::from_bits(0xffc0_0001),
        ] {
            let text = F32(x).to_string();
            assert_eq!(
                parse_f32(&text).map(f32::to_bits),
                Some(x.to_bits()),
                "{text}"
            );
        }
    }
}
