//! The Z-width chart of haptics (Colgate & Brown, 1994) for `wall1d`: over wall stiffness `k`
//! and virtual wall damping `B`, the walls each method renders, as Colonnese and Chan's two
//! sets of "Z-qualities":
//!
//! - the **stable** set, for the given device mass `m_d`, device damping `b_d` and period `T`:
//!   the cells that both judges of [`crate::stability`] call stable (the simulation rule, and
//!   the closed-loop spectral radius `< 1` where the loop is linear; TDPA by simulation only),
//!   run by the sweep engine ([`crate::sweep`], SIMD lanes where they apply);
//! - the **passive** set: eq. (13) on the implemented controller with the damped wall
//!   (`wtdr_core::analysis::required_damping`, spring `k` and damper `B`), passive iff the device
//!   damping exceeds eq. (13)'s right-hand side. It does not read the mass, so it holds for any
//!   device mass. TDPA is not linear: eq. (13) does not apply and it has no passive set here.
//!
//! Methods: `conventional` on the device (`b_d`), `damped` (the conventional wall on the device
//! with [`Zwidth::added_damping`] more physical damping: `wall1d`'s damped method), `wtdr` with
//! `b` chosen per `k` by [`WtdrRule`], `tdpa` and `tdpa-velocity`. Along with the sets, the
//! impedance `|Z(ω)| = |H(e^{jωT})|/ω` of every passive cell at a grid of frequencies, for the
//! passive envelope of Weir, Colgate and Peshkin ([`impedance_magnitudes`]).

use crate::stability::{Cell, Grid, GridAxis, SweepParam};
use crate::sweep::{self, CellUpdate, Cells, Feed, BATCH_CELLS};
use crate::wall1d::{Wall1dMethod, Wall1dParams};
use std::sync::atomic::AtomicBool;
use wtdr_core::analysis::{impedance_magnitudes, required_damping};
use wtdr_core::passivity::band_closed_form;
use wtdr_core::Error;

/// How WTDR's wave impedance `b` is chosen for each stiffness `k`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum WtdrRule {
    /// The geometric mean of eq. (29)'s closed-form band, `b = √(b_lo·b_hi)`: the middle of the
    /// band on the log scale on which it is a fixed ratio range of `kT` (`≈ 1.09·kT`).
    #[default]
    BandGeometricMean,
}

impl WtdrRule {
    /// The rule as the chart legend and the JSON state it.
    pub const fn text(self) -> &'static str {
        match self {
            WtdrRule::BandGeometricMean => "b = sqrt(b_lo b_hi) of eq. (29)",
        }
    }

    /// `b` for stiffness `k` (N/m) at period `T` (s), N·s/m.
    pub fn impedance(self, stiffness: f64, period: f64) -> Result<f64, Error> {
        let band = band_closed_form(stiffness, period)?;
        let hi = band
            .hi
            .ok_or(Error::OutOfRange(wtdr_core::Param::WaveImpedance))?;
        Ok((band.lo * hi).sqrt())
    }

    /// `b/(kT)` the rule gives (the same for every `k` and `T`: eq. (29) is a ratio band).
    pub fn ratio(self) -> Result<f64, Error> {
        self.impedance(1.0, 1.0)
    }
}

/// The methods of the chart, in the order it lists them.
pub const METHODS: [Wall1dMethod; 5] = Wall1dMethod::ALL;

/// A Z-width chart to compute: the device, the `(k, B)` grid, the run length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Zwidth {
    /// The scene every cell starts from: its mass, device damping, period, estimator, encoder,
    /// hand and limits (its method, stiffness, wall damping and `b` are the chart's).
    pub base: Wall1dParams,
    /// Wall stiffness `k`, N/m (log-spaced).
    pub stiffness: GridAxis,
    /// Virtual wall damping `B`, N·s/m (linear, `≥ 0`: the controller refuses an active damper).
    pub damping: GridAxis,
    /// Physical damping the `damped` method adds to the device's, N·s/m.
    pub added_damping: f64,
    /// Run length of each stability cell, s.
    pub duration: f64,
    /// WTDR's choice of `b`.
    pub rule: WtdrRule,
    /// Frequencies of the impedance envelope, Hz (each in `(0, 1/(2T))`).
    pub frequencies: GridAxis,
}

/// One method's sets on the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct MethodZwidth {
    /// The method.
    pub method: Wall1dMethod,
    /// The device damping `b_d` it runs on, N·s/m.
    pub device_damping: f64,
    /// `stable[j][i]`: the cell at `B_j`, `k_i` is stable by both judges (by simulation alone
    /// for TDPA).
    pub stable: Vec<Vec<bool>>,
    /// The stability cells, `cells[j][i]`.
    pub cells: Vec<Vec<Cell>>,
    /// `required[j][i]`: eq. (13)'s largest right-hand side (N·s/m) on the implemented
    /// controller; `None` for TDPA.
    pub required: Option<Vec<Vec<f64>>>,
    /// `impedance[j][i][f]`: `|Z|` (N·s/m) of the cell at frequency `f`; `None` for TDPA.
    pub impedance: Option<Vec<Vec<Vec<f64>>>>,
}

impl MethodZwidth {
    /// Whether cell `(j, i)` is passive (eq. (13): `b_d` above the required damping); `None`
    /// for TDPA.
    pub fn passive(&self, j: usize, i: usize) -> Option<bool> {
        let r = self.required.as_ref()?;
        Some(self.device_damping > r[j][i])
    }

    /// Largest grid `k` of the stable set at `B_j`; `None` when no cell at `B_j` is stable.
    pub fn stable_edge(&self, z: &Zwidth, j: usize) -> Option<f64> {
        let row = &self.stable[j];
        row.iter().rposition(|&s| s).map(|i| z.stiffness.value(i))
    }

    /// Largest grid `k` of the passive set at `B_j`; `None` when no cell at `B_j` is passive
    /// or the method has no passive set (TDPA).
    pub fn passive_edge(&self, z: &Zwidth, j: usize) -> Option<f64> {
        (0..z.stiffness.n)
            .rev()
            .find(|&i| self.passive(j, i) == Some(true))
            .map(|i| z.stiffness.value(i))
    }

    /// Cells of the passive set, `(j, i)`.
    pub fn passive_cells(&self, z: &Zwidth) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for j in 0..z.damping.n {
            for i in 0..z.stiffness.n {
                if self.passive(j, i) == Some(true) {
                    out.push((j, i));
                }
            }
        }
        out
    }

    /// Smallest and largest `|Z|` over the passive set at frequency `f` (N·s/m); `None` when the
    /// set is empty or the method has none.
    pub fn envelope(&self, z: &Zwidth, f: usize) -> Option<(f64, f64)> {
        let imp = self.impedance.as_ref()?;
        let mut out: Option<(f64, f64)> = None;
        for (j, i) in self.passive_cells(z) {
            let v = imp[j][i][f];
            out = Some(out.map_or((v, v), |(a, b)| (a.min(v), b.max(v))));
        }
        out
    }
}

/// The computed chart.
#[derive(Clone, Debug, PartialEq)]
pub struct ZwidthResult {
    /// What was computed.
    pub spec: Zwidth,
    /// One entry per method of [`METHODS`].
    pub methods: Vec<MethodZwidth>,
}

impl ZwidthResult {
    /// The entry of `method`.
    pub fn method(&self, method: Wall1dMethod) -> Option<&MethodZwidth> {
        self.methods.iter().find(|m| m.method == method)
    }
}

impl Zwidth {
    /// Device damping `method` runs on, N·s/m.
    pub fn device_damping(&self, method: Wall1dMethod) -> f64 {
        let bd = self.base.device_damping;
        if method == Wall1dMethod::Damped {
            bd + self.added_damping
        } else {
            bd
        }
    }

    /// The stability grid of row `B_j` for `method`: `k` along x, `b/(kT)` of the rule along y
    /// (one value; only WTDR reads it), so each cell's `b` follows its `k`.
    pub fn row_grid(&self, method: Wall1dMethod, j: usize) -> Result<Grid, Error> {
        let mut base = self.base;
        base.method = method;
        base.device_damping = self.device_damping(method);
        base.controller.wall_damping = self.damping.value(j) as f32;
        let r = self.rule.ratio()?;
        Ok(Grid {
            base,
            x: GridAxis {
                param: SweepParam::Stiffness,
                ..self.stiffness
            },
            y: GridAxis {
                param: SweepParam::ImpedanceRatio,
                lo: r,
                hi: r,
                n: 1,
                log: false,
            },
            duration: self.duration,
        })
    }

    /// Validates the chart: the axes, the run length, every corner cell of every method, and the
    /// frequencies (inside `(0, 1/(2T))`).
    pub fn validate(&self) -> Result<(), Error> {
        use wtdr_core::Param;
        if self.stiffness.n == 0 || !self.stiffness.log {
            return Err(Error::OutOfRange(Param::SweepAxisX));
        }
        if self.damping.n == 0 || self.damping.log {
            return Err(Error::OutOfRange(Param::SweepAxisY));
        }
        wtdr_core::non_negative(self.added_damping, Param::Damping)?;
        for m in METHODS {
            for j in [0, self.damping.n - 1] {
                self.row_grid(m, j)?.validate()?;
            }
        }
        let nyquist = 0.5 / self.base.controller.period as f64;
        let f = &self.frequencies;
        if f.n == 0 || !(f.lo > 0.0 && f.hi < nyquist && f.lo <= f.hi) {
            return Err(Error::OutOfRange(Param::Sweep));
        }
        Ok(())
    }

    /// Cells of one method: `B` rows of `k` cells.
    fn len(&self) -> usize {
        self.stiffness.n * self.damping.n
    }

    /// Computes every method's sets; `progress(done, total)` after each finished cell (the
    /// stability and the passivity cells of all methods together).
    pub fn run(&self, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<ZwidthResult, Error> {
        self.validate()?;
        let total = METHODS.len() * self.len() * 2;
        let done = std::sync::atomic::AtomicUsize::new(0);
        let tick = || {
            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(d, total);
        };
        let cancel = AtomicBool::new(false);
        let nk = self.stiffness.n;
        let mut methods = Vec::with_capacity(METHODS.len());
        for method in METHODS {
            let stab = StableCells::new(self, method)?;
            let cells = sweep::run(&stab, &|_: CellUpdate<'_, Cell>| tick(), &cancel)?
                .into_complete()
                .ok_or(Error::OutOfRange(wtdr_core::Param::Sweep))?;
            let cells: Vec<Vec<Cell>> = cells.chunks(nk).map(<[Cell]>::to_vec).collect();
            let stable = cells
                .iter()
                .map(|row| {
                    row.iter()
                        .map(|c| c.category() == crate::stability::Category::Stable)
                        .collect()
                })
                .collect();
            let linear = !matches!(method, Wall1dMethod::Tdpa | Wall1dMethod::TdpaVelocity);
            let (required, impedance) = if linear {
                let pc = PassiveCells { z: self, method };
                let swept = sweep::run(&pc, &|_: CellUpdate<'_, PassiveCell>| tick(), &cancel)?
                    .into_complete()
                    .ok_or(Error::OutOfRange(wtdr_core::Param::Sweep))?;
                let req = swept
                    .chunks(nk)
                    .map(|r| r.iter().map(|c| c.required).collect())
                    .collect();
                let imp = swept
                    .chunks(nk)
                    .map(|r| r.iter().map(|c| c.impedance.clone()).collect())
                    .collect();
                (Some(req), Some(imp))
            } else {
                for _ in 0..self.len() {
                    tick();
                }
                (None, None)
            };
            methods.push(MethodZwidth {
                method,
                device_damping: self.device_damping(method),
                stable,
                cells,
                required,
                impedance,
            });
        }
        Ok(ZwidthResult {
            spec: *self,
            methods,
        })
    }
}

/// The stability cells of one method, `index = j·n_k + i` (row `B_j`, column `k_i`): each row
/// is a [`Grid`] of its own, run in batches by that grid's engine.
struct StableCells {
    rows: Vec<Grid>,
    nk: usize,
}

impl StableCells {
    fn new(z: &Zwidth, method: Wall1dMethod) -> Result<Self, Error> {
        let rows = (0..z.damping.n)
            .map(|j| z.row_grid(method, j))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            rows,
            nk: z.stiffness.n,
        })
    }
}

impl Cells for StableCells {
    type Cell = Cell;

    fn cell_count(&self) -> usize {
        self.rows.len() * self.nk
    }

    fn run_cell(&self, index: usize) -> Result<Cell, Error> {
        self.rows[index / self.nk].run_cell(index % self.nk)
    }

    fn run_batch(
        &self,
        feed: &Feed<'_>,
        done: &mut dyn FnMut(usize, Cell),
    ) -> Option<Result<(), Error>> {
        // A row's engine runs a fixed set of its cells: each chunk taken from the feed runs as
        // its row segments, a segment the row's engine does not take cell by cell.
        while let Some(range) = feed.take(BATCH_CELLS) {
            let mut start = range.start;
            while start < range.end {
                let j = start / self.nk;
                let end = range.end.min((j + 1) * self.nk);
                let offset = j * self.nk;
                let local = start - offset..end - offset;
                let row = &self.rows[j];
                let segment = feed.part(local.clone());
                match row.run_batch(&segment, &mut |i, c| done(offset + i, c)) {
                    Some(Ok(())) => {}
                    Some(Err(e)) => return Some(Err(e)),
                    None => {
                        for i in local {
                            if feed.stopped() {
                                return Some(Ok(()));
                            }
                            match row.run_cell(i) {
                                Ok(c) => done(offset + i, c),
                                Err(e) => return Some(Err(e)),
                            }
                        }
                    }
                }
                start = end;
            }
        }
        Some(Ok(()))
    }
}

/// One passivity cell: eq. (13)'s requirement and the impedance at the chart's frequencies.
#[derive(Clone, Debug, PartialEq)]
struct PassiveCell {
    required: f64,
    impedance: Vec<f64>,
}

/// The passivity cells of one linear method, indexed as [`StableCells`].
struct PassiveCells<'a> {
    z: &'a Zwidth,
    method: Wall1dMethod,
}

impl Cells for PassiveCells<'_> {
    type Cell = PassiveCell;

    fn cell_count(&self) -> usize {
        self.z.len()
    }

    fn run_cell(&self, index: usize) -> Result<PassiveCell, Error> {
        let nk = self.z.stiffness.n;
        let (j, i) = (index / nk, index % nk);
        let grid = self.z.row_grid(self.method, j)?;
        let p = grid.params_at(grid.x.value(i), grid.y.value(0));
        let r = p.controller.renderer_params();
        let m = self.method.controller_method();
        let required = required_damping(m, &r)?;
        let omegas: Vec<f64> = self
            .z
            .frequencies
            .values()
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        let mut impedance = vec![0.0; omegas.len()];
        impedance_magnitudes(m, &r, &omegas, &mut impedance)?;
        Ok(PassiveCell {
            required,
            impedance,
        })
    }
}
