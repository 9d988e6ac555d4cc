//! The batched sweep (cells as SIMD lanes, `device_sim::batch`) against the scalar run of each
//! cell (`Grid::run_cell`, the reference): IEEE 754 makes `+ − × ÷` and `√` correctly rounded
//! (IEEE 754-2019 §5.4.1), so the same operations on the same operands in the same order give
//! the same bits in a lane as in a scalar register. Every judged statistic, the verdict and the
//! spectral radius of random cells of every method must therefore agree bit for bit.

use device_sim::batch::applies;
use device_sim::lanes;
use device_sim::stability::{Cell, Grid, GridAxis, SweepParam};
use device_sim::sweep::{self, Cells, Feed};
use device_sim::wall1d::{Wall1dMethod, Wall1dParams};
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

/// xorshift64* (Vigna 2016): a fixed seed gives the same cells on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo * (hi / lo).powf(self.next())
    }
}

fn bits(c: &Cell) -> Vec<u64> {
    let s = &c.stats;
    vec![
        c.x.to_bits(),
        c.y.to_bits(),
        c.sim_stable as u64,
        c.radius.map_or(u64::MAX, f64::to_bits),
        s.amplitude_2.to_bits(),
        s.amplitude_4.to_bits(),
        s.generated_2.to_bits(),
        s.generated_4.to_bits(),
        s.min_energy.to_bits(),
        s.max_penetration.to_bits(),
        s.finite as u64,
        s.energy_scale.to_bits(),
        s.amplitude_floor.to_bits(),
        s.left_wall_late as u64,
    ]
}

/// A random grid of `method`: two random axes over random ranges, random base `b`, `B` and
/// delay, 6 × 5 cells (more cells than one worker's 16 lanes, so its lanes are refilled as cells
/// finish).
fn random_grid(rng: &mut Rng, method: Wall1dMethod) -> Grid {
    let mut base = Wall1dParams::paper(method);
    base.controller.wave_impedance = rng.between(2.0, 200.0) as f32;
    if rng.next() < 0.3 {
        base.controller.wall_damping = rng.between(0.1, 10.0) as f32;
    }
    if method == Wall1dMethod::Wtdr && rng.next() < 0.3 {
        base.controller.delay = 3e-3;
    }
    let params = [
        (SweepParam::ImpedanceRatio, 0.05, 30.0),
        (SweepParam::DampingRatio, 0.01, 3.0),
        (SweepParam::Mass, 1e-3, 10.0),
        (SweepParam::Stiffness, 500.0, 50_000.0),
    ];
    let a = (rng.next() * 4.0) as usize % 4;
    let b = (a + 1 + (rng.next() * 3.0) as usize % 3) % 4;
    let axis = |rng: &mut Rng, (param, lo, hi): (SweepParam, f64, f64), n| {
        let l = rng.between(lo, hi);
        GridAxis {
            param,
            lo: l,
            hi: rng.between(l, hi * 1.01),
            n,
            log: true,
        }
    };
    Grid {
        base,
        x: axis(rng, params[a], 6),
        y: axis(rng, params[b], 5),
        duration: rng.between(0.05, 0.4),
    }
}

/// Held by the tests that choose between the x86-64-v3 and the portable code
/// ([`lanes::set_portable`], a switch of the whole process).
static CODE_PATH: Mutex<()> = Mutex::new(());

/// Every cell both ways, batched: in the code compiled for x86-64-v3 (where this processor
/// has it; the test says which it ran) and in the portable build's code.
#[test]
fn batched_cells_are_their_scalar_runs_bit_for_bit() {
    let _serial = CODE_PATH.lock().unwrap_or_else(|e| e.into_inner());
    lanes::set_portable(false);
    eprintln!("second compilation runs here: {}", lanes::runs_wide());
    let mut rng = Rng(0x0005_eed1_a4e5_u64);
    for method in Wall1dMethod::ALL {
        for _ in 0..6 {
            let grid = random_grid(&mut rng, method);
            assert!(applies(&grid), "{grid:?}");
            for portable in [false, true] {
                lanes::set_portable(portable);
                let batched = sweep::run(&grid, &|_| (), &AtomicBool::new(false)).unwrap();
                assert!(batched.complete);
                // One worker alone as well: every core's worker of the sweep may hold only a
                // few of the cells, but this one takes all of them into its lanes in turn,
                // refilling a lane while the others run.
                let mut alone: Vec<Option<Cell>> = (0..grid.cell_count()).map(|_| None).collect();
                let cancel = AtomicBool::new(false);
                let feed = Feed::new(0..grid.cell_count(), &cancel);
                let ran = grid.run_batch(&feed, &mut |i, c| alone[i] = Some(c));
                assert!(matches!(ran, Some(Ok(()))));
                for (index, (cell, one)) in batched.cells.iter().zip(&alone).enumerate() {
                    let scalar = grid.run_cell(index).unwrap();
                    let name = method.name();
                    for cell in [cell, one] {
                        let cell = cell.as_ref().unwrap();
                        assert_eq!(bits(cell), bits(&scalar), "{name} cell {index} {portable}");
                    }
                }
            }
            lanes::set_portable(false);
        }
    }
}

/// The workers of a batched sweep share one feed of cells: each cell is reported exactly once,
/// and the progress it carries counts every report, 1 to the number of cells.
#[test]
fn a_batched_sweep_reports_each_cell_once() {
    let mut rng = Rng(0x00fe_ed0c_e115_u64);
    let grid = random_grid(&mut rng, Wall1dMethod::Wtdr);
    let seen = Mutex::new(Vec::new());
    let swept = sweep::run(
        &grid,
        &|u| seen.lock().unwrap().push((u.index, u.progress)),
        &AtomicBool::new(false),
    )
    .unwrap();
    assert!(swept.complete);
    let mut seen = seen.into_inner().unwrap();
    let total = grid.cell_count();
    assert!(seen.iter().all(|(_, p)| p.total == total));
    let mut counts: Vec<usize> = seen.iter().map(|(_, p)| p.done).collect();
    counts.sort_unstable();
    assert_eq!(counts, (1..=total).collect::<Vec<_>>());
    seen.sort_unstable_by_key(|(i, _)| *i);
    let indices: Vec<usize> = seen.iter().map(|(i, _)| *i).collect();
    assert_eq!(indices, (0..total).collect::<Vec<_>>());
}

#[test]
fn a_period_axis_with_a_delay_runs_cell_by_cell_and_gives_the_same_cells() {
    // The delay in samples differs from cell to cell, so the cells cannot share lanes.
    let mut base = Wall1dParams::paper(Wall1dMethod::Wtdr);
    base.controller.delay = 4e-3;
    let grid = Grid {
        base,
        x: GridAxis {
            param: SweepParam::Period,
            lo: 1e-3,
            hi: 2e-3,
            n: 2,
            log: false,
        },
        y: GridAxis {
            param: SweepParam::ImpedanceRatio,
            lo: 1.0,
            hi: 4.0,
            n: 2,
            log: false,
        },
        duration: 0.1,
    };
    assert!(!applies(&grid));
    let swept = sweep::run(&grid, &|_| (), &AtomicBool::new(false)).unwrap();
    let reference = sweep::run_scalar(&grid, &|_| (), &AtomicBool::new(false)).unwrap();
    assert_eq!(swept.cells.len(), grid.cell_count());
    for (a, b) in swept.cells.iter().zip(&reference.cells) {
        assert_eq!(bits(a.as_ref().unwrap()), bits(b.as_ref().unwrap()));
    }
}

#[test]
fn a_cancelled_batched_sweep_keeps_what_finished() {
    let grid = Grid {
        base: Wall1dParams::paper(Wall1dMethod::Wtdr),
        x: GridAxis {
            param: SweepParam::ImpedanceRatio,
            lo: 0.1,
            hi: 10.0,
            n: 20,
            log: true,
        },
        y: GridAxis {
            param: SweepParam::Mass,
            lo: 0.1,
            hi: 10.0,
            n: 20,
            log: true,
        },
        duration: 1.0,
    };
    let cancel = AtomicBool::new(true);
    let swept = sweep::run(&grid, &|_| (), &cancel).unwrap();
    assert!(!swept.complete);
    assert_eq!(swept.done(), 0);
}

/// The spectral radius a sweep reports (`closed_loop_radius`, whose squarings run as code
/// compiled for x86-64-v3 where the processor has it) is, bit for bit, the radius of the same state
/// matrix by the portable build's code, called here directly: both do the same correctly
/// rounded IEEE products and sums in the same order (IEEE 754-2019 §5.4.1), and no
/// multiply-add is fused in either. The cells are random WTDR and conventional cells, with and
/// without a delay (state dimensions 4 to 14).
#[test]
fn the_radius_is_the_same_bits_on_every_instruction_set() {
    use device_sim::stability::{closed_loop_radius, ClosedLoop};
    let _serial = CODE_PATH.lock().unwrap_or_else(|e| e.into_inner());
    lanes::set_portable(false);
    use wtdr_core::analysis::PROBE_CAPACITY;
    use wtdr_core::passivity::probe;
    let mut rng = Rng(0x7ad1_05e5_u64);
    let mut compared = 0;
    for method in [Wall1dMethod::Wtdr, Wall1dMethod::Conventional] {
        for _ in 0..40 {
            let grid = random_grid(&mut rng, method);
            let p = grid.params_at(grid.x.value(0), grid.y.value(0));
            let Some(mut cl) = ClosedLoop::new(&p).unwrap() else {
                continue;
            };
            // Any capacity gives the same bits (the squarings run on the matrix padded to the
            // size its dimension picks: `padding_changes_no_bit_of_the_radius`).
            let portable = probe::<{ PROBE_CAPACITY + 2 }>(&mut cl)
                .unwrap()
                .spectral_radius();
            let reported = closed_loop_radius(&p).unwrap().unwrap();
            assert_eq!(reported.to_bits(), portable.to_bits(), "{p:?}");
            compared += 1;
        }
    }
    assert_eq!(compared, 80);
}
