//! The small trait both plants implement, so the master loop, metrics and campaigns never ask
//! which plant they drive.

use serde::{Deserialize, Serialize};

/// True state of the vehicle, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantState {
    /// Simulated time, s.
    pub time: f64,
    /// Centre-of-mass position, world frame (z up), m.
    pub position: [f64; 3],
    /// Centre-of-mass velocity, world frame, m/s.
    pub velocity: [f64; 3],
    /// Attitude as a unit quaternion `[w, x, y, z]`, body → world.
    pub quaternion: [f64; 4],
    /// ZYX Euler angles `[φ, θ, ψ]` of that rotation (eq. (1)), rad.
    pub euler: [f64; 3],
    /// Angular velocity in the body frame `[p, q, r]`, rad/s.
    pub body_rates: [f64; 3],
    /// Actual rotor speeds ω1..ω4 (after motor dynamics and faults), rad/s.
    pub rotor_speeds: [f64; 4],
    /// Thrust effectiveness each rotor really has now (1 healthy, 0 dead).
    pub rotor_effectiveness: [f64; 4],
}

/// A quadrotor plant: rotor speed commands in, true state out, time advanced only by `step`.
pub trait Plant {
    /// Sets the rotor speed commands (rad/s) held until the next call.
    fn set_rotor_commands(&mut self, omega_cmd: &[f64; 4]);
    /// Advances the plant by `dt` seconds under the held commands.
    fn step(&mut self, dt: f64);
    /// The true state now.
    fn state(&self) -> PlantState;
    /// Time at which the vehicle touched the ground, if it has (only with a ground enabled).
    fn crashed_at(&self) -> Option<f64> {
        None
    }
}
