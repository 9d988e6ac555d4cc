//! Loop time of the full two-link controller step (encoder counts and hand force in, brake
//! currents out), for the conventional wall and WTDR; target < 200 ns per sample. Also the
//! simulation throughput of the `wall_follow` scene (one 1 ms sample: controller + plant).
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use device_sim::wall_follow::{WallFollow, WallFollowParams, COLUMNS};
use device_sim::Scene;
use wtdr_core::controller::{Config, Method, Sample};

/// The controller of the `wall_follow` scene with `method`, and the samples that scene sends it
/// over its first second (approach, contact, stick and slip).
fn config(method: Method) -> (Config, Vec<Sample>) {
    let p = WallFollowParams {
        method,
        ..WallFollowParams::default()
    };
    let mut scene = WallFollow::new(&p).unwrap();
    let mut row = vec![0.0; COLUMNS.len()];
    let samples = (0..1000)
        .map(|_| {
            let sample = scene.read().sample;
            scene.step(&mut row);
            sample
        })
        .collect();
    (*scene.config(), samples)
}

fn bench(c: &mut Criterion) {
    for method in [Method::Conventional, Method::Wtdr] {
        let (cfg, samples) = config(method);
        let mut st = cfg.new_state();
        let mut i = 0;
        c.bench_function(&format!("two_link_step/{}", method.name()), |b| {
            b.iter(|| {
                i = (i + 1) % samples.len();
                black_box(cfg.step(&mut st, black_box(&samples[i])))
            })
        });
    }
}

fn scene(c: &mut Criterion) {
    let p = WallFollowParams::default();
    let mut scene = WallFollow::new(&p).unwrap();
    let mut row = vec![0.0; COLUMNS.len()];
    c.bench_function("wall_follow_sample", |b| {
        b.iter(|| {
            // Start over at the end of the scene, so the arm stays on the path of figs. 12/14.
            if scene.time() >= p.duration {
                scene.reset();
            }
            scene.step(&mut row);
            black_box(row[1])
        })
    });
}

criterion_group!(benches, bench, scene);
criterion_main!(benches);
