//! Two findings on physical device damping and the Tustin velocity estimate: WTDR's marginal
//! root at z = −1 pushed out of the unit circle, and the TDPA's damper meeting the same root;
//! plus why WTDR's damping map disagrees with its spectral radius.

use crate::chart::{self, Axis, HeatMap};
use crate::error::{model_error, Error};
use device_sim::stability::{
    closed_loop_radius, growth_stats, judge, perturbed_equilibrium, ClosedLoop, DisagreementSplit,
    GROWTH,
};
use device_sim::wall1d::{Wall1d, Wall1dMethod, Wall1dParams};
use serde_json::{json, Value};
use wtdr_core::passivity::probe;
use wtdr_core::velocity::Estimator;

/// Device masses (kg) and dampings (N·s/m) of the WTDR damping finding.
pub const DAMPING_CASES: [(f64, f64); 5] =
    [(0.1, 0.0), (0.1, 1.0), (0.1, 5.0), (1.0, 1.0), (1.0, 5.0)];
/// Device mass (kg) and damping (as b_d/(kT)) of the TDPA damping finding.
pub const TDPA_CASE: (f64, f64) = (0.1, 0.3);
/// Factor on the run length with which the disagreeing cells of the WTDR damping map run again.
pub const LONGER: f64 = 10.0;

/// Spectral radius of the WTDR scene at `mass`, `damping` with `estimator`.
fn wtdr_radius(mass: f64, damping: f64, estimator: Estimator) -> Result<f64, Error> {
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.mass = mass;
    p.device_damping = damping;
    p.controller.estimator = estimator;
    Ok(closed_loop_radius(&p)
        .map_err(model_error("damped wtdr"))?
        .unwrap_or(f64::NAN))
}

/// Spectral radius of the WTDR scene in free space (the wall out of reach, so the loop is the
/// free-space loop of eq. (22)) at `mass`, `damping` with `estimator`.
fn free_radius(mass: f64, damping: f64, estimator: Estimator) -> Result<f64, Error> {
    let mut p = Wall1dParams::paper(Wall1dMethod::Wtdr);
    p.mass = mass;
    p.device_damping = damping;
    p.controller.estimator = estimator;
    p.controller.wall_position = 0.9;
    let e = model_error("free-space wtdr");
    Ok(match ClosedLoop::free_space(&p).map_err(e)? {
        Some(mut cl) => probe::<12>(&mut cl).map_err(e)?.spectral_radius(),
        None => f64::NAN,
    })
}

/// One WTDR case: `(mass, damping, radius with Tustin, radius with backward difference, the
/// latter in free space)`.
type RadiusCase = (f64, f64, f64, f64, f64);

/// What the TDPA case measured.
#[derive(Clone, Copy, Debug)]
struct TdpaCase {
    stable_undamped: bool,
    stable_tustin: bool,
    stable_backward: bool,
    alternation: f64,
    frozen_undamped: f64,
    frozen_damped: f64,
}

/// The numbers of both findings.
pub struct DampingFinding {
    wtdr: Vec<RadiusCase>,
    tdpa: TdpaCase,
    b: f64,
}

/// e-folding time `T/ln ρ` (s) of a mode of radius `rho`; infinite when it does not grow.
fn e_folding(rho: f64, period: f64) -> f64 {
    if rho > 1.0 {
        period / rho.ln()
    } else {
        f64::INFINITY
    }
}

/// A spectral radius as `1 + (ρ − 1)`, so that slow growth keeps its digits.
fn radius_text(rho: f64) -> String {
    if rho <= 1.0 + device_sim::stability::RADIUS_TOLERANCE {
        format!(
            "{rho:.6} (< 1 + {:.0e})",
            device_sim::stability::RADIUS_TOLERANCE
        )
    } else {
        format!("1 + {:.3e}", rho - 1.0)
    }
}

/// Share of the force's sample-to-sample steps that reverse the previous one over the last
/// 100 samples of a 3 s run: 1 for a pure fs/2 alternation.
fn force_alternation(p: &Wall1dParams) -> Result<f64, Error> {
    let mut s = Wall1d::new(p).map_err(model_error("tdpa"))?;
    let f: Vec<f64> = (0..3000).map(|_| s.step_sample().f).collect();
    let d: Vec<f64> = f[2900..].windows(2).map(|w| w[1] - w[0]).collect();
    Ok(d.windows(2).filter(|p| p[0] * p[1] < 0.0).count() as f64 / (d.len() - 1) as f64)
}

impl DampingFinding {
    /// Computes both findings at the paper's wall (k = 10 kN/m, T = 1 ms, b = 35 N·s/m).
    pub fn compute() -> Result<Self, Error> {
        let base = Wall1dParams::paper(Wall1dMethod::Wtdr);
        let kt = base.controller.stiffness as f64 * base.controller.period as f64;
        let mut wtdr = Vec::new();
        for (m, bd) in DAMPING_CASES {
            wtdr.push((
                m,
                bd,
                wtdr_radius(m, bd, Estimator::Tustin)?,
                wtdr_radius(m, bd, Estimator::Backward)?,
                free_radius(m, bd, Estimator::Backward)?,
            ));
        }
        let (m, ratio) = TDPA_CASE;
        let tdpa = |bd: f64, est: Estimator| {
            let mut p = Wall1dParams::paper(Wall1dMethod::Tdpa);
            p.mass = m;
            p.device_damping = bd;
            p.controller.estimator = est;
            perturbed_equilibrium(&mut p);
            p
        };
        let stable = |p: &Wall1dParams| -> Result<bool, Error> {
            Ok(judge(&growth_stats(p, 3.0).map_err(model_error("tdpa"))?))
        };
        // TDPA's passivity controller frozen at its cap kT: the conventional wall with a
        // virtual damper B = kT on the same velocity estimate, a linear loop.
        let frozen = |bd: f64| -> Result<f64, Error> {
            let mut p = Wall1dParams::paper(Wall1dMethod::Conventional);
            p.mass = m;
            p.device_damping = bd;
            p.controller.wall_damping = kt as f32;
            Ok(closed_loop_radius(&p)
                .map_err(model_error("frozen tdpa"))?
                .unwrap_or(f64::NAN))
        };
        let damped = tdpa(ratio * kt, Estimator::Tustin);
        Ok(Self {
            wtdr,
            tdpa: TdpaCase {
                stable_undamped: stable(&tdpa(0.0, Estimator::Tustin))?,
                stable_tustin: stable(&damped)?,
                stable_backward: stable(&tdpa(ratio * kt, Estimator::Backward))?,
                alternation: force_alternation(&damped)?,
                frozen_undamped: frozen(0.0)?,
                frozen_damped: frozen(ratio * kt)?,
            },
            b: base.controller.wave_impedance as f64,
        })
    }

    /// The numbers, for `summary.json`.
    pub fn summary(&self) -> Value {
        json!({
            "wtdr": self.wtdr.iter().map(|&(m, bd, t, b, f)| json!({
                "mass": m, "device_damping": bd,
                "spectral_radius_tustin": crate::summary::num(t),
                "spectral_radius_backward": crate::summary::num(b),
                "spectral_radius_backward_free_space": crate::summary::num(f),
            })).collect::<Vec<_>>(),
            "tdpa": {
                "mass": TDPA_CASE.0, "damping_ratio": TDPA_CASE.1,
                "sim_stable_undamped": self.tdpa.stable_undamped,
                "sim_stable_tustin": self.tdpa.stable_tustin,
                "sim_stable_backward": self.tdpa.stable_backward,
                "force_alternation": crate::summary::num(self.tdpa.alternation),
                "frozen_radius_undamped": crate::summary::num(self.tdpa.frozen_undamped),
                "frozen_radius_damped": crate::summary::num(self.tdpa.frozen_damped),
            },
        })
    }

    /// The WTDR finding as one list item of the report.
    pub fn wtdr_text(&self, split: Option<&DisagreementSplit>, period: f64) -> String {
        let cases: Vec<String> = self
            .wtdr
            .iter()
            .map(|&(m, bd, rho, _, _)| {
                format!(
                    "{} at m_d = {} kg, b_d = {} N·s/m{}",
                    radius_text(rho),
                    chart::short(m),
                    chart::short(bd),
                    if rho > 1.0 + device_sim::stability::RADIUS_TOLERANCE {
                        format!(
                            " (e-folding time {} s)",
                            chart::short(e_folding(rho, period))
                        )
                    } else {
                        String::new()
                    }
                )
            })
            .collect();
        let backward: Vec<String> = self
            .wtdr
            .iter()
            .filter(|c| c.1 > 0.0)
            .map(|&(m, bd, _, r, f)| {
                format!(
                    "{} in contact and {} in free space at {} kg, {} N·s/m",
                    radius_text(r),
                    radius_text(f),
                    chart::short(m),
                    chart::short(bd)
                )
            })
            .collect();
        let free_grows = self
            .wtdr
            .iter()
            .filter(|c| c.1 > 0.0)
            .all(|c| c.4 > 1.0 + device_sim::stability::RADIUS_TOLERANCE);
        let grows = self
            .wtdr
            .iter()
            .filter(|c| c.1 > 0.0)
            .all(|c| c.2 > 1.0 + device_sim::stability::RADIUS_TOLERANCE);
        let mut t = format!(
            "- **Physical device damping destabilises WTDR with the Tustin estimate{}.** Spectral \
             radius of the closed loop (b = {} N·s/m): {}. The Tustin estimate \
             2(z − 1)/(T(z + 1)) has its pole at z = −1; a pure mass under a zero-order hold, \
             T²(z + 1)/(2m(z − 1)²), has its zero there, so without damping the two cancel and \
             the closed loop keeps a root exactly at z = −1 (marginal, the fs/2 ripple of fig. 9a). \
             A device damper b_d moves the plant's zero inside the unit circle and the root \
             outward: at z = −1 the trapezoidal spring has no gain, WTDR's two-port is \
             f_d = 2b·ẋ_d, and to first order |z| − 1 = b_d·b·T²/(3m(m − bT)), so the growth \
             falls as 1/m² with the device mass (`crates/device-sim/tests/tustin_damping.rs` \
             checks this against the closed-loop characteristic polynomial built by hand). With \
             the backward difference the radius at the damped cases is {} (a root at 1 is the \
             device's position drift, which WTDR does not render: it transmits velocity). For a real device, \
             every one of which has friction and damping, this means: with the Tustin estimate \
             WTDR is not asymptotically stable; an fs/2 force alternation grows from the encoder's \
             count steps until something outside the model (amplifier bandwidth, motor \
             inductance, the force limit) bounds it, slowly on a heavy device and within a second \
             on a light one (`wtdr scene wall1d --method wtdr --mass 0.1 --damping 5` reaches the \
             100 N limit). The backward difference has no pole there, but eq. (13) finds no passive \
             b for it (table above) and its free-space loop (eq. (22)'s fs/4 ring) {}: the \
             estimate that reproduces eq. (29) is the one a physical damper destabilises in \
             contact. See `map_wtdr_damping_mass.png`, and `map_wtdr_damping_growth.png` for the \
             e-folding time of the dominant mode.",
            if grows { "" } else { " (not in every case computed)" },
            chart::short(self.b),
            cases.join("; "),
            backward.join(", "),
            if free_grows {
                "grows at every damped case above"
            } else {
                "does not grow at every damped case above"
            },
        );
        if let Some(s) = split {
            t.push_str(&format!(
                "\n- **Why that map disagrees with the spectral radius** (`wtdr sweep --method \
                 wtdr --x damping` draws the same map at its own resolution). {} of its cells \
                 disagree: {} are stable by simulation with a radius >= 1, {} unstable by \
                 simulation with a radius < 1. Of the former, {} grow by less than the judge's {} % \
                 over the half run it compares (ρ^(N/2) < {}): a radius barely above 1 that a \
                 finite run cannot show. The other {} were run {}× as long: {} of them are then \
                 judged unstable (slow growth); of the {} still judged stable, {} have a position \
                 oscillation that grew by less than the judge's {}-count floor: the fs/2 mode grows \
                 in the force and reaches the measured position only through the plant's zero \
                 near z = −1. The judge is kept: it states what a run of the map's length shows, \
                 the radius states the limit.",
                s.disagree,
                s.sim_stable_radius_unstable,
                s.sim_unstable_radius_stable,
                s.below_growth,
                chart::short((GROWTH - 1.0) * 100.0),
                GROWTH,
                s.sim_stable_radius_unstable - s.below_growth,
                chart::short(s.longer),
                s.unstable_when_longer,
                s.sim_stable_radius_unstable - s.below_growth - s.unstable_when_longer,
                s.under_floor_when_longer,
                chart::short(device_sim::stability::AMPLITUDE_FLOOR_COUNTS),
            ));
        }
        t
    }

    /// The TDPA finding as one list item of the report.
    pub fn tdpa_text(&self) -> String {
        let c = &self.tdpa;
        let word = |s: bool| if s { "stable" } else { "unstable" };
        format!(
            "- **TDPA with a device damper below about kT/2 is less stable than without** \
             (`map_tdpa_mass.png`, the unstable tongue above the light masses): the same Tustin root. The observer and \
             controller follow Hannaford & Ryu (with the displacement observer); the damper \
             α·ẋ acts on the Tustin velocity. At m_d = {m} kg the TDPA is {} without damping, \
             {} with b_d = {r} kT (the force's sample-to-sample steps reverse in {:.0} % of \
             samples: an fs/2 alternation), and {} with b_d = {r} kT and the backward difference. \
             Frozen at its cap B = kT, the controller is the conventional wall with a damper on \
             the Tustin velocity, whose spectral radius is {} without device damping and \
             {} with b_d = {r} kT: the damper's gain at z = −1 is B, and b_d pushes the root \
             out as for WTDR. Below b_d = kT/2 the sampled spring generates energy, the observer \
             goes negative and the damper switches on; well above kT/2 the spring with the device \
             damper is passive, the observer stays positive and the damper, with it the root, \
             stays off. Without device damping the root stays at z = −1. The fault is \
             the estimate, not the observer: TDPA's damper should act on the backward difference.",
            word(c.stable_undamped),
            word(c.stable_tustin),
            100.0 * c.alternation,
            word(c.stable_backward),
            radius_text(c.frozen_undamped),
            radius_text(c.frozen_damped),
            m = chart::short(TDPA_CASE.0),
            r = chart::short(TDPA_CASE.1),
        )
    }
}

/// Decades the growth map's colours span on either side of one e-folding per run.
pub const GROWTH_DECADES: f64 = 3.0;

/// The growth of the WTDR damping map's dominant mode: `log10(τ/D)` per cell, `τ = T/ln ρ` its
/// e-folding time and `D` the run length; negative (blue) where the mode grows by more than e
/// within one run, positive (red) where it needs longer, clipped at ±[`GROWTH_DECADES`] (and
/// at the red end where ρ <= 1 + the radius tolerance: no growth).
pub fn growth_map(r: &device_sim::stability::SweepResult) -> HeatMap {
    let g = &r.grid;
    let period = g.base.controller.period as f64;
    let z = r
        .cells
        .iter()
        .map(|col| {
            col.iter()
                .map(|c| match c.radius {
                    Some(rho) if rho > 1.0 + device_sim::stability::RADIUS_TOLERANCE => {
                        (e_folding(rho, period) / g.duration).log10()
                    }
                    Some(_) => GROWTH_DECADES,
                    None => f64::NAN,
                })
                .collect()
        })
        .collect();
    let axis = |a: &device_sim::stability::GridAxis| Axis {
        label: a.param.label().into(),
        values: a.values(),
        log: a.log,
    };
    HeatMap {
        title: format!(
            "WTDR + device damping: e-folding time of the dominant mode against the {} s run \
             (blue: grows within a run)",
            chart::short(g.duration)
        ),
        x: axis(&g.x),
        y: axis(&g.y),
        z,
        clip: GROWTH_DECADES,
        z_label: "log10(e-folding time / run length) (decades)".into(),
        contour: 0.0,
        overlays: vec![],
        cell_text: None,
    }
}
