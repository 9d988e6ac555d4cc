//! The value a sweep parameter has in a scene's parameters: the inverse of the sweep's setting
//! of it, so that a map can mark where the live scene sits.

use crate::stability::SweepParam;
use crate::wall1d::Wall1dParams;

impl SweepParam {
    /// The value of this parameter in `p` (ratios over `p`'s own `k` and `T`, as the sweep sets
    /// them).
    pub fn value_in(self, p: &Wall1dParams) -> f64 {
        let c = &p.controller;
        let kt = c.stiffness as f64 * c.period as f64;
        match self {
            SweepParam::ImpedanceRatio => c.wave_impedance as f64 / kt,
            SweepParam::DampingRatio => p.device_damping / kt,
            SweepParam::Mass => p.mass,
            SweepParam::Stiffness => c.stiffness as f64,
            SweepParam::Period => c.period as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::stability::{Grid, GridAxis, SweepParam};
    use crate::wall1d::{Wall1dMethod, Wall1dParams};

    #[test]
    fn value_in_reads_back_what_a_grid_cell_sets() {
        for (xp, yp) in [
            (SweepParam::ImpedanceRatio, SweepParam::Mass),
            (SweepParam::DampingRatio, SweepParam::Stiffness),
            (SweepParam::ImpedanceRatio, SweepParam::Period),
        ] {
            let axis = |param, lo, hi| GridAxis {
                param,
                lo,
                hi,
                n: 3,
                log: true,
            };
            let grid = Grid {
                base: Wall1dParams::paper(Wall1dMethod::Wtdr),
                x: axis(xp, 0.5, 2.0),
                y: axis(
                    yp,
                    if yp == SweepParam::Period { 5e-4 } else { 0.5 },
                    if yp == SweepParam::Period { 2e-3 } else { 2e3 },
                ),
                duration: 0.1,
            };
            for i in 0..3 {
                for j in 0..3 {
                    let (x, y) = (grid.x.value(i), grid.y.value(j));
                    let p = grid.params_at(x, y);
                    // f32 parameters: relative 1e-6.
                    assert!((xp.value_in(&p) - x).abs() <= 1e-6 * x, "{xp:?} {x}");
                    assert!((yp.value_in(&p) - y).abs() <= 1e-6 * y, "{yp:?} {y}");
                }
            }
        }
    }
}
