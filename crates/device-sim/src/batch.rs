//! The batched engine of the `wall1d` stability maps: [`LANES`] cells of a [`Grid`] stepped
//! together as the lanes of SIMD vectors ([`crate::lanes`]), through the very renderer,
//! output stage, plant map and growth bookkeeping that a scalar run calls, instantiated for
//! lanes instead of `f32`/`f64`.
//!
//! A cell that faults, goes non-finite or reaches its last sample finishes, and its lane is
//! refilled with the next cell of the sweep's [`Feed`], which the workers share: the lanes stay
//! full until the whole sweep runs out. Two lane groups are stepped in turn, so that the core
//! overlaps their independent chains of dependent operations. Every constant of a cell is
//! computed once, by the scalar constructors that validate it ([`Wall1d::parts`],
//! [`Config::new`], [`Zoh::new`]), and put in its lane; a lane then does the scalar run's
//! arithmetic in the same order with IEEE operations, so each cell is bit for bit its scalar
//! run ([`Cells::run_cell`](crate::sweep::Cells::run_cell) of the [`Grid`]). Memory is that of
//! one scalar run per lane: no traces.
//!
//! Applies to a grid whose hand is a constant force and whose cells share the controller's
//! method, estimator, integrator and delay in samples (any grid without a delay, or without a
//! period axis); [`applies`] says so, and the sweep runs other grids cell by cell.

use crate::lanes::{counts, widen, widest, F32x8, F64x8, M32x8, M64x8, Widest, LANES};
use crate::plant::{PlantEnergy, Zoh};
use crate::stability::{
    closed_loop_radius, judge, Cell, Grid, Growth, GrowthRun, Observed, RunAt, SweepParam, Windows,
};
use crate::sweep::Feed;
use crate::wall1d::{encoder_scaled, Hand, Wall1d, Wall1dParams};
use wtdr_core::controller::{axis_position, output_stage, Config};
use wtdr_core::renderer::{Renderer, RendererState};
use wtdr_core::{Error, Lane, Mask};

/// Whether the batched engine runs `grid` (see the module doc).
pub fn applies(grid: &Grid) -> bool {
    let period_axis = grid.x.param == SweepParam::Period || grid.y.param == SweepParam::Period;
    matches!(grid.base.hand, Hand::Force(_)) && !(period_axis && grid.base.controller.delay != 0.0)
}

/// One cell's validated scalar pieces.
#[derive(Clone, Copy, Debug)]
struct Setup {
    index: usize,
    x: f64,
    y: f64,
    params: Wall1dParams,
    config: Config,
    zoh: Zoh,
    run: GrowthRun,
}

impl Setup {
    fn new(grid: &Grid, index: usize) -> Result<Self, Error> {
        let (i, j) = grid.coordinates(index);
        let (x, y) = (grid.x.value(i), grid.y.value(j));
        let params = grid.params_at(x, y);
        // The scene validates the cell and builds its controller and its plant's map.
        let (config, plant) = Wall1d::parts(&params)?;
        let zoh = *plant.zoh();
        Ok(Self {
            index,
            x,
            y,
            params,
            config,
            zoh,
            run: GrowthRun::of(&params, grid.duration),
        })
    }

    fn axis(&self) -> (f32, f32) {
        // `Wall1d::parts` refused any device but the 1-DOF axis.
        self.config.one_dof_axis().unwrap_or((f32::NAN, f32::NAN))
    }
}

/// The constants of the lanes, gathered from their cells' [`Setup`]s.
struct Constants {
    renderer: Renderer<F32x8>,
    metres_per_count: F32x8,
    position_limit: F32x8,
    force_limit: F32x8,
    counts_per_metre: F64x8,
    zoh: Zoh<F64x8>,
    held: F64x8,
    steps: F64x8,
    run: RunAt<F64x8>,
}

impl Constants {
    fn of(lanes: &[Setup; LANES]) -> Option<Self> {
        Some(Self {
            renderer: Renderer::from_lanes(|l| *lanes[l].config.renderer())?,
            metres_per_count: F32x8::from_fn(|l| lanes[l].axis().0),
            position_limit: F32x8::from_fn(|l| lanes[l].axis().1),
            force_limit: F32x8::from_fn(|l| lanes[l].params.controller.force_limit),
            counts_per_metre: F64x8::from_fn(|l| lanes[l].params.counts_per_metre() as f64),
            zoh: Zoh::from_lanes(|l| lanes[l].zoh),
            held: F64x8::from_fn(|l| lanes[l].params.hand.held_force()),
            steps: F64x8::from_fn(|l| lanes[l].run.steps as f64),
            run: RunAt::from_lanes(F64x8::ZERO, |l| lanes[l].run),
        })
    }
}

/// Lane groups stepped in turn: independent chains of operations that the core overlaps.
const GROUPS: usize = 2;

/// One vector of lanes in flight: their cells, constants and state.
struct Group {
    lanes: [Setup; LANES],
    active: [bool; LANES],
    active_bits: u32,
    /// Lanes whose cell ended in the last sample (all at the start: every lane is empty).
    finished: u32,
    k: Constants,
    render: RendererState<F32x8>,
    x: F64x8,
    v: F64x8,
    energy: PlantEnergy<F64x8>,
    growth: Growth<F64x8>,
    /// Where the lanes' runs stood at the last [`Group::retime`] (`at.i` is brought up to
    /// date there and at a refill, not each sample: [`Growth::add`] does not read it).
    at: RunAt<F64x8>,
    /// The windows of the samples from `at`, until the next quarter starts in some lane.
    windows: Windows<M64x8>,
    /// Samples until then.
    until: u32,
    /// `until` when `at` was last brought up to date.
    until_at: u32,
}

/// Where the groups of one worker take their cells from: the grid's cells in the sweep's feed,
/// after the cell that built the groups.
struct Source<'a> {
    grid: &'a Grid,
    feed: &'a Feed<'a>,
    /// The cell taken to build the groups, the first to run.
    first: Option<Setup>,
}

impl Source<'_> {
    /// The next cell to run, or `None` once the feed is done.
    fn next(&mut self) -> Option<Result<Setup, Error>> {
        if let Some(s) = self.first.take() {
            return Some(Ok(s));
        }
        self.feed.next().map(|index| Setup::new(self.grid, index))
    }
}

impl Group {
    fn new(first: Setup) -> Option<Self> {
        let lanes = [first; LANES];
        let k = Constants::of(&lanes)?;
        Some(Self {
            lanes,
            active: [false; LANES],
            active_bits: 0,
            finished: u32::MAX,
            render: k.renderer.new_state(),
            x: F64x8::ZERO,
            v: F64x8::ZERO,
            energy: PlantEnergy::default(),
            growth: Growth::new(),
            at: k.run,
            windows: k.run.windows(),
            until: 0,
            until_at: 0,
            k,
        })
    }

    /// Reports the cells that finished and refills their lanes from `source`. `None` when the
    /// new cells cannot share the lanes.
    fn refill(
        &mut self,
        source: &mut Source<'_>,
        done: &mut dyn FnMut(usize, Cell),
    ) -> Option<Result<(), Error>> {
        self.catch_up();
        let mut refill = 0u32;
        for l in 0..LANES {
            if self.finished >> l & 1 == 0 {
                continue;
            }
            if self.active[l] {
                let s = &self.lanes[l];
                let stats = self.growth.lane(l).stats(&s.params);
                let radius = match closed_loop_radius(&s.params) {
                    Ok(r) => r,
                    Err(e) => return Some(Err(e)),
                };
                let cell = Cell {
                    x: s.x,
                    y: s.y,
                    sim_stable: judge(&stats),
                    radius,
                    stats,
                };
                done(s.index, cell);
                self.active[l] = false;
            }
            match source.next() {
                Some(Ok(s)) => {
                    self.lanes[l] = s;
                    self.active[l] = true;
                    refill |= 1 << l;
                }
                Some(Err(e)) => return Some(Err(e)),
                None => {}
            }
        }
        self.finished = 0;
        self.active_bits = (0..LANES).filter(|&l| self.active[l]).map(|l| 1 << l).sum();
        if refill != 0 {
            // An idle lane runs a copy of an active one, so its constants stay valid.
            if let Some(a) = (0..LANES).find(|&l| self.active[l]) {
                for l in 0..LANES {
                    if !self.active[l] {
                        self.lanes[l] = self.lanes[a];
                    }
                }
            }
            self.k = Constants::of(&self.lanes)?;
            let m = M64x8::from_bits(refill);
            self.render.reset_where(M32x8::from_bits(refill));
            let lanes = &self.lanes;
            self.x = F64x8::select(m, F64x8::from_fn(|l| lanes[l].params.x0), self.x);
            self.v = F64x8::select(m, F64x8::from_fn(|l| lanes[l].params.xdot0), self.v);
            self.energy.reset_where(m);
            self.growth.restart_where(m);
            self.at = RunAt {
                i: F64x8::select(m, F64x8::ZERO, self.at.i),
                ..self.k.run
            };
            self.retime();
        }
        Some(Ok(()))
    }

    /// The windows of the next samples, the lanes whose run ended, and how many samples
    /// until either changes: the next quarter's first sample, or the last sample, in any lane.
    fn retime(&mut self) {
        self.catch_up();
        self.windows = self.at.windows();
        let ended = !self.at.i.less(self.k.steps);
        self.finished |= ended.bits() & self.active_bits;
        // The nearest boundary ahead of any lane (whole numbers, so every difference is exact).
        let at = &self.at;
        let never = F64x8::splat(f64::INFINITY);
        let ahead = [at.q, at.q2, at.q4, self.k.steps]
            .into_iter()
            .fold(never, |ahead, b| {
                let d = b - at.i;
                ahead.min(F64x8::select(d.greater(F64x8::ZERO), d, never))
            })
            .0
            .to_array()
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        // Whole numbers below 2^32 (a run's samples are counted in `usize`, exact in f64).
        self.until = if ahead < u32::MAX as f64 {
            ahead as u32
        } else {
            u32::MAX
        };
        self.until_at = self.until;
    }

    /// Advances `at.i` by the samples run since it was last brought up to date. The counts are
    /// whole numbers below 2^53, so one addition gives the bits of as many additions of one.
    fn catch_up(&mut self) {
        let ran = self.until_at - self.until;
        self.at.i = self.at.i + F64x8::splat(f64::from(ran));
        self.until_at = self.until;
    }

    /// One sample of every lane: encoder, controller, held force, exact plant, judge.
    #[inline(always)]
    fn step(&mut self, hand: &Hand) {
        let k = &self.k;
        let x = self.x;
        let counts = counts(encoder_scaled(x, k.counts_per_metre));
        let (position, in_range) = axis_position(counts, k.metres_per_count, k.position_limit);
        let r = k.renderer.render(&mut self.render, position);
        let out = output_stage(r.force, k.force_limit);
        let fault = !in_range | out.fault;
        let f = widen(F32x8::select(fault, F32x8::ZERO, out.force));
        let observed = Observed {
            x,
            xdot: self.v,
            f,
            energy: self.energy.value(),
            fault: fault.widen(),
        };
        let (x1, v1) = k.zoh.advance(x, self.v, k.held - f);
        self.energy.add(f, x1 - x);
        self.x = x1;
        self.v = v1;
        let bad = self.growth.add(hand, &self.at, self.windows, &observed);
        self.until = self.until.saturating_sub(1);
        if self.until == 0 {
            self.retime();
        }
        if bad.any() {
            self.finished |= bad.bits() & self.active_bits;
        }
    }
}

/// Runs cells of `grid` taken from `feed` in lanes, calling `done` with each cell as it
/// finishes, until the feed runs dry and the lanes empty. `None`, having taken no cell, when the
/// grid's cells cannot share lanes ([`applies`]; the caller runs them one by one). Once the feed
/// stops (cancel, or another worker failed) the cells in flight are dropped.
pub(crate) fn run(
    grid: &Grid,
    feed: &Feed<'_>,
    done: &mut dyn FnMut(usize, Cell),
) -> Option<Result<(), Error>> {
    if !applies(grid) {
        return None;
    }
    let hand = grid.base.hand;
    let Some(first) = feed.next() else {
        return Some(Ok(()));
    };
    let first = match Setup::new(grid, first) {
        Ok(s) => s,
        Err(e) => return Some(Err(e)),
    };
    let mut source = Source {
        grid,
        feed,
        first: Some(first),
    };
    // `Constants::of` refuses lanes that differ in method, estimator, integrator or delay in
    // samples; `applies` rules that out for the cells of one grid, so neither this `?` nor
    // the refill's returns `None` once cells are taken.
    let mut groups: [Group; GROUPS] = [Group::new(first)?, Group::new(first)?];
    loop {
        for g in &mut groups {
            if g.finished != 0 {
                if let Err(e) = g.refill(&mut source, done)? {
                    return Some(Err(e));
                }
            }
        }
        if groups.iter().all(|g| g.active_bits == 0) || feed.stopped() {
            return Some(Ok(()));
        }
        widest(Samples {
            groups: &mut groups,
            hand: &hand,
        });
    }
}

/// Samples of the groups in turn, until a lane's cell finishes (its lane is then refilled) or
/// [`Samples::MAX`] samples have run (whether the feed has stopped is then read): [`widest`]'s
/// work.
struct Samples<'a> {
    groups: &'a mut [Group; GROUPS],
    hand: &'a Hand,
}

impl Samples<'_> {
    const MAX: u32 = 1024;
}

impl Widest for Samples<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        for _ in 0..Self::MAX {
            for g in self.groups.iter_mut() {
                if g.active_bits != 0 {
                    g.step(self.hand);
                }
            }
            if self.groups.iter().any(|g| g.finished != 0) {
                return;
            }
        }
    }
}
