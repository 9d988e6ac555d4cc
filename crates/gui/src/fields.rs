//! The numeric parameters of each scene, described once: key, label, unit, display scale, getter
//! and setter in SI units. The controls panel shows them under their labels; the setup link
//! ([`crate::link`]) writes and reads them under their keys.

use device_sim::wall1d::Hand;
use wtdr_core::controller::Device;

use crate::session::{SceneKind, SceneParams};

/// One numeric parameter: where it lives in [`SceneParams`] and how it is shown.
pub struct Field {
    /// Key of the field in the setup link (and the panel's name for it).
    pub key: &'static str,
    /// Label of the field in the controls panel.
    pub label: &'static str,
    /// Unit of the value shown.
    pub unit: &'static str,
    /// Shown value = stored value × scale (for example s shown as ms).
    pub scale: f64,
    /// The stored value, in SI units.
    pub get: fn(&SceneParams) -> f64,
    /// Sets the stored value, in SI units.
    pub set: fn(&mut SceneParams, f64),
}

/// A [`Field`] row: key, label, unit, scale, then where the value lives: a place in
/// [`SceneParams`] after the type it is stored as (`f64`, or `f32` for the controller's), or
/// `fn` and the getter and setter.
macro_rules! field {
    ($key:literal, $label:literal, $unit:literal, $scale:expr, f32 $($place:ident).+) => {
        Field {
            key: $key,
            label: $label,
            unit: $unit,
            scale: $scale,
            get: |p: &SceneParams| p.$($place).+ as f64,
            set: |p: &mut SceneParams, v: f64| p.$($place).+ = v as f32,
        }
    };
    ($key:literal, $label:literal, $unit:literal, $scale:expr, fn $get:expr, $set:expr) => {
        Field {
            key: $key,
            label: $label,
            unit: $unit,
            scale: $scale,
            get: $get,
            set: $set,
        }
    };
    ($key:literal, $label:literal, $unit:literal, $scale:expr, f64 $($place:ident).+) => {
        Field {
            key: $key,
            label: $label,
            unit: $unit,
            scale: $scale,
            get: |p: &SceneParams| p.$($place).+,
            set: |p: &mut SceneParams, v: f64| p.$($place).+ = v,
        }
    };
}

const WALL1D_FIELDS: &[Field] = &[
    field!("b", "wave impedance b", "N·s/m", 1.0, f32 wall1d.controller.wave_impedance),
    field!("k", "wall stiffness k", "N/m", 1.0, f32 wall1d.controller.stiffness),
    field!("T", "sample period T", "ms", 1e3, f32 wall1d.controller.period),
    field!("B", "wall damping B", "N·s/m", 1.0, f32 wall1d.controller.wall_damping),
    field!("m_d", "device mass m_d", "kg", 1.0, f64 wall1d.mass),
    field!("b_d", "device damping b_d", "N·s/m", 1.0, f64 wall1d.device_damping),
    field!("T_d", "transmission delay T_d", "ms", 1e3, f32 wall1d.controller.delay),
    field!("enc", "encoder", "counts/m", 1.0, fn counts_per_metre, set_counts_per_metre),
];

fn counts_per_metre(p: &SceneParams) -> f64 {
    p.wall1d.counts_per_metre() as f64
}

/// Sets the encoder of the 1-DOF device (a two-link device in `wall1d` is refused by the scene).
fn set_counts_per_metre(p: &mut SceneParams, v: f64) {
    if let Device::OneDof(d) = &mut p.wall1d.controller.device {
        d.counts_per_metre = v as f32;
    }
}

const HAND_FORCE: Field = field!("f_h", "hand force f_h", "N", 1.0, fn hand_force, set_hand_force);

fn hand_force(p: &SceneParams) -> f64 {
    match p.wall1d.hand {
        Hand::Force(f) => f,
        Hand::Impedance { .. } => 0.0,
    }
}

fn set_hand_force(p: &mut SceneParams, v: f64) {
    p.wall1d.hand = Hand::Force(v);
}

/// Mass, damping, stiffness and set point of the impedance hand (zeros for a force hand).
fn hand_impedance(p: &SceneParams) -> [f64; 4] {
    match p.wall1d.hand {
        Hand::Impedance {
            mass,
            damping,
            stiffness,
            setpoint,
        } => [mass, damping, stiffness, setpoint],
        Hand::Force(_) => [0.0; 4],
    }
}

/// Parameter `I` of [`hand_impedance`].
fn hand<const I: usize>(p: &SceneParams) -> f64 {
    hand_impedance(p)[I]
}

/// Sets parameter `I` of [`hand_impedance`] (a force hand becomes an impedance hand).
fn set_hand<const I: usize>(p: &mut SceneParams, v: f64) {
    let mut h = hand_impedance(p);
    h[I] = v;
    let [mass, damping, stiffness, setpoint] = h;
    p.wall1d.hand = Hand::Impedance {
        mass,
        damping,
        stiffness,
        setpoint,
    };
}

const HAND_IMPEDANCE_FIELDS: &[Field] = &[
    field!("m_h", "hand mass m_h", "kg", 1.0, fn hand::<0>, set_hand::<0>),
    field!("b_h", "hand damping b_h", "N·s/m", 1.0, fn hand::<1>, set_hand::<1>),
    field!("k_h", "hand stiffness k_h", "N/m", 1.0, fn hand::<2>, set_hand::<2>),
    field!("x_h", "hand set point", "mm", 1e3, fn hand::<3>, set_hand::<3>),
];

const WALL_FOLLOW_FIELDS: &[Field] = &[
    field!("b", "wave impedance b", "N·s/m", 1.0, f64 wall_follow.wave_impedance),
    field!("k", "wall stiffness k", "N/m", 1.0, f64 wall_follow.stiffness),
    field!("T", "sample period T", "ms", 1e3, f64 wall_follow.period),
    field!("B", "wall damping B", "N·s/m", 1.0, f64 wall_follow.wall_damping),
    field!("lag", "brake torque lag", "ms", 1e3, f64 wall_follow.brake_lag),
    field!("brake", "largest brake torque", "N·m", 1.0, f64 wall_follow.brake_max_torque),
    field!("mass", "arm mass scale", "×", 1.0, f64 mass_scale),
    field!("press", "hand press force", "N", 1.0, f64 wall_follow.press_force),
    field!("k_h", "hand stiffness k_h", "N/m", 1.0, f64 wall_follow.grip_stiffness),
    field!("b_h", "hand damping b_h", "N·s/m", 1.0, f64 wall_follow.grip_damping),
    field!("v_h", "hand speed along x", "m/s", 1.0, f64 wall_follow.hand_speed),
    field!("enc", "encoder", "counts/rev", 1.0, f64 wall_follow.counts_per_rev),
];

/// The numeric fields of `p`'s scene and hand model, in the order the panel shows them and the
/// link writes them.
pub fn of(p: &SceneParams) -> Vec<&'static Field> {
    match p.kind {
        SceneKind::Wall1d => {
            let mut f: Vec<&Field> = WALL1D_FIELDS.iter().collect();
            match p.wall1d.hand {
                Hand::Force(_) => f.push(&HAND_FORCE),
                Hand::Impedance { .. } => f.extend(HAND_IMPEDANCE_FIELDS.iter()),
            }
            f
        }
        SceneKind::WallFollow => WALL_FOLLOW_FIELDS.iter().collect(),
    }
}
