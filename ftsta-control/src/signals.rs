//! The controller's input signals as plain data: what the flight computer measures and the
//! references with their derivatives. Apart from the controller so the filters and the laws
//! that read them do not import the controller.

use serde::{Deserialize, Serialize};

/// What a flight computer measures, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Measurements {
    /// Position x, y, z, world frame (z up), m.
    pub position: [f64; 3],
    /// Velocity, world frame, m/s.
    pub velocity: [f64; 3],
    /// ZYX Euler angles φ (roll), θ (pitch), ψ (yaw), rad, the rotation of eq. (1).
    pub euler: [f64; 3],
    /// Angular velocity p, q, r in the body frame (what a gyro measures), rad/s.
    pub body_rates: [f64; 3],
    /// Measured rotor speeds ω1..ω4, rad/s.
    pub rotor_speeds: [f64; 4],
    /// Attitude as a unit quaternion `[w, x, y, z]` (body → world), when the flight computer
    /// gives one: the loss mode then takes its rotation from it rather than from `euler` (which
    /// must still hold the ZYX angles of the same rotation, for the four-rotor law). Normalised
    /// where used; `None`: the rotation of `euler`.
    #[serde(default)]
    pub quaternion: Option<[f64; 4]>,
}

/// References and their first two time derivatives, channel order z, φ, θ, ψ (m or rad, …/s, …/s²).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Reference {
    /// z_d (m), φ_d, θ_d, ψ_d (rad).
    pub value: [f64; 4],
    /// First derivatives.
    pub rate: [f64; 4],
    /// Second derivatives.
    pub accel: [f64; 4],
}
