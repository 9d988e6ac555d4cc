//! `wtdr band`: the passive range of `b` (eq. 29 in closed form where it holds, otherwise eq. 13
//! applied to the implemented WTDR with its velocity estimator, integrator and wall damping) and
//! Colgate's bound for the conventional wall.

use crate::args::{to_f32, SampledWall, Velocity, WallIntegrator};
use clap::Args;
use serde_json::json;
use wtdr_core::analysis::{required_damping, wtdr_band, BandSource};
use wtdr_core::controller::{Method, Params};
use wtdr_core::passivity::{colgate_min_damping, Band};

/// Arguments of `wtdr band`.
#[derive(Args, Debug)]
pub struct BandArgs {
    /// The wall's stiffness and sample period.
    #[command(flatten)]
    pub wall: SampledWall,
    /// Test the implemented WTDR with this velocity estimator (eq. 13, probed from the
    /// controller's step) instead of the closed form of eq. (29).
    #[arg(long, value_enum)]
    pub velocity: Option<Velocity>,
    /// Cut-off of the filtered estimator, Hz.
    #[arg(long, default_value_t = 100.0)]
    pub cutoff: f32,
    /// Wall integrator of the implemented WTDR.
    #[arg(long, value_enum, default_value = "trapezoidal")]
    pub integrator: WallIntegrator,
    /// Virtual wall damping B, N·s/m: of the WTDR environment (its band then comes from eq. 13 on
    /// the implemented WTDR; eq. 29 holds for B = 0 only) and of the conventional wall.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub wall_damping: f64,
    /// Also report, for this wave impedance b (N·s/m), the device damping that eq. (13) asks of
    /// the implemented WTDR (negative: passive without damping).
    #[arg(long, short = 'b', allow_negative_numbers = true)]
    pub impedance: Option<f64>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `wtdr band`.
pub fn run(a: &BandArgs) -> Result<(), String> {
    let kt = a.wall.stiffness * a.wall.period();
    let params = |estimator| -> Result<Params, String> {
        Ok(Params {
            stiffness: to_f32(a.wall.stiffness, "stiffness k")?,
            period: to_f32(a.wall.period(), "period T")?,
            wall_damping: to_f32(a.wall_damping, "wall damping")?,
            estimator,
            integrator: a.integrator.integrator(),
            ..Params::default()
        })
    };
    let estimator = a.velocity.unwrap_or(Velocity::Tustin).estimator(a.cutoff);
    let p = params(estimator)?;
    let (method, band) =
        wtdr_band(&p.renderer_params(), a.velocity.is_some()).map_err(|e| e.to_string())?;
    let source = match method {
        BandSource::ClosedForm => "closed form, eqs. (27)-(29)".to_string(),
        BandSource::Eq13 => format!(
            "eq. (13) on the implemented WTDR ({} velocity, {} wall, wall damping B = {} N·s/m){}",
            estimator.name(),
            p.integrator.name(),
            p.wall_damping,
            if a.wall_damping != 0.0 {
                "; the closed form of eq. (29) holds for B = 0 only"
            } else {
                ""
            }
        ),
    };
    let at_impedance = match a.impedance {
        None => None,
        Some(b) => {
            let q = Params {
                wave_impedance: to_f32(b, "wave impedance b")?,
                ..p
            };
            Some((
                b,
                required_damping(Method::Wtdr, &q.renderer_params()).map_err(|e| e.to_string())?,
            ))
        }
    };
    let colgate = colgate_min_damping(a.wall.stiffness, a.wall.period(), a.wall_damping);
    if a.json {
        let (lo, hi) = match band {
            Some(Band { lo, hi }) => (Some(lo), hi),
            None => (None, None),
        };
        let ratio = band.map(|b| b.ratio(p.stiffness as f64, p.period as f64));
        let out = json!({
            "stiffness": a.wall.stiffness,
            "period": a.wall.period(),
            "kt": kt,
            "wall_damping": a.wall_damping,
            "band_method": match method {
                BandSource::ClosedForm => "closed-form",
                BandSource::Eq13 => "eq13",
            },
            "source": source,
            "b_min": lo,
            "b_max": hi,
            "b_min_ratio": ratio.map(|r| r.lo),
            "b_max_ratio": ratio.and_then(|r| r.hi),
            "b_max_beyond_search": band.is_some() && hi.is_none(),
            "search_ratio_range": [0.05, 30.0],
            "conventional_damping_min": colgate,
            "impedance": at_impedance.map(|x| x.0),
            "required_damping_at_impedance": at_impedance.map(|x| x.1),
        });
        println!("{out}");
        return Ok(());
    }
    println!(
        "wall k = {} N/m, T = {} s, kT = {} N·s/m",
        a.wall.stiffness,
        a.wall.period(),
        kt
    );
    println!("WTDR passive band ({source}):");
    match band {
        None => println!("  none: no b with 0.05 <= b/(kT) <= 30 passes"),
        Some(b @ Band { lo, hi }) => {
            let ratio = b.ratio(p.stiffness as f64, p.period as f64);
            println!("  b_min = {lo:.6} N·s/m   (b/(kT) = {:.6})", ratio.lo);
            match (hi, ratio.hi) {
                (Some(hi), Some(r)) => println!("  b_max = {hi:.6} N·s/m   (b/(kT) = {r:.6})"),
                _ => println!("  b_max: none below b/(kT) = 30 (the search limit)"),
            }
        }
    }
    if let Some((b, need)) = at_impedance {
        println!(
            "At b = {b} N·s/m ({} velocity): eq. (13) asks for device damping b_d > {need:.6} N·s/m ({})",
            estimator.name(),
            if need < 0.0 { "passive with none" } else { "not passive without it" }
        );
    }
    println!(
        "Conventional wall (eq. 14, Colgate): passive only with device damping b_d > kT/2 + |B| = {colgate:.6} N·s/m"
    );
    Ok(())
}
