//! Codec timing: encode a sample request and decode it (COBS + CRC-32C + postcard), and one
//! full device turn (decode a sample, step the controller, encode the command), host side.

use criterion::{criterion_group, criterion_main, Criterion};
use firmware_link::device::{board_name, Device};
use firmware_link::frame::{self, Decoder, Frame, MAX_FRAME};
use firmware_link::wire::{DeviceInfo, Request, WireSample, PROTOCOL_VERSION};
use std::hint::black_box;
use wtdr_core::controller::{Config, Method, Params};

fn sample_frame(seq: u32) -> Frame<Request> {
    Frame {
        seq,
        body: Request::Sample(WireSample {
            counts: [1500, 0],
            hand: [3.0, 0.0],
        }),
    }
}

fn bench_codec(c: &mut Criterion) {
    let mut buf = [0u8; MAX_FRAME];
    c.bench_function("encode_sample", |b| {
        b.iter(|| frame::encode(black_box(&sample_frame(1000)), &mut buf).map(|s| s.len()))
    });
    let bytes = frame::encode(&sample_frame(1000), &mut buf)
        .unwrap()
        .to_vec();
    c.bench_function("decode_sample", |b| {
        b.iter(|| {
            let mut dec = Decoder::<MAX_FRAME>::new();
            let mut out = None;
            for &x in black_box(&bytes) {
                out = dec.push::<Frame<Request>>(x).or(out);
            }
            out
        })
    });
    let info = DeviceInfo {
        protocol: PROTOCOL_VERSION,
        firmware: [0, 1, 0],
        board: board_name("bench"),
        watchdog_ms: 0,
        delay_capacity: 64,
    };
    let mut device = Device::new(Config::new(Method::Wtdr, &Params::default()).unwrap(), info);
    let mut out = [0u8; MAX_FRAME];
    let mut seq = 0u32;
    c.bench_function("device_turn", |b| {
        b.iter(|| {
            seq = seq.wrapping_add(1);
            let mut raw = [0u8; MAX_FRAME];
            let req = frame::encode(&sample_frame(seq), &mut raw).unwrap();
            let mut n = 0;
            for &x in req {
                if let Some(reply) = device.on_byte(x, 0, &mut out) {
                    n = reply.len();
                }
            }
            n
        })
    });
}

criterion_group!(benches, bench_codec);
criterion_main!(benches);
