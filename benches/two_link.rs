//! Loop time of the full two-link controller step (encoder counts and hand force in, brake
//! currents out), for the conventional wall and WTDR; target < 200 ns per sample. Also the
//! simulation throughput of the `wall_follow` scene (one 1 ms sample: controller + plant).
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use wtdr_core::controller::{Config, Device, Method, Params, Sample};
use wtdr_core::kinematics::{DCoupledTendon, DTwoLink};
use wtdr_core::two_link::TwoLinkParams;
use wtdr_core::velocity::Estimator;

/// Counts per brake-shaft radian of a 10000-count encoder.
const CPR: f64 = 10_000.0 / std::f64::consts::TAU;

fn config(method: Method) -> (Config, Vec<Sample>) {
    let arm = DTwoLink::PAPER;
    let home = arm.inverse(glam::DVec2::new(0.0, 0.19)).unwrap();
    let params = Params {
        wall_position: 0.2,
        estimator: Estimator::Filtered { cutoff_hz: 50.0 },
        force_limit: 50.0,
        device: Device::TwoLink(TwoLinkParams {
            counts_per_radian: CPR as f32,
            shaft_angle_limit: 6.0,
            home: home.as_vec2(),
            ..TwoLinkParams::default()
        }),
        ..Params::default()
    };
    // A path that goes in and out of the wall, so contact, free space, stick and slip all occur.
    let samples = (0..1000)
        .map(|k| {
            let s = k as f64 * 1e-3;
            let p = glam::DVec2::new(-0.05 + 0.1 * s, 0.2 + 0.002 * (20.0 * s).sin());
            let tb = DCoupledTendon::PAPER.to_brake(arm.inverse(p).unwrap() - home) * CPR;
            Sample {
                counts: [tb.x.round() as i32, tb.y.round() as i32],
                hand: [1.0, 3.0 + (7.0 * s).cos() as f32],
            }
        })
        .collect();
    (Config::new(method, &params).unwrap(), samples)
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
    use device_sim::wall_follow::{WallFollow, WallFollowParams, COLUMNS};
    let p = WallFollowParams::default();
    let mut scene = WallFollow::new(&p).unwrap();
    let mut row = vec![0.0; COLUMNS.len()];
    c.bench_function("wall_follow_sample", |b| {
        b.iter(|| {
            // Start over at the end of the scene, so the arm stays on the path of figs. 12/14.
            if scene.time() >= p.duration {
                scene = WallFollow::new(&p).unwrap();
            }
            scene.step(&mut row);
            black_box(row[1])
        })
    });
}

criterion_group!(benches, bench, scene);
criterion_main!(benches);
