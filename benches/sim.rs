//! Simulation throughput: one `wall1d` sample per method (encoder, controller, exact plant), and
//! the same for two runs stepped in turn (`wall1d_step_pair`, time per pair of samples),
//! and whole stability sweeps (the default `wtdr sweep` grid and a 200 x 200 map of 3 s runs):
//! `sweep/*` through `sweep::run` (cells as SIMD lanes where the batched engine applies),
//! `sweep_scalar/*` the same grid cell by cell (`sweep::run_scalar`), and the ratio of the two
//! printed, with the batched sweep in the portable build's code (no x86-64-v3 dispatch) and the
//! spectral radius of the cells timed on their own.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use device_sim::lanes;
use device_sim::stability::{closed_loop_radius, Grid, GridAxis, SweepParam};
use device_sim::sweep;
use device_sim::wall1d::{Wall1d, Wall1dMethod, Wall1dParams};
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::Duration;
use std::time::Instant;

/// Benches `step` on `runs` fresh scenes of each method, restarted every 3 s of simulated
/// time, as a stability run does, so a diverging method (the conventional wall) is timed on its
/// real trajectory, not on saturated faults.
fn bench_runs<const N: usize>(c: &mut Criterion, group: &str, step: fn(&mut [Wall1d; N])) {
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(N as u64));
    for m in Wall1dMethod::ALL {
        let p = Wall1dParams::paper(m);
        let fresh = || std::array::from_fn(|_| Wall1d::new(&p).expect("valid bench parameters"));
        let mut scenes: [Wall1d; N] = fresh();
        let mut k = 0u32;
        g.bench_function(m.name(), |b| {
            b.iter(|| {
                k += 1;
                if k == 3000 {
                    k = 0;
                    scenes = fresh();
                }
                step(&mut scenes)
            })
        });
    }
    g.finish();
}

fn bench_steps(c: &mut Criterion) {
    bench_runs::<1>(c, "wall1d_step", |[a]| {
        black_box(a.step_sample());
    });
    // Two runs of the same method stepped in turn, as an A/B comparison steps its scenes: the
    // time per sample against `wall1d_step`'s shows how much of one run's sample is the wait on
    // its own chain of dependent operations (encoder, controller, plant, then the next sample),
    // which a second, independent run fills.
    bench_runs::<2>(c, "wall1d_step_pair", |[a, b]| {
        black_box((a.step_sample(), b.step_sample()));
    });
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

fn bench_scalar_sweep(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep_scalar");
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(20));
    let gr = grid(100, 60);
    g.throughput(Throughput::Elements(gr.len() as u64));
    g.bench_function("default_100x60", |b| {
        b.iter(|| {
            black_box(sweep::run_scalar(&gr, &|_| (), &AtomicBool::new(false)).expect("sweep"))
        })
    });
    g.finish();
}

/// Median of `n` wall-clock runs of `f`, s.
fn median_secs(n: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..n)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[n / 2]
}

/// The same grids scalar and batched, and the spectral radius alone, printed side by side.
fn print_ratio(_: &mut Criterion) {
    for (name, nx, ny, runs) in [("default_100x60", 100, 60, 5), ("map_200x200", 200, 200, 1)] {
        let gr = grid(nx, ny);
        let cancel = AtomicBool::new(false);
        let scalar = median_secs(runs, || {
            black_box(sweep::run_scalar(&gr, &|_| (), &cancel).expect("sweep"));
        });
        let batched = median_secs(runs, || {
            black_box(sweep::run(&gr, &|_| (), &cancel).expect("sweep"));
        });
        lanes::set_portable(true);
        let portable = median_secs(runs, || {
            black_box(sweep::run(&gr, &|_| (), &cancel).expect("sweep"));
        });
        lanes::set_portable(false);
        let radius = median_secs(runs, || {
            for i in 0..gr.x.n {
                for j in 0..gr.y.n {
                    let p = gr.params_at(gr.x.value(i), gr.y.value(j));
                    black_box(closed_loop_radius(&p).expect("radius"));
                }
            }
        });
        println!(
            "sweep {name}: scalar {scalar:.3} s, batched {batched:.3} s, scalar/batched {:.2}; \
             batched in the portable build's code {portable:.3} s ({:.2}x the time, \
             second compilation ran: {}); \
             spectral radius alone (one core) {radius:.3} s",
            scalar / batched,
            portable / batched,
            lanes::runs_wide()
        );
    }
}

criterion_group!(
    benches,
    bench_steps,
    bench_sweeps,
    bench_scalar_sweep,
    print_ratio
);
criterion_main!(benches);
