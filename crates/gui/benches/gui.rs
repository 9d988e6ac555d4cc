//! Cost of the app: one headless frame of the main view with full plots (layout, plots and
//! tessellation, no GPU), the session's stepping, and the simulated samples per second the app
//! sustains while it draws at 60 frames per second (the worker thread at "as fast as it goes"),
//! also while a stability-map sweep runs on its own thread.

use std::hint::black_box;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{criterion_group, Criterion, Throughput};
use wtdr_gui::driver::lock;
use wtdr_gui::session::{SceneKind, SceneParams, Speed};
use wtdr_gui::{App, Shared};

fn input() -> egui::RawInput {
    egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(1280.0, 800.0),
        )),
        ..Default::default()
    }
}

fn params(kind: SceneKind) -> SceneParams {
    SceneParams {
        kind,
        ..SceneParams::default()
    }
}

/// One frame: the UI pass and the tessellation of what it painted.
fn frame(ctx: &egui::Context, app: &mut App) -> usize {
    let out = ctx.run_ui(input(), |ui| app.show(ui));
    ctx.tessellate(out.shapes, out.pixels_per_point).len()
}

/// An app (inline driver, paused) whose runs hold a full plot window.
fn app_with_history(kind: SceneKind) -> (egui::Context, App) {
    let mut app = App::new(Shared::with_params(params(kind), false, Box::new(|| {})));
    let samples = (app.plots.window / app.shared.session().period()).round() as usize;
    app.shared.session().advance(samples);
    let ctx = egui::Context::default();
    for _ in 0..3 {
        frame(&ctx, &mut app);
    }
    (ctx, app)
}

fn bench_frame(c: &mut Criterion) {
    let mut g = c.benchmark_group("gui_frame");
    for kind in SceneKind::ALL {
        let (ctx, mut app) = app_with_history(kind);
        g.bench_function(kind.name(), |b| b.iter(|| black_box(frame(&ctx, &mut app))));
    }
    g.finish();
}

fn bench_session(c: &mut Criterion) {
    let mut g = c.benchmark_group("session_advance_ab");
    const N: usize = 1000;
    g.throughput(Throughput::Elements(N as u64));
    for kind in SceneKind::ALL {
        let shared = Shared::with_params(params(kind), false, Box::new(|| {}));
        g.bench_function(kind.name(), |b| {
            b.iter(|| {
                let mut s = shared.session();
                if s.time() > 10.0 {
                    s.reset();
                }
                s.advance(N)
            })
        });
    }
    g.finish();
}

/// Runs the worker at full speed while the main thread draws a frame every 1/60 s for `secs`,
/// and prints the simulated samples per second (each of the two A/B runs) and the multiple of
/// real time.
fn sustained(kind: SceneKind, secs: f64, with_sweep: bool) {
    let frames = Arc::new(AtomicU64::new(0));
    let shared = Shared::with_params(params(kind), true, Box::new(|| {}));
    let handle = shared.session_handle();
    let mut app = App::new(shared);
    let ctx = egui::Context::default();
    // The first frames build the font atlas: not part of the steady state.
    for _ in 0..5 {
        frame(&ctx, &mut app);
    }
    if with_sweep {
        // The stability map's job thread, as its Compute button starts it; the live view stays
        // shown, and the map panel is not drawn, so its cells pile up unread.
        app.map.start(&mut app.shared);
        assert!(
            app.map.job().is_some_and(|j| !j.finished()),
            "the sweep runs"
        );
    }
    {
        let mut s = lock(&handle);
        s.set_speed(Speed::Fastest);
        s.play();
    }
    let t0 = Instant::now();
    let samples0 = lock(&handle).samples();
    let mut slowest = Duration::ZERO;
    while t0.elapsed().as_secs_f64() < secs {
        let start = Instant::now();
        frame(&ctx, &mut app);
        frames.fetch_add(1, Ordering::Relaxed);
        let took = start.elapsed();
        slowest = slowest.max(took);
        if let Some(rest) = Duration::from_secs_f64(1.0 / 60.0).checked_sub(took) {
            std::thread::sleep(rest);
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let (samples, period) = {
        let s = lock(&handle);
        (s.samples() - samples0, s.period())
    };
    let rate = samples as f64 / wall;
    let fps = frames.load(Ordering::Relaxed) as f64 / wall;
    let sweep = match app.map.job() {
        Some(j) => format!(" while a {}-cell sweep runs", j.progress().1),
        None => String::new(),
    };
    println!(
        "sustained {}{sweep}: {rate:.0} samples/s per run (A/B) = {:.0}x real time, {fps:.1} frames/s, slowest frame {:.2} ms (lock wait included)",
        kind.name(),
        rate * period,
        slowest.as_secs_f64() * 1e3
    );
}

criterion_group!(benches, bench_frame, bench_session);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    // After the criterion groups, unless criterion only lists or smoke-tests, or the filter
    // names one of the groups.
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--test" || a == "--list");
    let other = args
        .iter()
        .any(|a| a.starts_with("gui_frame") || a.starts_with("session_advance"));
    if !quick && !other {
        for kind in SceneKind::ALL {
            sustained(kind, 3.0, false);
        }
        sustained(SceneKind::Wall1d, 3.0, true);
    }
}
