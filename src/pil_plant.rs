//! The `wall1d` plant of `device-sim` ([`device_sim::wall1d::Wall1dPlant`]: the device with
//! any hand model, its encoder and the plant-side energy) as a processor-in-the-loop plant, with
//! the control step left to a [`firmware_link::pil::Stepper`].

use device_sim::wall1d::{Wall1dParams, Wall1dPlant};
use firmware_link::pil::Plant;
use wtdr_core::controller::{Method, Params, Sample};

/// `wall1d`'s plant, driven by [`firmware_link::pil::run`].
#[derive(Clone, Debug)]
pub struct PilWall1d(Wall1dPlant);

impl PilWall1d {
    /// The plant of `p` and the controller method and parameters it is rendered with,
    /// validated exactly as the scene validates them.
    pub fn new(p: &Wall1dParams) -> Result<(Self, Method, Params), String> {
        let (plant, method, params) = Wall1dPlant::new(p).map_err(|e| e.to_string())?;
        Ok((Self(plant), method, params))
    }
}

impl Plant for PilWall1d {
    fn sample(&self) -> Sample {
        self.0.read().sample
    }

    fn advance(&mut self, output: &[f32; 2], _period: f64) {
        self.0.apply(output[0] as f64);
    }

    fn position(&self) -> f64 {
        self.0.position()
    }

    fn velocity(&self) -> f64 {
        self.0.velocity()
    }

    fn energy(&self) -> f64 {
        self.0.energy()
    }
}
