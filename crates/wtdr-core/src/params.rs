//! The controller's parameters: the renderer's, shared by every device and read along the
//! coordinate the wall is rendered in, and the device's own ([`Device`]), each in its own units
//! (counts per metre and a limit in metres for the 1-DOF axis; counts per radian and a limit in
//! radians for the two-link brake shafts). [`crate::controller::Config::new`] validates them.

use crate::renderer::{renderer_params, RendererParams};
use crate::two_link::TwoLinkParams;

/// Parameters of the 1-DOF device: one axis with a force actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OneDofParams {
    /// Encoder counts per metre.
    pub counts_per_metre: f32,
    /// A position with `|x| >` this is a fault, m.
    pub position_limit: f32,
}

impl Default for OneDofParams {
    fn default() -> Self {
        Self {
            counts_per_metre: 1e6,
            position_limit: 1.0,
        }
    }
}

/// Which device the controller drives, with its own parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Device {
    /// A single axis with a force actuator: `output[0]` is the force (N).
    OneDof(OneDofParams),
    /// The two-link arm with two passive brakes: `output` are the brake currents (A).
    TwoLink(TwoLinkParams),
}

impl Default for Device {
    fn default() -> Self {
        Device::OneDof(OneDofParams::default())
    }
}

impl Device {
    /// True for the two-link brake device.
    pub const fn is_two_link(&self) -> bool {
        matches!(self, Device::TwoLink(_))
    }
}

renderer_params! {
    /// Plain parameters: the renderer's ([`RendererParams`]) and the device;
    /// [`crate::controller::Config::new`] validates them. `Default` is the paper's fig. 9a scene
    /// on the 1-DOF device.
    pub struct Params {
        /// The device and its own parameters.
        pub device: Device,
    }
}

impl Default for Params {
    fn default() -> Self {
        Self::new(&RendererParams::default(), Device::default())
    }
}

impl Params {
    /// The renderer's parameters `r` on `device`.
    pub const fn new(r: &RendererParams, device: Device) -> Self {
        Self {
            wave_impedance: r.wave_impedance,
            delay: r.delay,
            stiffness: r.stiffness,
            wall_damping: r.wall_damping,
            wall_position: r.wall_position,
            period: r.period,
            estimator: r.estimator,
            integrator: r.integrator,
            force_limit: r.force_limit,
            device,
        }
    }

    /// The renderer's part.
    pub const fn renderer_params(&self) -> RendererParams {
        RendererParams {
            wave_impedance: self.wave_impedance,
            delay: self.delay,
            stiffness: self.stiffness,
            wall_damping: self.wall_damping,
            wall_position: self.wall_position,
            period: self.period,
            estimator: self.estimator,
            integrator: self.integrator,
            force_limit: self.force_limit,
        }
    }
}
