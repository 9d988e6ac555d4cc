//! Simulation throughput: one `wall1d` sample per method (encoder, controller, exact plant),
//! and whole stability sweeps (the default `wtdr sweep` grid and a 200 x 200 map of 3 s runs).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use device_sim::stability::{Grid, GridAxis, SweepParam};
use device_sim::wall1d::{Wall1d, Wall1dMethod, Wall1dParams};
use std::hint::black_box;
use std::time::Duration;

fn bench_steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("wall1d_step");
    g.throughput(Throughput::Elements(1));
    for m in Wall1dMethod::ALL {
        let p = Wall1dParams::paper(m);
        let mut scene = Wall1d::new(&p).expect("valid bench parameters");
        let mut k = 0u32;
        // Restart every 3 s of simulated time, as a stability run does, so a diverging method
        // (the conventional wall) is timed on its real trajectory, not on saturated faults.
        g.bench_function(m.name(), |b| {
            b.iter(|| {
                k += 1;
                if k == 3000 {
                    k = 0;
                    scene = Wall1d::new(&p).expect("valid bench parameters");
                }
                black_box(scene.step_sample())
            })
        });
    }
    g.finish();
}

fn grid(nx: usize, ny: usize) -> Grid {
    Grid {
        base: Wall1dParams::paper(Wall1dMethod::Wtdr),
        x: GridAxis {
            param: SweepParam::ImpedanceRatio,
            lo: 0.05,
            hi: 30.0,
            n: nx,
            log: true,
        },
        y: GridAxis {
            param: SweepParam::Mass,
            lo: 1e-3,
            hi: 10.0,
            n: ny,
            log: true,
        },
        duration: 3.0,
    }
}

fn bench_sweeps(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(20));
    for (name, nx, ny) in [("default_100x60", 100, 60), ("map_200x200", 200, 200)] {
        let gr = grid(nx, ny);
        g.throughput(Throughput::Elements(gr.len() as u64));
        g.bench_function(name, |b| {
            b.iter(|| black_box(gr.run(&|| ()).expect("sweep")))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_steps, bench_sweeps);
criterion_main!(benches);
