//! Loop timing of one controller step per method (counts in, command out), the command's fields
//! read one by one as a sample handler reads them; and the WTDR step with its command copied
//! whole, which adds a store-forwarding stall (`controller_step_command_copied`).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use wtdr_core::controller::{Config, Method, Params, Sample};

/// A press into the wall and back: 1000 samples of a triangle wave in counts, so every branch
/// of the wall (contact and free) runs.
fn trajectory() -> Vec<Sample> {
    (0..1000)
        .map(|i: i32| Sample {
            counts: [((i % 500) - 250).abs() * 4 - 200, 0],
            hand: [0.0; 2],
        })
        .collect()
}

/// The samples of `samples` in turn, without end. The next one is found by a compare, not `%`
/// (an integer division, whose latency would be timed with the step).
fn cycle<'a>(samples: &'a [Sample]) -> impl FnMut() -> &'a Sample {
    let mut i = 0usize;
    move || {
        i += 1;
        if i == samples.len() {
            i = 0;
        }
        &samples[i]
    }
}

fn bench_steps(c: &mut Criterion) {
    let samples = trajectory();
    let cases = [
        ("conventional", Method::Conventional, Params::default()),
        ("wtdr", Method::Wtdr, Params::default()),
        (
            "wtdr_delay_10ms",
            Method::Wtdr,
            Params {
                delay: 0.01,
                ..Params::default()
            },
        ),
        ("tdpa", Method::Tdpa, Params::default()),
        ("tdpa_velocity", Method::TdpaVelocity, Params::default()),
    ];
    let mut g = c.benchmark_group("controller_step");
    for (name, method, p) in cases {
        let cfg = Config::new(method, &p).expect("valid bench parameters");
        let mut st = cfg.new_state();
        let mut next = cycle(&samples);
        g.bench_function(name, |b| {
            b.iter(|| {
                let cmd = cfg.step(&mut st, black_box(next()));
                // The command's fields one by one, as a sample handler reads them (see below).
                black_box(cmd.output[0]);
                black_box(cmd.output[1]);
                black_box(cmd.status);
            })
        });
    }
    g.finish();

    // The same WTDR step with its command copied whole, as `black_box(cfg.step(..))` does. The
    // step returns the command through memory, written field by field (4 + 4 + 1 bytes); the
    // copy reads it right away as 8 + 4 bytes. A load that spans two stores cannot take its
    // bytes from the store queue (x86 forwards a store only to a load it contains), so it
    // waits for the stores to reach the cache: a stall of several cycles per step, which this
    // case shows beside `controller_step/wtdr`.
    let mut g = c.benchmark_group("controller_step_command_copied");
    let cfg = Config::new(Method::Wtdr, &Params::default()).expect("valid bench parameters");
    let mut st = cfg.new_state();
    let mut next = cycle(&samples);
    g.bench_function("wtdr", |b| {
        b.iter(|| black_box(cfg.step(&mut st, black_box(next()))))
    });
    g.finish();
}

criterion_group!(benches, bench_steps);
criterion_main!(benches);
