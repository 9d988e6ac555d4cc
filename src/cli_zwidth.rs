//! `wtdr zwidth`: the Z-width chart (Colgate and Brown) of every method over wall stiffness k
//! and virtual damping B for one device, its stable and passive sets, Colgate's bound and eq.
//! (29) drawn over them, and the passive-impedance envelope against frequency (Weir, Colgate and
//! Peshkin); PNG, CSV and JSON as `wtdr sweep` writes them.

use crate::args::Velocity;
use crate::progress::CellBar;
use clap::Args;
use device_sim::limits;
use device_sim::stability::{GridAxis, SweepParam};
use device_sim::wall1d::Hand;
use device_sim::zwidth::METHODS;
use std::path::PathBuf;
use wtdr_report::reproduce::zwidth::{self, paper_zwidth};

/// Arguments of `wtdr zwidth`.
#[derive(Args, Debug)]
pub struct ZwidthArgs {
    /// Device mass m_d, kg (the stable set depends on it; the passive set does not).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub mass: f64,
    /// Physical device damping b_d, N·s/m, of every method's device.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub device_damping: f64,
    /// Physical damping the `damped` method adds to the device's, N·s/m.
    #[arg(long, default_value_t = device_sim::wall1d::DEFAULT_DAMPED_DAMPING, allow_negative_numbers = true)]
    pub added_damping: f64,
    /// Sample period T, s.
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    pub period: f64,
    /// Velocity estimator of every method.
    #[arg(long, value_enum, default_value = "tustin")]
    pub velocity: Velocity,
    /// Cut-off of the filtered estimator, Hz.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub cutoff: f32,
    /// Constant hand force of the stability runs, N.
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    pub hand_force: f64,
    /// Wall stiffness range `LO,HI`, N/m (log-spaced, both > 0).
    #[arg(long, value_parser = crate::cli_sweep::parse_range, allow_hyphen_values = true, default_value = "100,1000000")]
    pub k_range: (f64, f64),
    /// Stiffness values.
    #[arg(long, default_value_t = 41)]
    pub nk: usize,
    /// Virtual wall damping range `LO,HI`, N·s/m (linear, both >= 0: the controller refuses an
    /// active damper).
    #[arg(long, value_parser = crate::cli_sweep::parse_range, allow_hyphen_values = true, default_value = "0,20")]
    pub b_range: (f64, f64),
    /// Virtual damping values.
    #[arg(long, default_value_t = 41)]
    pub nb: usize,
    /// Frequency range of the impedance envelope `LO,HI`, Hz (log-spaced, inside (0, 1/(2T));
    /// default 1 Hz to 0.95 of the Nyquist frequency).
    #[arg(long, value_parser = crate::cli_sweep::parse_range, allow_hyphen_values = true)]
    pub f_range: Option<(f64, f64)>,
    /// Frequencies of the envelope.
    #[arg(long, default_value_t = zwidth::FREQUENCIES)]
    pub nf: usize,
    /// Simulated time per stability cell, s.
    #[arg(long, default_value_t = device_sim::presets::MAP_DURATION, allow_negative_numbers = true)]
    pub duration: f64,
    /// Output directory.
    #[arg(long, default_value = "zwidth")]
    pub out: PathBuf,
    /// Base name of the files written (NAME.png, NAME_envelope.png, NAME.csv,
    /// NAME_envelope.csv, NAME.json).
    #[arg(long, default_value = "zwidth")]
    pub name: String,
    /// Title of the chart; the fixed parameters follow it.
    #[arg(long, default_value = zwidth::TITLE)]
    pub title: String,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `Ok` when `v` is finite and, with `positive`, > 0 (else ≥ 0): the message names `flag`.
fn check(flag: &str, v: f64, positive: bool) -> Result<(), String> {
    let ok = v.is_finite() && if positive { v > 0.0 } else { v >= 0.0 };
    if ok {
        Ok(())
    } else {
        let want = if positive { "> 0" } else { ">= 0" };
        Err(format!("{flag} must be finite and {want}, got {v}"))
    }
}

/// Runs `wtdr zwidth`.
pub fn run(a: &ZwidthArgs) -> Result<(), String> {
    check("--mass", a.mass, true)?;
    check("--device-damping", a.device_damping, false)?;
    check("--added-damping", a.added_damping, false)?;
    check("--period", a.period, true)?;
    check("--duration", a.duration, true)?;
    for (flag, n) in [("--nk", a.nk), ("--nb", a.nb)] {
        if n == 0 {
            return Err(format!("{flag} 0: the chart needs at least one value"));
        }
    }
    if a.nf < 2 {
        return Err(format!(
            "--nf {}: the envelope needs at least two frequencies",
            a.nf
        ));
    }
    let (k0, k1) = a.k_range;
    if !(k0.is_finite() && k1.is_finite() && k0 > 0.0 && k1 > 0.0 && k0 < k1) {
        return Err(format!(
            "--k-range {k0},{k1}: stiffness is log-spaced, both ends must be > 0 and LO < HI"
        ));
    }
    let (b0, b1) = a.b_range;
    if !(b0.is_finite() && b1.is_finite() && b0 >= 0.0 && b0 <= b1) {
        return Err(format!(
            "--b-range {b0},{b1}: both ends finite, 0 <= LO <= HI (the controller refuses B < 0)"
        ));
    }
    let nyquist = 0.5 / a.period;
    let (f0, f1) = a
        .f_range
        .unwrap_or((1.0_f64.min(0.5 * nyquist), 0.95 * nyquist));
    if !(f0 > 0.0 && f1 < nyquist && f0 < f1) {
        return Err(format!(
            "--f-range {f0},{f1}: needs 0 < LO < HI < 1/(2T) = {nyquist} Hz"
        ));
    }
    crate::cli_sweep::check_file_name(&a.name)?;
    limits::grid_cells(a.nk, a.nb).map_err(|e| e.to_string())?;
    let per_cell = limits::samples(a.duration, a.period, "--duration / --period")
        .map_err(|e| e.to_string())?;
    limits::sweep_samples(METHODS.len() * a.nk * a.nb, per_cell).map_err(|e| e.to_string())?;
    let mut z = paper_zwidth((a.nk, a.nb), a.duration);
    z.base.mass = a.mass;
    z.base.device_damping = a.device_damping;
    z.base.hand = Hand::Force(a.hand_force);
    z.base.controller.period = a.period as f32;
    z.base.controller.estimator = a.velocity.estimator(a.cutoff);
    z.added_damping = a.added_damping;
    z.stiffness.lo = k0;
    z.stiffness.hi = k1;
    z.damping.lo = b0;
    z.damping.hi = b1;
    z.frequencies = GridAxis {
        param: SweepParam::Period,
        lo: f0,
        hi: f1,
        n: a.nf,
        log: true,
    };
    let bar = CellBar::new(!a.quiet);
    let r = zwidth::zwidth_to_files(&a.out, &a.name, &a.title, &z, &|done, total| {
        bar.update(done, total)
    })
    .map_err(|e| e.to_string())?;
    for m in &r.methods {
        let stable = m.stable.iter().flatten().filter(|&&s| s).count();
        let passive = m
            .required
            .as_ref()
            .map_or("n/a".to_string(), |_| m.passive_cells(&z).len().to_string());
        println!(
            "{}: {stable} of {} cells stable, {passive} passive",
            m.method.name(),
            a.nk * a.nb
        );
    }
    println!(
        "Wrote {}/{}{{.png,_envelope.png,.csv,_envelope.csv,.json}}",
        a.out.display(),
        a.name
    );
    Ok(())
}
