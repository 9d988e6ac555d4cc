//! Exact zero-order-hold integration of the device (eq. (10) with physical damping) and the
//! plant-side stored energy of DESIGN.md, in `f64`.
//!
//! Between two samples the controller's force is held, so `m x'' = F - c x' - s x` is a linear
//! ODE with constant input and its solution over one period is exact:
//! `[x, v](k+1) = Phi [x, v](k) + Gamma F(k)`. For a free mass with damping (`s = 0`) the
//! matrices are written in closed form with `a = c/m`, `E = exp(-aT)`:
//! `Phi = [[1, (1-E)/a], [0, E]]`, `Gamma = [(T - (1-E)/a)/c, (1-E)/c]`, which tend to
//! `[[1, T], [0, 1]]` and `[T^2/(2m), T/m]` as `c -> 0`. With a hand spring (`s > 0`) the same
//! matrices come from the exponential of the augmented matrix `[[A, B], [0, 0]]`.

use wtdr_core::Lane;

/// One-period transition of a mass-damper-spring under a held force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Zoh<R = f64> {
    /// State transition `Phi` over one period, acting on `[x, v]`.
    pub phi: [[R; 2]; 2],
    /// Input matrix `Gamma` for the held force.
    pub gamma: [R; 2],
}

impl Zoh {
    /// Exact one-period map of `m x'' = F - damping x' - stiffness x` over `period` seconds.
    ///
    /// `mass > 0`, `damping >= 0` (N·s/m), `stiffness >= 0` (N/m); callers validate.
    pub fn new(mass: f64, damping: f64, stiffness: f64, period: f64) -> Self {
        if stiffness == 0.0 {
            Self::mass_damper(mass, damping, period)
        } else {
            Self::by_exponential(mass, damping, stiffness, period)
        }
    }

    fn mass_damper(m: f64, c: f64, t: f64) -> Self {
        let a = c / m;
        let at = a * t;
        // g1 = (1 - E)/a and g2 = (T - g1)/a, by series where a*T is tiny to avoid cancellation.
        let (e, g1, g2) = if at < 1e-5 {
            let g1 = t * (1.0 - at / 2.0 + at * at / 6.0);
            let g2 = t * t * (0.5 - at / 6.0 + at * at / 24.0);
            (1.0 - at + at * at / 2.0, g1, g2)
        } else {
            let em1 = (-at).exp_m1();
            let g1 = -em1 / a;
            (1.0 + em1, g1, (t - g1) / a)
        };
        Self {
            phi: [[1.0, g1], [0.0, e]],
            gamma: [g2 / m, g1 / m],
        }
    }

    fn by_exponential(m: f64, c: f64, s: f64, t: f64) -> Self {
        let mut g = [[0.0; 3]; 3];
        g[0][1] = t;
        g[1][0] = -s / m * t;
        g[1][1] = -c / m * t;
        g[1][2] = t / m;
        let e = expm3(g);
        Self {
            phi: [[e[0][0], e[0][1]], [e[1][0], e[1][1]]],
            gamma: [e[0][2], e[1][2]],
        }
    }
}

impl<R: Lane<Scalar = f64>> Zoh<R> {
    /// Advances `[x, v]` by one period under the held force `force` (N).
    #[inline(always)]
    pub fn advance(&self, x: R, v: R, force: R) -> (R, R) {
        (
            self.phi[0][0] * x + self.phi[0][1] * v + self.gamma[0] * force,
            self.phi[1][0] * x + self.phi[1][1] * v + self.gamma[1] * force,
        )
    }

    /// The maps of `LANES` runs as the lanes of one.
    pub fn from_lanes(lane: impl Fn(usize) -> Zoh) -> Self {
        Self {
            phi: [0, 1].map(|r| [0, 1].map(|c| R::from_fn(|i| lane(i).phi[r][c]))),
            gamma: [0, 1].map(|r| R::from_fn(|i| lane(i).gamma[r])),
        }
    }
}

/// Matrix exponential of a 3x3 matrix by scaling and squaring with a 20-term Taylor series
/// (accurate to round-off for the norms a one-period plant map has).
fn expm3(a: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let norm = a
        .iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut squarings = 0;
    let mut scale = 1.0;
    while norm * scale > 0.25 && squarings < 60 {
        scale *= 0.5;
        squarings += 1;
    }
    let mut x = [[0.0; 3]; 3];
    for (i, row) in x.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = a[i][j] * scale;
        }
    }
    let mut result = identity3();
    let mut term = identity3();
    for n in 1..=20 {
        term = mul3(&term, &x);
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v /= n as f64;
            }
        }
        for i in 0..3 {
            for j in 0..3 {
                result[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..squarings {
        result = mul3(&result, &result);
    }
    result
}

fn identity3() -> [[f64; 3]; 3] {
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
}

fn mul3(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|m| a[i][m] * b[m][j]).sum();
        }
    }
    c
}

/// Plant-side stored energy of DESIGN.md: `E(k) = sum_j f_d(j) (x((j+1)T) - x(jT))`, the work
/// the held controller force `f_d` (positive = pushing the device back, eq. (10)) absorbs from
/// the device. Negative values mean the virtual environment generated energy.
///
/// Kept as a Kahan-compensated `f64` sum so long runs do not drift.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantEnergy<R = f64> {
    sum: R,
    compensation: R,
}

impl<R: Lane> PlantEnergy<R> {
    /// Adds the work of force `f_d` (N) held while the exact position moved by `dx` (m).
    #[inline(always)]
    pub fn add(&mut self, f_d: R, dx: R) {
        let y = f_d * dx - self.compensation;
        let t = self.sum + y;
        self.compensation = (t - self.sum) - y;
        self.sum = t;
    }

    /// Back to zero in the lanes where `mask` holds.
    #[inline(always)]
    pub fn reset_where(&mut self, mask: R::Mask) {
        self.sum = R::select(mask, R::ZERO, self.sum);
        self.compensation = R::select(mask, R::ZERO, self.compensation);
    }

    /// The accumulated energy in joules.
    #[inline(always)]
    pub fn value(&self) -> R {
        self.sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent reference: classical RK4 with 10^4 substeps of `m x'' = F - c x' - s x`.
    fn rk4(m: f64, c: f64, s: f64, t: f64, x: f64, v: f64, f: f64) -> (f64, f64) {
        let n = 10_000;
        let h = t / n as f64;
        let acc = |x: f64, v: f64| (f - c * v - s * x) / m;
        let (mut x, mut v) = (x, v);
        for _ in 0..n {
            let (k1x, k1v) = (v, acc(x, v));
            let (k2x, k2v) = (v + h / 2.0 * k1v, acc(x + h / 2.0 * k1x, v + h / 2.0 * k1v));
            let (k3x, k3v) = (v + h / 2.0 * k2v, acc(x + h / 2.0 * k2x, v + h / 2.0 * k2v));
            let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
            x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        (x, v)
    }

    #[test]
    fn free_mass_is_the_constant_acceleration_parabola() {
        // Newton with constant force: x = x0 + v0 T + F T^2 / (2m), v = v0 + F T / m.
        let (m, t, f) = (1.0, 1e-3, 3.0);
        let z = Zoh::new(m, 0.0, 0.0, t);
        let (x, v) = z.advance(0.2, -0.5, f);
        assert!((x - (0.2 - 0.5 * t + f * t * t / (2.0 * m))).abs() < 1e-15);
        assert!((v - (-0.5 + f * t / m)).abs() < 1e-15);
    }

    #[test]
    fn damped_mass_matches_rk4_for_every_damping_regime() {
        for &c in &[1e-9, 1e-3, 0.5, 5.0, 200.0, 5e4] {
            let z = Zoh::new(0.7, c, 0.0, 1e-3);
            let (x, v) = z.advance(0.01, 0.3, -2.0);
            let (xr, vr) = rk4(0.7, c, 0.0, 1e-3, 0.01, 0.3, -2.0);
            assert!((x - xr).abs() < 1e-13, "c={c}: {x} vs {xr}");
            assert!((v - vr).abs() < 1e-11, "c={c}: {v} vs {vr}");
        }
    }

    #[test]
    fn closed_form_and_matrix_exponential_agree() {
        // With zero stiffness the augmented exponential must give the closed-form matrices.
        for &c in &[0.0, 0.2, 30.0] {
            let a = Zoh::mass_damper(1.3, c, 2e-3);
            let b = Zoh::by_exponential(1.3, c, 0.0, 2e-3);
            for i in 0..2 {
                assert!((a.gamma[i] - b.gamma[i]).abs() < 1e-15);
                for j in 0..2 {
                    assert!((a.phi[i][j] - b.phi[i][j]).abs() < 1e-14);
                }
            }
        }
    }

    #[test]
    fn hand_spring_matches_rk4() {
        let z = Zoh::new(1.2, 4.0, 800.0, 1e-3);
        let (x, v) = z.advance(0.003, -0.1, 1.5);
        let (xr, vr) = rk4(1.2, 4.0, 800.0, 1e-3, 0.003, -0.1, 1.5);
        assert!((x - xr).abs() < 1e-13 && (v - vr).abs() < 1e-11);
    }

    #[test]
    fn energy_of_a_constant_force_is_force_times_distance() {
        // W = F * (x_end - x_start) for a constant force, however the path is cut.
        let mut e = PlantEnergy::default();
        let mut x = 0.0;
        for n in 0..100_000 {
            let dx = 1e-6 * ((n % 7) as f64 - 3.0);
            e.add(2.5, dx);
            x += dx;
        }
        assert!((e.value() - 2.5 * x).abs() < 1e-12);
    }
}
