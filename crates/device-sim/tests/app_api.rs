//! The simulator API an interactive app drives: reset, live retuning, the hand set point, typed
//! snapshots, the bounded history, and sweeps reported cell by cell with a cancel flag.

use device_sim::presets;
use device_sim::stability::{Grid, GridAxis, SweepParam};
use device_sim::sweep::{self, Cells};
use device_sim::wall1d::{Hand, Wall1d, Wall1dMethod, Wall1dParams};
use device_sim::wall_follow::{WallFollow, WallFollowParams, WallFollowSweep};
use device_sim::{record, BrakeState, History, Retune, Scene, Snapshot, Table};
use std::sync::atomic::{AtomicBool, Ordering};
use wtdr_core::controller::{Config, Method, Sample};
use wtdr_core::glam::DVec2;

/// Bit-for-bit equality of two tables (NaN equal to NaN).
fn same_bits(a: &Table, b: &Table) -> bool {
    a.names() == b.names()
        && a.len() == b.len()
        && a.names().iter().all(|n| {
            let (x, y) = (a.column(n).unwrap(), b.column(n).unwrap());
            x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits())
        })
}

fn short_wall_follow(method: Method) -> WallFollowParams {
    WallFollowParams {
        method,
        duration: 0.6,
        ..WallFollowParams::default()
    }
}

/// A scene reset after a run reruns bit for bit what it ran the first time.
#[test]
fn reset_reruns_bit_identically() {
    let impedance = Wall1dParams {
        hand: Hand::Impedance {
            mass: 0.1,
            damping: 2.0,
            stiffness: 300.0,
            setpoint: 0.01,
        },
        ..Wall1dParams::paper(Wall1dMethod::Tdpa)
    };
    let mut scenes: Vec<Box<dyn Scene>> = vec![
        Box::new(Wall1d::new(&Wall1dParams::paper(Wall1dMethod::Conventional)).unwrap()),
        Box::new(Wall1d::new(&impedance).unwrap()),
        Box::new(WallFollow::new(&short_wall_follow(Method::Wtdr)).unwrap()),
        Box::new(WallFollow::new(&short_wall_follow(Method::Conventional)).unwrap()),
    ];
    for s in scenes.iter_mut() {
        let before = s.snapshot();
        let first = record(s.as_mut(), 0.6, 1);
        s.reset();
        assert_eq!(s.time(), 0.0);
        assert_eq!(s.snapshot(), before, "{}", s.name());
        let second = record(s.as_mut(), 0.6, 1);
        assert!(same_bits(&first, &second), "{}", s.name());
    }
}

/// A live change of `b` keeps the plant where it is and gives the force that the core's own
/// step computes from the surviving state under the new configuration: no jump that the core
/// would not make.
#[test]
fn live_retune_of_b_continues_from_the_state() {
    let p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    let mut s = Wall1d::new(&p).unwrap();
    for _ in 0..700 {
        s.step_sample();
    }
    let (x, v, t) = (s.position(), s.velocity(), s.time());
    let mut state = *s.controller_state();
    let mut q = p;
    q.controller.wave_impedance = 50.0;
    assert_eq!(s.set_params(&q), Ok(Retune::Live));
    assert_eq!((s.position(), s.velocity(), s.time()), (x, v, t));
    // The same sample through the core, by hand.
    let config = Config::new(Method::Wtdr, &q.controller).unwrap();
    let cmd = config.step(
        &mut state,
        &Sample {
            counts: [s.counts(x), 0],
            hand: [3.0, 0.0],
        },
    );
    let out = s.step_sample();
    assert_eq!(out.x, x);
    assert_eq!(out.f, cmd.output[0] as f64);
    assert_eq!(*s.controller_state(), state);
    // A change of method is not live: the run restarts under the new parameters.
    let conventional = Wall1dParams {
        method: Wall1dMethod::Conventional,
        ..q
    };
    assert_eq!(s.set_params(&conventional), Ok(Retune::Reset));
    assert_eq!(s.time(), 0.0);
    let fresh = record(&mut Wall1d::new(&conventional).unwrap(), 0.2, 1);
    assert!(same_bits(&record(&mut s, 0.2, 1), &fresh));
}

/// `wall_follow` retunes the wall stiffness live (time and state go on) and restarts on a new
/// estimator.
#[test]
fn wall_follow_retunes_live_or_restarts() {
    let p = short_wall_follow(Method::Wtdr);
    let mut s = WallFollow::new(&p).unwrap();
    record(&mut s, 0.3, 1);
    let (t, handle) = (Scene::time(&s), s.handle());
    let stiffer = WallFollowParams {
        stiffness: 20_000.0,
        ..p
    };
    assert_eq!(s.set_params(&stiffer), Ok(Retune::Live));
    assert_eq!((Scene::time(&s), s.handle()), (t, handle));
    let tustin = WallFollowParams {
        estimator: wtdr_core::velocity::Estimator::Tustin,
        ..stiffer
    };
    assert_eq!(s.set_params(&tustin), Ok(Retune::Reset));
    assert_eq!(Scene::time(&s), 0.0);
}

/// Refused parameters leave the running scene exactly as it was: the run goes on bit for bit
/// as an untouched copy of it.
#[test]
fn refused_params_leave_the_scene_unchanged() {
    let p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    let mut s = Wall1d::new(&p).unwrap();
    record(&mut s, 0.3, 1);
    let mut twin = s.clone();
    let bad = Wall1dParams { mass: -1.0, ..p };
    assert!(s.set_params(&bad).is_err());
    let mut bad_b = p;
    bad_b.controller.wave_impedance = f32::NAN;
    assert!(s.set_params(&bad_b).is_err());
    assert!(s.set_hand_force(Some(f64::INFINITY)).is_err());
    assert!(
        s.set_hand_target(Some(0.0)).is_err(),
        "constant-force hand has no set point"
    );
    assert!(same_bits(
        &record(&mut s, 0.3, 1),
        &record(&mut twin, 0.3, 1)
    ));

    let q = short_wall_follow(Method::Wtdr);
    let mut w = WallFollow::new(&q).unwrap();
    record(&mut w, 0.2, 1);
    let before = (Scene::time(&w), w.handle(), w.snapshot());
    let bad = WallFollowParams {
        grip_stiffness: -1.0,
        ..q
    };
    assert!(w.set_params(&bad).is_err());
    assert!(w.set_hand_target(Some(DVec2::new(f64::NAN, 0.0))).is_err());
    assert_eq!((Scene::time(&w), w.handle(), w.snapshot()), before);
    assert_eq!(w.params(), &q);
}

/// The impedance hand's set point moved mid-run: the device settles where the hand spring and
/// the wall spring balance for the new set point, `k_h s / (k_h + k)` (WTDR's steady state is
/// the spring k, eq. (21) at z = 1).
#[test]
fn wall1d_hand_target_moves_the_rest_position() {
    let (k_h, s0, s1) = (500.0, 0.01, 0.02);
    let p = Wall1dParams {
        hand: Hand::Impedance {
            mass: 0.1,
            damping: 5.0,
            stiffness: k_h,
            setpoint: s0,
        },
        ..Wall1dParams::paper(Wall1dMethod::Wtdr)
    };
    let mut s = Wall1d::new(&p).unwrap();
    record(&mut s, 3.0, 1);
    let k = 10_000.0;
    let rest = |s: f64| k_h * s / (k_h + k);
    assert!((s.position() - rest(s0)).abs() < 0.01 * rest(s0));
    s.set_hand_target(Some(s1)).unwrap();
    record(&mut s, 3.0, 1);
    assert!(
        (s.position() - rest(s1)).abs() < 0.01 * rest(s1),
        "{} vs {}",
        s.position(),
        rest(s1)
    );
    // The constant-force hand takes a new force: rest at f/k.
    let mut c = Wall1d::new(&Wall1dParams::paper(Wall1dMethod::Wtdr)).unwrap();
    c.set_hand_force(Some(6.0)).unwrap();
    record(&mut c, 3.0, 1);
    assert!((c.position() - 6.0 / k).abs() < 0.01 * 6.0 / k);
}

/// The hand of `wall_follow` set to hold the handle where it is, with the wall out of reach and
/// the brakes released: nothing pushes the arm (rest is an equilibrium), so it stays put; set to
/// a point 1 cm along +x, the handle moves toward it.
#[test]
fn wall_follow_hand_target_holds_and_pulls() {
    let p = WallFollowParams {
        method: Method::Conventional,
        wall_y: 0.26,
        duration: 1.0,
        ..WallFollowParams::default()
    };
    let mut s = WallFollow::new(&p).unwrap();
    let start = s.handle();
    s.set_hand_target(Some(start)).unwrap();
    record(&mut s, 0.3, 1);
    assert!((s.handle() - start).length() < 1e-12, "{:?}", s.handle());
    let target = start + DVec2::new(0.01, 0.0);
    s.set_hand_target(Some(target)).unwrap();
    record(&mut s, 0.5, 1);
    let moved = s.handle() - start;
    assert!(moved.x > 0.005 && moved.y.abs() < 0.002, "{moved:?}");
    // `reset` keeps the input set on the scene.
    s.reset();
    record(&mut s, 0.5, 1);
    assert!((s.handle() - start).x > 0.005);
}

/// Each snapshot repeats its row: the same values under the names the columns give them.
#[test]
fn snapshots_repeat_the_row() {
    let p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    let mut s = Wall1d::new(&p).unwrap();
    let cols = s.columns();
    let mut row = vec![0.0; cols.len()];
    for _ in 0..300 {
        let t = s.time();
        s.step(&mut row);
        let Snapshot::Wall1d(snap) = s.snapshot() else {
            panic!("wall1d snapshot")
        };
        let get = |n: &str| row[cols.iter().position(|c| *c == n).unwrap()];
        assert_eq!(snap.t, t);
        for (name, value) in [
            ("x", snap.x),
            ("xdot", snap.xdot),
            ("f", snap.f),
            ("u", snap.u),
            ("v", snap.v),
            ("energy", snap.energy),
            ("x_env", snap.x_env),
            ("xdot_est", snap.xdot_est),
            ("f_hand", snap.f_hand),
            ("status", snap.status.0 as f64),
        ] {
            assert_eq!(get(name).to_bits(), value.to_bits(), "{name}");
        }
    }

    let mut w = WallFollow::new(&short_wall_follow(Method::Conventional)).unwrap();
    let cols = w.columns();
    let mut row = vec![0.0; cols.len()];
    let mut seen = [false; 3];
    for _ in 0..600 {
        w.step(&mut row);
        let Snapshot::WallFollow(snap) = w.snapshot() else {
            panic!("wall_follow snapshot")
        };
        let get = |n: &str| row[cols.iter().position(|c| *c == n).unwrap()];
        assert_eq!(snap.handle, DVec2::new(get("x"), get("y")));
        assert_eq!(snap.penetration, get("penetration"));
        assert_eq!(snap.currents, [get("current1"), get("current2")]);
        assert_eq!(snap.energy, get("energy"));
        assert_eq!(
            snap.displayed_force,
            DVec2::new(get("fx_displayed"), get("fy_displayed"))
        );
        // The elbow is one link length from the base and from the handle.
        assert!((snap.elbow.length() - 0.15).abs() < 1e-12);
        assert!(((snap.handle - snap.elbow).length() - 0.15).abs() < 1e-12);
        for (b, i) in snap.brakes.iter().zip(snap.currents) {
            assert_eq!(*b == BrakeState::Released, i == 0.0);
            seen[*b as usize] = true;
        }
    }
    assert!(seen[BrakeState::Released as usize] && seen[BrakeState::Holding as usize]);
}

/// The history keeps the newest `capacity` rows, oldest first.
#[test]
fn history_keeps_the_newest_rows_in_order() {
    let mut h = History::new(&["a", "b"], 4).unwrap();
    assert!(h.latest().is_none() && h.is_empty());
    for i in 0..10 {
        let t = i as f64;
        h.push(t, &[10.0 * t, -t]);
    }
    assert_eq!((h.len(), h.capacity()), (4, 4));
    let a: Vec<(f64, f64)> = h.column("a").unwrap().collect();
    assert_eq!(a, [(6.0, 60.0), (7.0, 70.0), (8.0, 80.0), (9.0, 90.0)]);
    let b: Vec<f64> = h.column("b").unwrap().map(|(_, v)| v).collect();
    assert_eq!(b, [-6.0, -7.0, -8.0, -9.0]);
    assert_eq!(h.latest(), Some((9.0, &[90.0, -9.0][..])));
    assert!(h.column("c").is_none());
    // A short row is padded with NaN, never shifted.
    h.push(10.0, &[1.0]);
    assert!(h.latest().unwrap().1[1].is_nan());
    h.clear();
    assert_eq!((h.len(), h.capacity()), (0, 4));
    assert!(History::new(&["a"], 0).is_err());
}

fn small_grid() -> Grid {
    Grid {
        base: Wall1dParams::paper(Wall1dMethod::Wtdr),
        x: GridAxis {
            param: SweepParam::ImpedanceRatio,
            lo: 0.2,
            hi: 2.0,
            n: 4,
            log: true,
        },
        y: GridAxis {
            param: SweepParam::Mass,
            lo: 0.01,
            hi: 1.0,
            n: 3,
            log: true,
        },
        duration: 0.4,
    }
}

/// The same cells, whether run on every core, serially in bounded slices, or by the old
/// progress form.
#[test]
fn serial_and_parallel_sweeps_give_identical_cells() {
    let grid = small_grid();
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let parallel = grid
        .run_with(
            &|u| {
                calls.fetch_add(1, Ordering::Relaxed);
                assert_eq!(u.progress.total, 12);
                assert!(u.progress.done >= 1 && u.progress.done <= 12);
                let (i, j) = grid.coordinates(u.index);
                assert_eq!(u.cell.x, grid.x.value(i));
                assert_eq!(u.cell.y, grid.y.value(j));
            },
            &AtomicBool::new(false),
        )
        .unwrap();
    assert!(parallel.complete);
    assert_eq!(calls.load(Ordering::Relaxed), 12);
    let mut job = grid.job().unwrap();
    let mut seen = Vec::new();
    while !job.is_done() {
        let p = job.step(5, &mut |u| seen.push(u.index)).unwrap();
        assert!(p.done <= 12 && p.total == 12);
    }
    assert_eq!(seen, (0..12).collect::<Vec<_>>());
    let serial = job.finish();
    // Debug text compares NaN fields as equal, which `==` would not.
    assert_eq!(
        format!("{:?}", serial.cells),
        format!("{:?}", parallel.cells)
    );
    let old = grid.run(&|| ()).unwrap();
    let flat: Vec<_> = old.cells.iter().flatten().map(|c| Some(*c)).collect();
    assert_eq!(format!("{flat:?}"), format!("{:?}", parallel.cells));

    let wf = WallFollowSweep {
        points: vec![
            ("a", 0.0, short_wall_follow(Method::Wtdr)),
            (
                "b",
                1.0,
                WallFollowParams {
                    brake_lag: 0.02,
                    ..short_wall_follow(Method::Wtdr)
                },
            ),
        ],
    };
    let par = wf.run_with(&|_| (), &AtomicBool::new(false)).unwrap();
    let mut job = wf.clone().job();
    job.step(usize::MAX, &mut |_| ()).unwrap();
    assert_eq!(format!("{:?}", job.finish()), format!("{par:?}"));
}

/// Setting the cancel flag from the first finished cell stops the sweep: it returns the cells
/// that finished, each equal to the same cell of a full run, and says it is incomplete. The grid
/// has far more cells than the lanes of every worker hold at once, so most have not started
/// when the flag is set.
#[test]
fn cancel_stops_a_sweep_and_keeps_the_cells_done() {
    let mut grid = small_grid();
    (grid.x.n, grid.y.n) = (20, 20);
    let cancel = AtomicBool::new(false);
    let r = grid
        .run_with(&|_| cancel.store(true, Ordering::Relaxed), &cancel)
        .unwrap();
    assert!(!r.complete);
    let done = r.cells.iter().filter(|c| c.is_some()).count();
    assert!(done >= 1 && done < grid.len(), "{done}");
    for (index, c) in r.cells.iter().enumerate() {
        if let Some(c) = c {
            let full = grid.run_cell(index).unwrap();
            assert_eq!(format!("{c:?}"), format!("{full:?}"));
        }
    }
    assert!(r.into_result().is_none());
    // Cancelled before it starts: nothing runs.
    let none = sweep::run(&grid, &|_| panic!("no cell runs"), &AtomicBool::new(true)).unwrap();
    assert_eq!(none.done(), 0);
}

/// The presets are the scenes the figures run: fig. 9b is fig. 9a with a 10 ms delay and the
/// wall-following figures are the default scene with each method.
#[test]
fn presets_are_the_figure_scenes() {
    let names: Vec<_> = presets::all().iter().map(|p| p.name).collect();
    for n in ["fig5", "fig9a", "fig9b", "fig12", "fig14"] {
        assert!(names.contains(&n), "{n}");
        assert_eq!(presets::by_name(n).unwrap().name, n);
    }
    let a = *presets::fig9a().wall1d().unwrap();
    let mut b = *presets::fig9b().wall1d().unwrap();
    assert_eq!(b.controller.delay, 0.01);
    b.controller.delay = 0.0;
    assert_eq!(a, b);
    assert_eq!(a, Wall1dParams::default());
    for (preset, method) in [
        (presets::fig12(), Method::Conventional),
        (presets::fig14(), Method::Wtdr),
    ] {
        let p = preset.wall_follow().unwrap();
        assert_eq!(
            *p,
            WallFollowParams {
                method,
                ..WallFollowParams::default()
            }
        );
        assert_eq!(preset.duration, p.duration);
    }
    for p in presets::all() {
        assert!(p.build().is_ok(), "{}", p.name);
    }
}

#[test]
fn full_history_keeps_the_newest_rows_in_order_and_finds_a_time() {
    let mut h = History::new(&["v"], 3).unwrap();
    for k in 0..5 {
        h.push(k as f64, &[10.0 * k as f64]);
    }
    assert_eq!(h.len(), 3);
    let times: Vec<f64> = (0..3).map(|i| h.row(i).unwrap()[0]).collect();
    assert_eq!(times, [2.0, 3.0, 4.0]);
    assert!(h.row(3).is_none());
    assert_eq!(h.latest(), Some((4.0, &[40.0][..])));
    assert_eq!(h.first_at_or_after(3.0), 1);
}

#[test]
fn decimated_history_points_end_at_the_newest_row() {
    let mut h = History::new(&["v"], 100).unwrap();
    for k in 0..100 {
        h.push(k as f64, &[k as f64]);
    }
    let p = h.points(0, 0, 7);
    assert!(p.len() <= 9);
    assert_eq!(*p.last().unwrap(), [99.0, 99.0]);
    assert_eq!(p[0], [0.0, 0.0]);
}
