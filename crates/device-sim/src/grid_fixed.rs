//! The parameters every cell of a stability grid shares (all but its two axes), so that a map's
//! JSON and title record how it was made: the method, the scene's values the axes leave alone,
//! the run length and the start.

use crate::stability::{Grid, SweepParam};
use crate::table::f32_decimal;
use crate::wall1d::{Hand, Wall1dMethod};
use wtdr_core::velocity::Estimator;

/// The value of a fixed parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FixedValue {
    /// A number in the parameter's unit (an `f32` parameter as the decimal it stands for).
    Number(f64),
    /// A name (method, estimator, ...).
    Text(&'static str),
}

/// One parameter that every cell of a grid shares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedParam {
    /// Its key (a JSON field), e.g. `mass`.
    pub key: &'static str,
    /// Its symbol in a chart title, e.g. `m_d`.
    pub symbol: &'static str,
    /// Its value.
    pub value: FixedValue,
    /// The unit of a number (`""` for a name or a pure number).
    pub unit: &'static str,
    /// Whether a chart title shows it (the ones that set the dynamics; the encoder, limits and
    /// start are in the JSON only).
    pub in_title: bool,
}

impl Grid {
    /// The parameters every cell shares: what the map depends on besides its two axes, in the
    /// order a title lists them.
    pub fn fixed(&self) -> Vec<FixedParam> {
        let b = &self.base;
        let c = &b.controller;
        let swept = |p: SweepParam| self.x.param == p || self.y.param == p;
        let wtdr = b.method == Wall1dMethod::Wtdr;
        let num = |key, symbol, v: f64, unit, in_title| FixedParam {
            key,
            symbol,
            value: FixedValue::Number(v),
            unit,
            in_title,
        };
        let text = |key, symbol, v: &'static str, in_title| FixedParam {
            key,
            symbol,
            value: FixedValue::Text(v),
            unit: "",
            in_title,
        };
        let mut out = vec![text("method", "method", b.method.name(), false)];
        if !swept(SweepParam::Mass) {
            out.push(num("mass", "m_d", b.mass, "kg", true));
        }
        if !swept(SweepParam::Stiffness) {
            out.push(num("stiffness", "k", f32_decimal(c.stiffness), "N/m", true));
        }
        if !swept(SweepParam::Period) {
            out.push(num("period", "T", f32_decimal(c.period), "s", true));
        }
        if wtdr && !swept(SweepParam::ImpedanceRatio) {
            let b = f32_decimal(c.wave_impedance);
            out.push(num("wave_impedance", "b", b, "N·s/m", true));
        }
        if wtdr {
            let d = f32_decimal(c.delay);
            out.push(num("delay", "T_d", d, "s", d != 0.0));
            out.push(text("integrator", "integrator", c.integrator.name(), false));
        }
        if !swept(SweepParam::DampingRatio) {
            let d = b.device_damping;
            out.push(num("device_damping", "b_d", d, "N·s/m", d != 0.0));
        }
        let wall_damping = f32_decimal(c.wall_damping);
        out.push(num(
            "wall_damping",
            "B",
            wall_damping,
            "N·s/m",
            wall_damping != 0.0,
        ));
        out.push(text("estimator", "velocity", c.estimator.name(), true));
        if let Estimator::Filtered { cutoff_hz } = c.estimator {
            out.push(num("cutoff", "f_c", f32_decimal(cutoff_hz), "Hz", true));
        }
        // A constant hand force, or the passive hand's four parameters.
        if let Hand::Force(f) = b.hand {
            out.push(num("hand_force", "f_h", f, "N", true));
        }
        if let Hand::Impedance { mass, damping, .. } = b.hand {
            out.push(num("hand_mass", "m_h", mass, "kg", true));
            out.push(num("hand_damping", "b_h", damping, "N·s/m", true));
        }
        if let Hand::Impedance {
            stiffness,
            setpoint,
            ..
        } = b.hand
        {
            out.push(num("hand_stiffness", "k_h", stiffness, "N/m", true));
            out.push(num("hand_setpoint", "x_h", setpoint, "m", true));
        }
        out.push(num(
            "counts_per_metre",
            "counts/m",
            f32_decimal(b.counts_per_metre()),
            "1/m",
            false,
        ));
        out.push(num(
            "force_limit",
            "f_max",
            f32_decimal(c.force_limit),
            "N",
            false,
        ));
        out.push(num("duration", "run", self.duration, "s", true));
        out.push(text(
            "start",
            "start",
            "perturbed equilibrium (device_sim::stability::perturbed_equilibrium)",
            false,
        ));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::GridAxis;
    use crate::wall1d::Wall1dParams;

    fn axis(param: SweepParam) -> GridAxis {
        GridAxis {
            param,
            lo: 1.0,
            hi: 2.0,
            n: 2,
            log: false,
        }
    }

    fn grid(method: Wall1dMethod, x: SweepParam, y: SweepParam) -> Grid {
        Grid {
            base: Wall1dParams::paper(method),
            x: axis(x),
            y: axis(y),
            duration: 3.0,
        }
    }

    fn keys(g: &Grid) -> Vec<&'static str> {
        g.fixed().iter().map(|f| f.key).collect()
    }

    /// The axes are not fixed: a parameter that an axis sweeps is left out, the others stay;
    /// WTDR's wave impedance is left out of a method without one.
    #[test]
    fn the_swept_parameters_are_not_fixed() {
        use SweepParam::{DampingRatio, ImpedanceRatio, Mass, Stiffness};
        let cases = [
            (
                Wall1dMethod::Wtdr,
                ImpedanceRatio,
                Mass,
                ["wave_impedance", "mass"],
                "delay",
            ),
            (
                Wall1dMethod::Damped,
                DampingRatio,
                Stiffness,
                ["device_damping", "stiffness"],
                "mass",
            ),
            (
                Wall1dMethod::Tdpa,
                DampingRatio,
                Mass,
                ["wave_impedance", "mass"],
                "period",
            ),
        ];
        for (method, x, y, absent, present) in cases {
            let k = keys(&grid(method, x, y));
            assert!(absent.iter().all(|a| !k.contains(a)), "{method:?}: {k:?}");
            assert!(
                k.contains(&present) && k.contains(&"hand_force"),
                "{method:?}: {k:?}"
            );
        }
    }

    /// The values are the paper's scene (DESIGN.md: m_d = 1 kg, f_h = 3 N, T = 1 ms) as given:
    /// the 1 ms period in the controller's f32 is recorded as 0.001, the decimal it stands for.
    #[test]
    fn values_are_the_scenes() {
        let g = grid(
            Wall1dMethod::Wtdr,
            SweepParam::ImpedanceRatio,
            SweepParam::Stiffness,
        );
        let f = g.fixed();
        let get = |k: &str| f.iter().find(|p| p.key == k).map(|p| p.value);
        assert_eq!(get("period"), Some(FixedValue::Number(0.001)));
        assert_eq!(get("mass"), Some(FixedValue::Number(1.0)));
        assert_eq!(get("duration"), Some(FixedValue::Number(3.0)));
        assert_eq!(get("method"), Some(FixedValue::Text("wtdr")));
        assert_eq!(get("hand_force"), Some(FixedValue::Number(3.0)));
    }
}
