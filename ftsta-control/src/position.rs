//! Horizontal position control for the normal (four-rotor) mode: an outer loop that turns x/y
//! references and their derivatives into the roll and pitch references of the sliding-mode
//! attitude channels, with the yaw reference still from the caller.
//!
//! Frames: world z up; ZYX Euler angles of eq. (1). The loop asks for the horizontal
//! acceleration `a = ẍ_d − k_d·(ẋ − ẋ_d) − k_p·(x − x_d) − k_i·∫(x − x_d)` (world frame) and,
//! with the altitude channel's vertical acceleration, for the thrust direction
//! `f ∝ (a_x, a_y, g + z̈_d)`. With R = Rz(ψ)·Ry(θ)·Rx(φ), body z in the world is
//! `Rz(ψ)·(cφ sθ, −sφ, cφ cθ)`, so with b = Rz(−ψ)·f: `θ_d = atan2(b_x, f_z)`,
//! `φ_d = atan2(−b_y, √(b_x² + f_z²))` — exact, not a small-angle map. The tilt is limited.
//!
//! The attitude references' first derivatives come from differentiating that map along the
//! closed-loop prediction of ȧ (the position error obeying the loop's own dynamics, reference
//! jerk zero); their second derivatives are set to zero (the attitude channels are an order of
//! magnitude faster than this loop, so the lag this leaves is small).

use serde::{Deserialize, Serialize};

use crate::params::{check_closed, check_open, ParamError, VehicleParams};
use crate::signals::{Measurements, Reference};

/// Which outer loop produces the roll and pitch references.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum OuterLoop {
    /// Roll and pitch references are the caller's (the paper).
    #[default]
    Attitude,
    /// Roll and pitch references from the horizontal position loop.
    Position,
}

/// Gains and limits of the horizontal position loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionGains {
    /// Stiffness k_p, 1/s².
    pub kp: f64,
    /// Damping k_d, 1/s.
    pub kd: f64,
    /// Integral gain k_i, 1/s³ (0 = none).
    pub ki: f64,
    /// Largest tilt of the thrust direction from vertical, rad.
    pub max_tilt: f64,
}

impl Default for PositionGains {
    /// ω_n = 2 rad/s, ζ ≈ 0.9 (k_p = ω_n², k_d = 2ζω_n): an order of magnitude below the
    /// attitude channels' λ = 30/s; a small integral for a steady push (wind); 0.5 rad tilt.
    fn default() -> Self {
        PositionGains {
            kp: 4.0,
            kd: 3.5,
            ki: 1.0,
            max_tilt: 0.5,
        }
    }
}

impl PositionGains {
    /// Refuses out-of-range gains, naming e.g. `position.kp`.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_closed("position.kp", self.kp, 0.0, 1e4)?;
        check_closed("position.kd", self.kd, 0.0, 1e4)?;
        check_closed("position.ki", self.ki, 0.0, 1e4)?;
        check_open("position.max_tilt", self.max_tilt, 0.0, 1.5)?;
        Ok(())
    }
}

/// Horizontal references x_d, y_d (world frame, m) with first and second derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HorizontalReference {
    /// x_d, y_d, m.
    pub value: [f64; 2],
    /// ẋ_d, ẏ_d, m/s.
    pub rate: [f64; 2],
    /// ẍ_d, ÿ_d, m/s².
    pub accel: [f64; 2],
}

impl HorizontalReference {
    /// Refuses non-finite values, naming the input.
    pub fn validate(&self) -> Result<(), crate::controller::InputError> {
        let named: [(&'static str, &[f64; 2]); 3] = [
            ("ref.x, ref.y", &self.value),
            ("ref.x_dot, ref.y_dot", &self.rate),
            ("ref.x_ddot, ref.y_ddot", &self.accel),
        ];
        for (field, v) in named {
            if let Some(&value) = v.iter().find(|x| !x.is_finite()) {
                return Err(crate::controller::InputError::NotFinite { field, value });
            }
        }
        Ok(())
    }
}

/// Integral state of the position loop.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PositionState {
    /// ∫(x − x_d), ∫(y − y_d), m·s.
    pub integral: [f64; 2],
}

/// Largest acceleration the integral term may supply, m/s² (anti-wind-up bound).
pub const MAX_INTEGRAL_ACCEL: f64 = 2.0;

/// Roll and pitch references (rad) of the thrust direction for horizontal acceleration `a`
/// (world, m/s²), vertical specific force `fz` = g + z̈_d (m/s²) and heading ψ, with the tilt
/// limited to `max_tilt`.
pub fn attitude_for_acceleration(a: [f64; 2], fz: f64, psi: f64, max_tilt: f64) -> [f64; 2] {
    let fz = fz.max(0.1);
    let mut a = a;
    // Limit the tilt of (a_x, a_y, f_z) from vertical.
    let horizontal = a[0].hypot(a[1]);
    let limit = fz * max_tilt.tan();
    if horizontal > limit {
        let s = limit / horizontal;
        a = [a[0] * s, a[1] * s];
    }
    let (s, c) = psi.sin_cos();
    let bx = c * a[0] + s * a[1];
    let by = -s * a[0] + c * a[1];
    let theta = bx.atan2(fz);
    let phi = (-by).atan2(bx.hypot(fz));
    [phi, theta]
}

/// The horizontal position loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionLoop {
    gains: PositionGains,
    gravity: f64,
}

/// Time step of the numerical derivative of the attitude map, s: small against the loop's time
/// constants (0.25 s), large against rounding (the map is smooth, central differences err by
/// O(δ²)).
const MAP_DERIVATIVE_STEP: f64 = 1e-4;

impl PositionLoop {
    /// A loop with validated `gains` for the vehicle `params`.
    pub fn new(gains: PositionGains, params: &VehicleParams) -> Result<Self, ParamError> {
        gains.validate()?;
        Ok(PositionLoop {
            gains,
            gravity: params.gravity,
        })
    }

    /// The gains in use.
    pub fn gains(&self) -> &PositionGains {
        &self.gains
    }

    /// The reference with roll and pitch (value, rate, second derivative) replaced by the
    /// position loop's; altitude and yaw are kept from `reference`.
    pub fn attitude_reference(
        &self,
        m: &Measurements,
        horizontal: &HorizontalReference,
        reference: &Reference,
        state: &PositionState,
    ) -> Reference {
        let k = &self.gains;
        let e = [0, 1].map(|i| m.position[i] - horizontal.value[i]);
        let ev = [0, 1].map(|i| m.velocity[i] - horizontal.rate[i]);
        let a = [0, 1]
            .map(|i| horizontal.accel[i] - k.kd * ev[i] - k.kp * e[i] - k.ki * state.integral[i]);
        // Closed-loop prediction of ȧ: ė = ev, ėv = a − ẍ_d (the vehicle follows the request).
        let a_dot =
            [0, 1].map(|i| -k.kd * (a[i] - horizontal.accel[i]) - k.kp * ev[i] - k.ki * e[i]);
        let fz = self.gravity + reference.accel[0];
        let psi = m.euler[2];
        let psi_rate = reference.rate[3];
        let at = |dt: f64| {
            attitude_for_acceleration(
                [a[0] + a_dot[0] * dt, a[1] + a_dot[1] * dt],
                fz,
                psi + psi_rate * dt,
                k.max_tilt,
            )
        };
        let now = at(0.0);
        let (ahead, behind) = (at(MAP_DERIVATIVE_STEP), at(-MAP_DERIVATIVE_STEP));
        let mut out = *reference;
        for i in 0..2 {
            out.value[1 + i] = now[i];
            out.rate[1 + i] = (ahead[i] - behind[i]) / (2.0 * MAP_DERIVATIVE_STEP);
            out.accel[1 + i] = 0.0;
        }
        out
    }

    /// Advances the integral by `dt` (held where it would exceed [`MAX_INTEGRAL_ACCEL`]).
    pub fn advance(
        &self,
        m: &Measurements,
        horizontal: &HorizontalReference,
        state: &mut PositionState,
        dt: f64,
    ) {
        if self.gains.ki <= 0.0 {
            return;
        }
        let bound = MAX_INTEGRAL_ACCEL / self.gains.ki;
        for i in 0..2 {
            let e = m.position[i] - horizontal.value[i];
            state.integral[i] = (state.integral[i] + e * dt).clamp(-bound, bound);
        }
    }
}
