//! The `wall1d` plant of `device-sim` without its controller, for processor-in-the-loop runs:
//! the same exact zero-order-hold map ([`device_sim::plant::Zoh`]), encoder rounding and
//! plant-side energy ([`device_sim::plant::PlantEnergy`]) as `device_sim::wall1d::Wall1d`, with
//! the control step left to a [`firmware_link::pil::Stepper`].

use device_sim::plant::{PlantEnergy, Zoh};
use device_sim::wall1d::{Hand, Wall1dParams};
use firmware_link::pil::Plant;
use wtdr_core::controller::{Method, Params, Sample};

/// `wall1d` with a constant hand force.
#[derive(Clone, Debug)]
pub struct Wall1dPlant {
    zoh: Zoh,
    hand: f64,
    counts_per_unit: f64,
    x: f64,
    v: f64,
    energy: PlantEnergy,
}

impl Wall1dPlant {
    /// The plant of `p` and the controller method and parameters it is rendered with. Only the
    /// constant-force hand is supported here.
    pub fn new(p: &Wall1dParams) -> Result<(Self, Method, Params), String> {
        let Hand::Force(hand) = p.hand else {
            return Err(
                "processor-in-the-loop wall1d supports the constant hand force only".into(),
            );
        };
        // Validates exactly as the simulator does.
        device_sim::wall1d::Wall1d::new(p).map_err(|e| e.to_string())?;
        let controller = p.controller;
        let plant = Self {
            zoh: Zoh::new(p.mass, p.device_damping, 0.0, controller.period as f64),
            hand,
            counts_per_unit: p.counts_per_metre() as f64,
            x: p.x0,
            v: p.v0,
            energy: PlantEnergy::default(),
        };
        Ok((plant, p.method.controller_method(), controller))
    }
}

impl Plant for Wall1dPlant {
    fn sample(&self) -> Sample {
        // Encoder rounding as `Wall1d::counts`: nearest count, non-finite reads as i32::MAX.
        let c = (self.x * self.counts_per_unit).round();
        Sample {
            counts: [if c.is_nan() { i32::MAX } else { c as i32 }, 0],
            hand: [self.hand as f32, 0.0],
        }
    }

    fn advance(&mut self, output: &[f32; 2], _period: f64) {
        let f = output[0] as f64;
        let (x1, v1) = self.zoh.advance(self.x, self.v, self.hand - f);
        self.energy.add(f, x1 - self.x);
        self.x = x1;
        self.v = v1;
    }

    fn position(&self) -> f64 {
        self.x
    }

    fn velocity(&self) -> f64 {
        self.v
    }

    fn energy(&self) -> f64 {
        self.energy.value()
    }
}
