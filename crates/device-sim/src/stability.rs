//! Stability of `wall1d`, judged two ways: by simulation (one documented rule on amplitude and
//! energy growth), and, where the closed loop is linear, by the spectral radius of its state
//! matrix probed from the implemented step; plus the parallel parameter sweeps of the maps.
//!
//! Simulation rule ([`judge`]): each run starts in contact at the ideal rest position
//! `x* = f_h/k` with the velocity `xdot0 = ω x*/2`, `ω = √(k/m_d)` ([`perturbed_equilibrium`]), so an
//! ideal spring would oscillate between `x*/2` and `3x*/2` and never leave the wall. The run of
//! duration `D` is split in quarters; with `A(q)` the peak-to-peak excursion of `x` over quarter
//! `q`, and `G(q) = max(0, −min E_abs)` the energy generated so far (the minimum taken up to the
//! end of quarter `q`) by everything but the hand and the mass, `E_abs = W_hand − ΔKE` (the
//! hand's work minus the change of kinetic energy: what the wall and the physical dampers
//! absorbed), the run is **unstable** iff a value went non-finite or a sample faulted, or the
//! device left the wall during the last quarter (contact chatter: bounded, but not a stable
//! contact), or `A(4) > 1.05·A(2) + 10 counts` (the oscillation grows), or
//! `G(4) > 1.05·G(2) + 5 % of f_h²/(2k)` (energy keeps being generated between the second and the
//! last quarter). A non-growing oscillation in contact (a lossless wall) counts as stable; the
//! floors lie above the encoder's limit cycles. `E_abs` rather than the wall's energy `E` of
//! DESIGN.md: with physical damping the wall may keep generating energy that the damper absorbs.
//!
//! Spectral radius ([`closed_loop_radius`]): the plant's exact one-period map and the
//! controller's `f64` renderer with a bilateral wall form a linear system with the hand force as
//! input; `wtdr_core::passivity::probe` yields its state matrix, whose spectral radius `ρ` must be
//! `< 1` (within 1e-9; the closed loop has no integrator). TDPA is nonlinear: no radius.

use crate::lanes::{widest, Widest};
use crate::plant::Zoh;
use crate::sweep::{self, CellUpdate, SweepJob};
use crate::wall1d::{Hand, Wall1d, Wall1dMethod, Wall1dParams};
use std::sync::atomic::AtomicBool;
use wtdr_core::analysis::Linearised;
use wtdr_core::analysis::PROBE_CAPACITY;
use wtdr_core::passivity::{probe, LinearSampled, StateSpace};
use wtdr_core::renderer::Renderer;
use wtdr_core::Error;
use wtdr_core::{Lane, Mask};

/// Growth factor between the second and the last quarter that counts as growth.
pub const GROWTH: f64 = 1.05;
/// Amplitude floor of the growth test, encoder counts.
pub const AMPLITUDE_FLOOR_COUNTS: f64 = 10.0;
/// Energy floor of the growth test, as a fraction of the ideal stored energy `f_h²/(2k)`.
pub const ENERGY_FLOOR: f64 = 0.05;

/// What a stability run measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrowthStats {
    /// Peak-to-peak `x` over the second quarter, m.
    pub amplitude_2: f64,
    /// Peak-to-peak `x` over the last quarter, m.
    pub amplitude_4: f64,
    /// Energy generated up to the end of the second quarter, `max(0, −min E_abs)`, J.
    pub generated_2: f64,
    /// Energy generated up to the end of the run, J.
    pub generated_4: f64,
    /// Smallest stored energy of the run, J.
    pub min_energy: f64,
    /// Largest penetration of the run, m.
    pub max_penetration: f64,
    /// Every value stayed finite and no sample faulted.
    pub finite: bool,
    /// Energy scale `f_h²/(2k)` used by the floor, J.
    pub energy_scale: f64,
    /// Amplitude floor of the growth test, m.
    pub amplitude_floor: f64,
    /// The device was out of contact at some sample of the last quarter.
    pub left_wall_late: bool,
}

/// Sets the initial state of the stability runs: at rest position `x* = x_wall + f_h/k` with
/// velocity `ω x*/2`, `ω = √(k/m_d)` (see the module doc).
pub fn perturbed_equilibrium(p: &mut Wall1dParams) {
    let pen = p.ideal_penetration();
    let omega = (p.controller.stiffness as f64 / p.mass).sqrt();
    p.x0 = p.controller.wall_position as f64 + pen;
    p.xdot0 = 0.5 * omega * pen;
}

/// Runs `wall1d` for `duration` seconds and gathers [`GrowthStats`] without storing a table.
pub fn growth_stats(params: &Wall1dParams, duration: f64) -> Result<GrowthStats, Error> {
    let mut scene = Wall1d::new(params)?;
    let run = GrowthRun::of(params, duration);
    let mut growth = Growth::<f64>::new();
    for i in 0..run.steps {
        let o = scene.step_sample();
        let at = run.at(i as f64);
        let bad = growth.add(
            &params.hand,
            &at,
            at.windows(),
            &Observed {
                x: o.x,
                xdot: o.xdot,
                f: o.f,
                energy: o.energy,
                fault: o.status.is_fault(),
            },
        );
        if bad {
            break;
        }
    }
    Ok(growth.stats(params))
}

/// The constants of one stability run of [`growth_stats`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GrowthRun {
    /// Samples in the run (at least 4).
    pub steps: usize,
    /// Samples in a quarter.
    pub quarter: usize,
    /// Wall surface, m.
    pub wall: f64,
    /// Initial position and velocity.
    pub x0: f64,
    /// Initial velocity, m/s.
    pub xdot0: f64,
    /// Mass moving with the device (device and hand), kg.
    pub mass: f64,
}

impl GrowthRun {
    /// The run of validated `params` over `duration` seconds.
    pub fn of(params: &Wall1dParams, duration: f64) -> Self {
        let steps = crate::scene::steps_for(duration, params.controller.period as f64).max(4);
        Self {
            steps,
            quarter: steps / 4,
            wall: params.controller.wall_position as f64,
            x0: params.x0,
            xdot0: params.xdot0,
            mass: params.mass + params.hand.mass(),
        }
    }

    /// The lane view of the run at sample `i` (whole numbers are exact in `f64`).
    pub fn at<R: Lane<Scalar = f64>>(&self, i: R) -> RunAt<R> {
        RunAt::from_lanes(i, |_| *self)
    }
}

/// Where a sample of a run lies, and the run's constants, in lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RunAt<R> {
    /// Index of the sample.
    pub i: R,
    /// First sample of the second quarter.
    pub q: R,
    /// First sample of the third quarter.
    pub q2: R,
    /// First sample of the last quarter.
    pub q4: R,
    /// Wall surface, m.
    pub wall: R,
    /// Initial position, m.
    pub x0: R,
    /// The initial velocity squared, (m/s)².
    pub xdot0_sq: R,
    /// Half the moving mass, kg.
    pub half_mass: R,
}

impl<R: Lane<Scalar = f64>> RunAt<R> {
    /// Sample `i` of the runs `run(lane)`.
    pub fn from_lanes(i: R, run: impl Fn(usize) -> GrowthRun) -> Self {
        Self {
            i,
            q: R::from_fn(|l| run(l).quarter as f64),
            q2: R::from_fn(|l| (2 * run(l).quarter) as f64),
            q4: R::from_fn(|l| (run(l).steps - run(l).quarter) as f64),
            wall: R::from_fn(|l| run(l).wall),
            x0: R::from_fn(|l| run(l).x0),
            xdot0_sq: R::from_fn(|l| run(l).xdot0 * run(l).xdot0),
            half_mass: R::from_fn(|l| 0.5 * run(l).mass),
        }
    }

    /// The windows of the growth rule that sample `i` lies in: the second quarter, and the
    /// last. They change at the quarters' first samples only, so a batch computes them there.
    #[inline]
    pub fn windows(&self) -> Windows<R::Mask> {
        let second = !self.i.less(self.q) & self.i.less(self.q2);
        let last = !second & !self.i.less(self.q4);
        Windows {
            second,
            last,
            any_second: second.any(),
            any_last: last.any(),
        }
    }
}

/// Where a sample lies in the windows of [`growth_stats`], lane by lane ([`RunAt::windows`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Windows<M> {
    /// In the second quarter.
    pub second: M,
    /// In the last quarter.
    pub last: M,
    /// `second` holds in some lane (computed with the windows, which a batch keeps for many
    /// samples, so that a sample does not test the mask again).
    pub any_second: bool,
    /// `last` holds in some lane.
    pub any_last: bool,
}

/// What [`Growth::add`] reads of a sample (the scene's [`crate::wall1d::StepOut`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Observed<R: Lane> {
    /// Exact position, m.
    pub x: R,
    /// Exact velocity, m/s.
    pub xdot: R,
    /// Force held after the sample, N.
    pub f: R,
    /// Plant-side energy up to the sample, J.
    pub energy: R,
    /// The controller faulted.
    pub fault: R::Mask,
}

/// The running extremes of [`growth_stats`], in lanes. The one implementation of the rule's
/// bookkeeping, for the scalar run and the lanes of a batched sweep.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Growth<R: Lane> {
    lo2: R,
    hi2: R,
    lo4: R,
    hi4: R,
    g2: R,
    eabs_min: R,
    emin: R,
    maxp: R,
    finite: R::Mask,
    left: R::Mask,
}

impl<R: Lane<Scalar = f64>> Growth<R> {
    /// Before the first sample.
    pub fn new() -> Self {
        Self {
            lo2: R::splat(f64::MAX),
            hi2: R::splat(f64::MIN),
            lo4: R::splat(f64::MAX),
            hi4: R::splat(f64::MIN),
            g2: R::ZERO,
            eabs_min: R::ZERO,
            emin: R::ZERO,
            maxp: R::splat(f64::MIN),
            finite: R::Mask::splat(true),
            left: R::Mask::splat(false),
        }
    }

    /// Counts sample `o` of hand `hand` at `at`, in the windows `w` ([`RunAt::windows`] of
    /// `at`); returns where the sample ends the run (a non-finite value or a fault), which it
    /// does not count.
    #[inline(always)]
    pub fn add(
        &mut self,
        hand: &Hand,
        at: &RunAt<R>,
        w: Windows<R::Mask>,
        o: &Observed<R>,
    ) -> R::Mask {
        let bad = !(o.x.finite() & o.xdot.finite() & o.f.finite()) | o.fault;
        // A bad sample ends its run, so almost every sample is good in every lane: there the
        // extremes need no mask ([`Lane::min`] is `select(b < a, b, a)` itself).
        if bad.any() {
            self.count::<true>(hand, at, w, o, !bad);
        } else {
            self.count::<false>(hand, at, w, o, R::Mask::splat(true));
        }
        bad
    }

    /// [`Growth::add`] of a sample counted where `ok` holds (in every lane unless `MASKED`).
    #[inline(always)]
    fn count<const MASKED: bool>(
        &mut self,
        hand: &Hand,
        at: &RunAt<R>,
        w: Windows<R::Mask>,
        o: &Observed<R>,
        ok: R::Mask,
    ) {
        // `select(m, min(a, b), a)` written as one select: `b` where `m` holds and `b < a`
        // (which is what `Lane::min` takes), else `a`; the same values, one select fewer.
        let lower_where = |m: R::Mask, a: R, b: R| R::select(m & b.less(a), b, a);
        let higher_where = |m: R::Mask, a: R, b: R| R::select(m & b.greater(a), b, a);
        // Under `ok` in every lane, the mask drops out: `Lane::min`/`max` themselves.
        let lower = |m: R::Mask, a: R, b: R| {
            if MASKED {
                lower_where(m, a, b)
            } else {
                a.min(b)
            }
        };
        let higher = |m: R::Mask, a: R, b: R| {
            if MASKED {
                higher_where(m, a, b)
            } else {
                a.max(b)
            }
        };
        if MASKED {
            self.finite = self.finite & ok;
        }
        self.emin = lower(ok, self.emin, o.energy);
        self.maxp = higher(ok, self.maxp, o.x - at.wall);
        let w_hand = hand.work_lanes(at.x0, o.x);
        let eabs = w_hand - at.half_mass * (o.xdot * o.xdot - at.xdot0_sq);
        self.eabs_min = lower(ok, self.eabs_min, eabs);
        let (second, last, any_second, any_last) = if MASKED {
            let (second, last) = (ok & w.second, ok & w.last);
            (second, last, second.any(), last.any())
        } else {
            (w.second, w.last, w.any_second, w.any_last)
        };
        // Half the samples lie in neither window: no lane needs these updates there.
        if any_second {
            self.lo2 = lower_where(second, self.lo2, o.x);
            self.hi2 = higher_where(second, self.hi2, o.x);
            self.g2 = R::select(second, -self.eabs_min, self.g2);
        }
        if any_last {
            self.lo4 = lower_where(last, self.lo4, o.x);
            self.hi4 = higher_where(last, self.hi4, o.x);
            self.left = self.left | (last & o.x.less_eq(at.wall));
        }
    }

    /// Lane `l` alone.
    pub fn lane(&self, l: usize) -> Growth<f64>
    where
        R::Mask: LaneBits,
    {
        Growth {
            lo2: self.lo2.lane(l),
            hi2: self.hi2.lane(l),
            lo4: self.lo4.lane(l),
            hi4: self.hi4.lane(l),
            g2: self.g2.lane(l),
            eabs_min: self.eabs_min.lane(l),
            emin: self.emin.lane(l),
            maxp: self.maxp.lane(l),
            finite: self.finite.test(l),
            left: self.left.test(l),
        }
    }

    /// Back to [`Growth::new`] in the lanes where `mask` holds.
    pub fn restart_where(&mut self, mask: R::Mask) {
        let fresh = Self::new();
        let pick = |new: R, old: R| R::select(mask, new, old);
        *self = Self {
            lo2: pick(fresh.lo2, self.lo2),
            hi2: pick(fresh.hi2, self.hi2),
            lo4: pick(fresh.lo4, self.lo4),
            hi4: pick(fresh.hi4, self.hi4),
            g2: pick(fresh.g2, self.g2),
            eabs_min: pick(fresh.eabs_min, self.eabs_min),
            emin: pick(fresh.emin, self.emin),
            maxp: pick(fresh.maxp, self.maxp),
            finite: self.finite | mask,
            left: self.left & !mask,
        };
    }
}

impl Growth<f64> {
    /// The statistics of a run of `params` that ended here.
    pub fn stats(&self, params: &Wall1dParams) -> GrowthStats {
        let hand = params.hand.held_force();
        GrowthStats {
            amplitude_2: self.hi2 - self.lo2,
            amplitude_4: self.hi4 - self.lo4,
            generated_2: self.g2,
            generated_4: -self.eabs_min,
            min_energy: self.emin,
            max_penetration: self.maxp,
            finite: self.finite,
            energy_scale: hand * hand / (2.0 * params.controller.stiffness as f64),
            amplitude_floor: AMPLITUDE_FLOOR_COUNTS / params.counts_per_metre() as f64,
            left_wall_late: self.left,
        }
    }
}

/// A mask whose lanes can be read one by one.
pub(crate) trait LaneBits {
    /// Lane `l` holds.
    fn test(self, l: usize) -> bool;
}

impl LaneBits for bool {
    fn test(self, _: usize) -> bool {
        self
    }
}

impl LaneBits for crate::lanes::M64x8 {
    fn test(self, l: usize) -> bool {
        crate::lanes::M64x8::test(self, l)
    }
}
/// The simulation rule of this module: `true` when stable.
pub fn judge(s: &GrowthStats) -> bool {
    s.finite
        && !s.left_wall_late
        && s.amplitude_4 <= GROWTH * s.amplitude_2 + s.amplitude_floor
        && s.generated_4 <= GROWTH * s.generated_2 + ENERGY_FLOOR * s.energy_scale
}

/// `wall1d`'s linear closed loop in contact: plant `[x, v]` followed by the renderer's state.
/// Input: the hand force (N); output: the wall force (N).
pub struct ClosedLoop {
    zoh: Zoh,
    x: f64,
    v: f64,
    controller: Linearised<f64>,
}

impl ClosedLoop {
    /// The closed loop of `params` (constant-force or impedance hand; bilateral wall). `None`
    /// for TDPA, which is not linear.
    pub fn new(params: &Wall1dParams) -> Result<Option<Self>, Error> {
        Self::with_wall(params, true)
    }

    /// The closed loop of `params` in free space: the scene's own unilateral wall, which the
    /// loop never reaches as long as the device stays out of it, so it is linear there (the
    /// free-space loop of eq. (22)). `None` for TDPA.
    pub fn free_space(params: &Wall1dParams) -> Result<Option<Self>, Error> {
        Self::with_wall(params, false)
    }

    fn with_wall(params: &Wall1dParams, bilateral: bool) -> Result<Option<Self>, Error> {
        if matches!(
            params.method,
            Wall1dMethod::Tdpa | Wall1dMethod::TdpaVelocity
        ) {
            return Ok(None);
        }
        // Validate the scene as a whole first, for the same error messages.
        Wall1d::parts(params)?;
        let c = params.controller;
        let mut renderer =
            Renderer::<f64>::new(params.method.controller_method(), &c.renderer_params())?;
        if bilateral {
            renderer = renderer.bilateral();
        }
        let zoh = params
            .hand
            .plant(params.mass, params.device_damping, c.period as f64);
        Ok(Some(Self {
            zoh,
            x: 0.0,
            v: 0.0,
            controller: Linearised::new(renderer),
        }))
    }
}

impl LinearSampled for ClosedLoop {
    fn dim(&self) -> usize {
        2 + self.controller.dim()
    }

    fn read_state(&self, out: &mut [f64]) {
        out[0] = self.x;
        out[1] = self.v;
        self.controller.read_state(&mut out[2..]);
    }

    fn write_state(&mut self, s: &[f64]) {
        self.x = s[0];
        self.v = s[1];
        self.controller.write_state(&s[2..]);
    }

    fn step_linear(&mut self, input: f64) -> f64 {
        let f = self.controller.step_linear(self.x);
        let (x, v) = self.zoh.advance(self.x, self.v, input - f);
        self.x = x;
        self.v = v;
        f
    }
}

/// The spectral radius of a state matrix, as [`widest`]'s work.
struct Radius<'a, const M: usize>(&'a StateSpace<M>);

impl<const M: usize> Widest for Radius<'_, M> {
    type Output = f64;
    #[inline(always)]
    fn run(self) -> f64 {
        self.0.spectral_radius()
    }
}

/// Spectral radius of the closed loop's state matrix; `Ok(None)` for TDPA.
pub fn closed_loop_radius(params: &Wall1dParams) -> Result<Option<f64>, Error> {
    match ClosedLoop::new(params)? {
        None => Ok(None),
        // Small systems get small buffers: the radius costs O(M^2) memory traffic per squaring.
        Some(mut cl) if cl.dim() <= 12 => radius_of::<12>(&mut cl).map(Some),
        Some(mut cl) => radius_of::<{ PROBE_CAPACITY + 2 }>(&mut cl).map(Some),
    }
}

/// The spectral radius of `cl`'s state matrix, probed into an `M × M` buffer. The squarings
/// run compiled for x86-64-v3 where the processor has it ([`widest`]): the same IEEE products
/// and sums in the same order, so the same bits.
fn radius_of<const M: usize>(cl: &mut ClosedLoop) -> Result<f64, Error> {
    Ok(widest(Radius(&probe::<M>(cl)?)))
}

/// Tolerance on `ρ < 1`.
pub const RADIUS_TOLERANCE: f64 = 1e-9;

/// Category of one cell of a stability map: the two judges (simulation, spectral radius)
/// together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// Both judges (simulation and spectral radius) say stable, or simulation only when no radius exists.
    Stable,
    /// Both judges say unstable, or simulation only when no radius exists.
    Unstable,
    /// Simulation stable, spectral radius >= 1.
    SimStableRadiusUnstable,
    /// Simulation unstable, spectral radius < 1.
    SimUnstableRadiusStable,
}

impl Category {
    /// Every category, in legend order.
    pub const ALL: [Category; 4] = [
        Category::Stable,
        Category::Unstable,
        Category::SimStableRadiusUnstable,
        Category::SimUnstableRadiusStable,
    ];

    /// Legend text.
    pub fn label(self) -> &'static str {
        match self {
            Category::Stable => "stable",
            Category::Unstable => "unstable",
            Category::SimStableRadiusUnstable => "sim stable, radius >= 1",
            Category::SimUnstableRadiusStable => "sim unstable, radius < 1",
        }
    }
}

/// One cell of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// Horizontal parameter value.
    pub x: f64,
    /// Vertical parameter value.
    pub y: f64,
    /// Simulation verdict.
    pub sim_stable: bool,
    /// Spectral radius, if the closed loop is linear.
    pub radius: Option<f64>,
    /// The run's statistics.
    pub stats: GrowthStats,
}

impl Cell {
    /// The radius verdict, if there is one.
    pub fn radius_stable(&self) -> Option<bool> {
        self.radius.map(|r| r < 1.0 + RADIUS_TOLERANCE)
    }

    /// Both verdicts as one map category.
    pub fn category(&self) -> Category {
        match (self.sim_stable, self.radius_stable()) {
            (true, None | Some(true)) => Category::Stable,
            (false, None | Some(false)) => Category::Unstable,
            (true, Some(false)) => Category::SimStableRadiusUnstable,
            (false, Some(true)) => Category::SimUnstableRadiusStable,
        }
    }
}

/// A swept parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepParam {
    /// `b/(kT)`, the wave impedance normalised as in eq. (29).
    ImpedanceRatio,
    /// `b_d/(kT)`, the physical device damping normalised (Colgate's bound is 0.5).
    DampingRatio,
    /// Device mass `m_d`, kg.
    Mass,
    /// Wall stiffness `k`, N/m.
    Stiffness,
    /// Sample period `T`, s.
    Period,
}

impl SweepParam {
    /// Every parameter.
    pub const ALL: [SweepParam; 5] = [
        SweepParam::ImpedanceRatio,
        SweepParam::DampingRatio,
        SweepParam::Mass,
        SweepParam::Stiffness,
        SweepParam::Period,
    ];

    /// CLI name.
    pub const fn name(self) -> &'static str {
        match self {
            SweepParam::ImpedanceRatio => "ratio",
            SweepParam::DampingRatio => "damping",
            SweepParam::Mass => "mass",
            SweepParam::Stiffness => "stiffness",
            SweepParam::Period => "period",
        }
    }

    /// Axis label with units.
    pub const fn label(self) -> &'static str {
        match self {
            SweepParam::ImpedanceRatio => "b/(kT)",
            SweepParam::DampingRatio => "b_d/(kT)",
            SweepParam::Mass => "device mass m_d (kg)",
            SweepParam::Stiffness => "wall stiffness k (N/m)",
            SweepParam::Period => "sample period T (s)",
        }
    }

    /// Parses a CLI name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == s)
    }

    /// Sets this parameter in `p`. Ratios are applied after the absolute parameters (see
    /// [`Grid::params_at`]), so they use the cell's own `k` and `T`.
    fn apply(self, p: &mut Wall1dParams, value: f64) {
        let kt = p.controller.stiffness as f64 * p.controller.period as f64;
        match self {
            SweepParam::ImpedanceRatio => p.controller.wave_impedance = (value * kt) as f32,
            SweepParam::DampingRatio => p.device_damping = value * kt,
            SweepParam::Mass => p.mass = value,
            SweepParam::Stiffness => p.controller.stiffness = value as f32,
            SweepParam::Period => p.controller.period = value as f32,
        }
    }

    fn is_ratio(self) -> bool {
        matches!(self, SweepParam::ImpedanceRatio | SweepParam::DampingRatio)
    }
}

/// One axis of a sweep grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridAxis {
    /// The parameter.
    pub param: SweepParam,
    /// First value.
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Number of values (>= 1).
    pub n: usize,
    /// Log-spaced (both ends > 0) or linear.
    pub log: bool,
}

impl GridAxis {
    /// The axis' values.
    pub fn values(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.value(i)).collect()
    }

    /// Value `i` of the axis (`i < n`).
    pub fn value(&self, i: usize) -> f64 {
        let n = self.n;
        let s = if n == 1 {
            0.0
        } else {
            i as f64 / (n - 1) as f64
        };
        if self.log {
            self.lo * (self.hi / self.lo).powf(s)
        } else {
            self.lo + (self.hi - self.lo) * s
        }
    }

    fn validate(&self, which: wtdr_core::Param) -> Result<(), Error> {
        if self.n == 0 {
            return Err(Error::OutOfRange(which));
        }
        wtdr_core::finite(self.lo, which)?;
        wtdr_core::finite(self.hi, which)?;
        if self.log && !(self.lo > 0.0 && self.hi > 0.0) {
            return Err(Error::NonPositive(which));
        }
        Ok(())
    }
}

/// A stability sweep: a base scene and two axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// The scene every cell starts from.
    pub base: Wall1dParams,
    /// Horizontal axis.
    pub x: GridAxis,
    /// Vertical axis.
    pub y: GridAxis,
    /// Run length per cell, s.
    pub duration: f64,
}

/// A finished sweep.
#[derive(Clone, Debug)]
pub struct SweepResult {
    /// The grid swept.
    pub grid: Grid,
    /// `cells[i][j]` at `(x[i], y[j])`.
    pub cells: Vec<Vec<Cell>>,
}

impl SweepResult {
    /// Cells where the simulation and the spectral radius disagree.
    pub fn disagreements(&self) -> usize {
        self.cells
            .iter()
            .flatten()
            .filter(|c| matches!(c.radius_stable(), Some(r) if r != c.sim_stable))
            .count()
    }

    /// Cells with a spectral radius.
    pub fn with_radius(&self) -> usize {
        self.cells
            .iter()
            .flatten()
            .filter(|c| c.radius.is_some())
            .count()
    }

    /// Cells judged stable by simulation.
    pub fn sim_stable(&self) -> usize {
        self.cells.iter().flatten().filter(|c| c.sim_stable).count()
    }
}

/// Why the cells of a sweep disagree ([`SweepResult::explain_disagreements`]).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DisagreementSplit {
    /// Cells whose two verdicts differ.
    pub disagree: usize,
    /// Simulation unstable, spectral radius < 1.
    pub sim_unstable_radius_stable: usize,
    /// Simulation stable, spectral radius >= 1.
    pub sim_stable_radius_unstable: usize,
    /// Of those, cells whose dominant mode grows by less than [`GROWTH`] over the half run the
    /// judge compares (`ρ^(N/2) < GROWTH`, N samples per run): below the rule's threshold by
    /// construction.
    pub below_growth: usize,
    /// Of the remaining ones, cells the judge calls unstable when the run is
    /// [`DisagreementSplit::longer`] times as long.
    pub unstable_when_longer: usize,
    /// Of the cells still stable in the longer run, those whose position oscillation grew by
    /// less than the judge's amplitude floor between its second and its last quarter.
    pub under_floor_when_longer: usize,
    /// Factor on the run length of the second runs.
    pub longer: f64,
}

impl SweepResult {
    /// Splits the disagreeing cells: growth too slow for the judge's threshold in one run, or
    /// slow growth that a run `longer` times as long shows (those cells are run again).
    pub fn explain_disagreements(&self, longer: f64) -> Result<DisagreementSplit, Error> {
        let g = &self.grid;
        let mut s = DisagreementSplit {
            longer,
            ..DisagreementSplit::default()
        };
        for c in self.cells.iter().flatten() {
            let (Some(rho), Some(radius_stable)) = (c.radius, c.radius_stable()) else {
                continue;
            };
            if radius_stable == c.sim_stable {
                continue;
            }
            s.disagree += 1;
            if !c.sim_stable {
                s.sim_unstable_radius_stable += 1;
                continue;
            }
            s.sim_stable_radius_unstable += 1;
            let p = g.params_at(c.x, c.y);
            let half = crate::scene::steps_for(g.duration, p.controller.period as f64) / 2;
            if rho.powf(half as f64) < GROWTH {
                s.below_growth += 1;
            } else {
                let st = growth_stats(&p, g.duration * longer)?;
                if !judge(&st) {
                    s.unstable_when_longer += 1;
                } else if st.amplitude_4 - st.amplitude_2 < st.amplitude_floor {
                    s.under_floor_when_longer += 1;
                }
            }
        }
        Ok(s)
    }
}

impl Grid {
    /// Parameters of cell `(xv, yv)`: absolute parameters first, then ratios; the initial state
    /// from [`perturbed_equilibrium`].
    pub fn params_at(&self, xv: f64, yv: f64) -> Wall1dParams {
        let mut p = self.base;
        let mut axes = [(self.x.param, xv), (self.y.param, yv)];
        axes.sort_by_key(|(a, _)| a.is_ratio());
        for (a, v) in axes {
            a.apply(&mut p, v);
        }
        perturbed_equilibrium(&mut p);
        p
    }

    /// Validates the grid: non-empty axes, the run length, and the scene at every corner.
    pub fn validate(&self) -> Result<(), Error> {
        self.x.validate(wtdr_core::Param::SweepAxisX)?;
        self.y.validate(wtdr_core::Param::SweepAxisY)?;
        wtdr_core::positive(self.duration, wtdr_core::Param::Duration)?;
        for xv in [self.x.lo, self.x.hi] {
            for yv in [self.y.lo, self.y.hi] {
                Wall1d::parts(&self.params_at(xv, yv))?;
            }
        }
        Ok(())
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.x.n * self.y.n
    }

    /// True when the grid has no cell.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `(i, j)` of cell `index`: `x[i]`, `y[j]`, the cells of one `x` value next to each other.
    pub fn coordinates(&self, index: usize) -> (usize, usize) {
        (index / self.y.n, index % self.y.n)
    }

    /// Runs every cell (in parallel with the feature `parallel`); `progress` is called once per
    /// finished cell.
    pub fn run(&self, progress: &(dyn Fn() + Sync)) -> Result<SweepResult, Error> {
        self.run_with(&|_| progress(), &AtomicBool::new(false))?
            .into_result()
            .ok_or(Error::OutOfRange(wtdr_core::Param::Sweep))
    }

    /// Validates the grid and runs its cells (see [`sweep::run`]): `on_cell` gets each finished
    /// cell with its index ([`Grid::coordinates`]) and the progress; once `cancel` is set no new
    /// cell starts and the cells done are returned with `complete: false`.
    pub fn run_with(
        &self,
        on_cell: &(dyn Fn(CellUpdate<'_, Cell>) + Sync),
        cancel: &AtomicBool,
    ) -> Result<GridSweep, Error> {
        self.validate()?;
        let swept = sweep::run(self, on_cell, cancel)?;
        Ok(GridSweep {
            grid: *self,
            cells: swept.cells,
            complete: swept.complete,
        })
    }

    /// The validated grid as a job that runs a bounded number of cells per
    /// [`SweepJob::step`] on the caller's thread.
    pub fn job(&self) -> Result<SweepJob<Grid>, Error> {
        self.validate()?;
        Ok(SweepJob::new(*self))
    }
}

/// A sweep of a [`Grid`] as far as it ran: flat cells in index order ([`Grid::coordinates`]),
/// `None` where a cancelled sweep did not get to a cell.
#[derive(Clone, Debug)]
pub struct GridSweep {
    /// The grid swept.
    pub grid: Grid,
    /// Cell `index` at [`Grid::coordinates`]`(index)`.
    pub cells: Vec<Option<Cell>>,
    /// Every cell ran.
    pub complete: bool,
}

impl GridSweep {
    /// Cell `(i, j)`, if it ran.
    pub fn cell(&self, i: usize, j: usize) -> Option<&Cell> {
        self.cells.get(i * self.grid.y.n + j)?.as_ref()
    }

    /// The finished sweep as rows of cells, when every cell ran.
    pub fn into_result(self) -> Option<SweepResult> {
        if !self.complete {
            return None;
        }
        let ny = self.grid.y.n.max(1);
        let flat: Option<Vec<Cell>> = self.cells.into_iter().collect();
        let cells = flat?.chunks(ny).map(|c| c.to_vec()).collect();
        Some(SweepResult {
            grid: self.grid,
            cells,
        })
    }
}

/// One value of a one-parameter stability scan and its simulation verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScanPoint {
    /// The scanned parameter's value.
    pub value: f64,
    /// Stable by the simulation rule ([`judge`]).
    pub stable: bool,
}

/// The stable part of a scan, from its first to its last stable value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StableRange {
    /// First stable value.
    pub lo: f64,
    /// Last stable value; `None` when the scan is stable up to its last value (the true upper
    /// edge lies beyond the scan).
    pub hi: Option<f64>,
    /// Every value between the first and the last stable one is stable too.
    pub contiguous: bool,
}

impl StableRange {
    /// The stable range of `scan` (in scan order); `None` when no value is stable.
    pub fn of(scan: &[ScanPoint]) -> Option<Self> {
        let first = scan.iter().position(|s| s.stable)?;
        let last = scan.iter().rposition(|s| s.stable)?;
        Some(Self {
            lo: scan[first].value,
            hi: (last + 1 < scan.len()).then_some(scan[last].value),
            contiguous: scan[first..=last].iter().all(|s| s.stable),
        })
    }

    /// Stable up to the scan's last value.
    pub fn reaches_scan_end(&self) -> bool {
        self.hi.is_none()
    }
}

/// How the cells of a map over `b/(kT)` fall inside and outside a band of `b/(kT)`, by the
/// simulation verdict: whether the band is sufficient (every cell inside stable) and necessary
/// (every cell outside unstable) for stability.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct BandSplit {
    /// Cells strictly inside the band.
    pub inside: usize,
    /// Of those, stable ones.
    pub inside_stable: usize,
    /// Cells outside the band (edges included).
    pub outside: usize,
    /// Of those, unstable ones.
    pub outside_unstable: usize,
}

impl BandSplit {
    /// Every cell inside the band is stable.
    pub fn sufficient(&self) -> bool {
        self.inside_stable == self.inside
    }

    /// Every cell outside the band is unstable.
    pub fn necessary(&self) -> bool {
        self.outside_unstable == self.outside
    }
}

impl SweepResult {
    /// The cells of a map whose horizontal axis is `b/(kT)`, split by the band
    /// `lo < b/(kT) < hi` (`hi: None`, no upper edge); `None` for other maps.
    pub fn band_split(&self, lo: f64, hi: Option<f64>) -> Option<BandSplit> {
        if self.grid.x.param != SweepParam::ImpedanceRatio {
            return None;
        }
        let hi = hi.unwrap_or(f64::INFINITY);
        let mut s = BandSplit::default();
        for c in self.cells.iter().flatten() {
            if c.x > lo && c.x < hi {
                s.inside += 1;
                s.inside_stable += c.sim_stable as usize;
            } else {
                s.outside += 1;
                s.outside_unstable += !c.sim_stable as usize;
            }
        }
        Some(s)
    }
}
