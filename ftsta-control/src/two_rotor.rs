//! Two opposing rotors lost (1 and 3, or 2 and 4): the steady spin the remaining pair can hold
//! (after Mueller & D'Andrea, ICRA 2014).
//!
//! Frames: world z up; body frame as in [`crate::geometry`]. The two live rotors sit on one arm
//! axis `e` (body frame, in the rotor plane) at ±l and turn the same way, so their drag
//! reactions add instead of cancelling; their thrust difference gives a torque about one body
//! axis only, `c = e × e_z` (layout of eq. (6): live 2 and 4, on y, give roll torque; live 1
//! and 3, on x, pitch torque). The other tilt axis is reached only through the gyroscopic
//! coupling of the spin, which is what makes the pair usable at all.
//!
//! # Equilibrium
//! A steady spin has constant body rates ω̄ and a primary axis n̄ ∥ ω̄ that stays vertical.
//! Euler's equations `I ω̇ + ω × (I ω + h e_z) = τ` with τ = (τ_c along c, 0 along e,
//! τ_z about z) and h = J_R Σ spin_i ω_i:
//! - about `e` (no torque available): `ω_c·((I_c − I_z)·r − h) = 0`, so ω_c = 0 unless the
//!   bracket vanishes — the axis can lean only in the plane of e and z;
//! - about z: `κ·(f_+ + f_−)·s − γ r = 0` (κ = K_m/K_f, s = −spin of the live rotors, the sign of
//!   their summed reaction): **r = s·κ·F/γ**. The reactions of a same-spin pair never cancel,
//!   so with γ = 0 there is no equilibrium at all: the spin grows at κ·F/I_z (≈ 26 rad/s² for
//!   Table 1) and only the aerodynamic yaw damping bounds it;
//! - vertical: F·n̄_z = m g.
//!
//! The simplest member of the family, and the one used here, is the axis along body z (tilt 0):
//! equal thrusts f = m g/2 on the live pair, no torque about c, r = s·κ·m g/γ.

use serde::{Deserialize, Serialize};

use crate::geometry::RotorGeometry;
use crate::params::{check_closed, ParamError, VehicleParams};

/// The steady spin with two opposing rotors off (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TwoRotorEquilibrium {
    /// Indices of the two lost rotors (j, j + 2).
    pub lost: [usize; 2],
    /// Yaw damping γ, N·m·s.
    pub yaw_damping: f64,
    /// Spin rate r about body z, rad/s (signed).
    pub spin_rate: f64,
    /// Rotor speeds, rad/s (0 for the lost pair).
    pub rotor_speeds: [f64; 4],
    /// Net rotor momentum h = J_R Σ spin_i ω_i about body z, N·m·s.
    pub rotor_momentum: f64,
    /// Spin acceleration with γ = 0 (no equilibrium), κ·m g/I_z, rad/s².
    pub undamped_spin_acceleration: f64,
}

/// No steady spin: the request or the vehicle cannot have one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TwoRotorError {
    /// A bad argument, naming it.
    #[error("{0}")]
    Param(#[from] ParamError),
    /// γ = 0: the live pair's reactions add, nothing balances them.
    #[error(
        "no steady spin with rotors {a} and {b} lost and no yaw damping: the live pair turns the \
         same way, its drag reactions add, and the spin grows at {accel} rad/s^2"
    )]
    NoDamping {
        /// Rotor number 1..4.
        a: usize,
        /// Rotor number 1..4.
        b: usize,
        /// κ·m g/I_z, rad/s².
        accel: f64,
    },
    /// The spin is faster than the largest considered.
    #[error("the steady spin with rotors {a} and {b} lost is {rate} rad/s, beyond {max} rad/s")]
    TooFast {
        /// Rotor number 1..4.
        a: usize,
        /// Rotor number 1..4.
        b: usize,
        /// The spin it would need, rad/s.
        rate: f64,
        /// The bound, rad/s.
        max: f64,
    },
}

/// Spin rates beyond this are not a vehicle any more (see [`crate::relaxed_hover::MAX_SPIN_RATE`]).
pub const MAX_TWO_ROTOR_SPIN: f64 = crate::relaxed_hover::MAX_SPIN_RATE;

/// The steady spin with rotors `j` and `j + 2` (index, `j` in 0..3) off, axis along body z, under
/// yaw damping `yaw_damping` (N·m·s, > 0 for a spin to exist).
pub fn two_rotor_equilibrium(
    params: &VehicleParams,
    j: usize,
    yaw_damping: f64,
) -> Result<TwoRotorEquilibrium, TwoRotorError> {
    params.validate()?;
    if j > 3 {
        return Err(ParamError::OutOfRange {
            field: "lost_rotor".into(),
            value: j as f64,
            allowed: "{0, 1, 2, 3} (rotor index)".into(),
        }
        .into());
    }
    check_closed("yaw_damping", yaw_damping, 0.0, f64::INFINITY)?;
    let lost = [j % 2, j % 2 + 2];
    let live = [(j + 1) % 2, (j + 1) % 2 + 2];
    let geometry = RotorGeometry::from_params(params);
    let kappa = params.drag_coefficient / params.thrust_coefficient;
    let weight = params.mass * params.gravity;
    let accel = kappa * weight / params.inertia_z;
    // Reaction of a live rotor is −spin·κ·f: the pair pushes the body the way −spin points.
    let s = -geometry.rotors[live[0]].spin.sign();
    if yaw_damping == 0.0 {
        return Err(TwoRotorError::NoDamping {
            a: lost[0] + 1,
            b: lost[1] + 1,
            accel,
        });
    }
    let rate = s * kappa * weight / yaw_damping;
    if rate.abs() > MAX_TWO_ROTOR_SPIN {
        return Err(TwoRotorError::TooFast {
            a: lost[0] + 1,
            b: lost[1] + 1,
            rate,
            max: MAX_TWO_ROTOR_SPIN,
        });
    }
    let w = (0.5 * weight / params.thrust_coefficient).sqrt();
    let mut rotor_speeds = [0.0; 4];
    for &i in &live {
        rotor_speeds[i] = w;
    }
    Ok(TwoRotorEquilibrium {
        lost,
        yaw_damping,
        spin_rate: rate,
        rotor_speeds,
        rotor_momentum: params.rotor_inertia * geometry.net_rotor_speed(&rotor_speeds),
        undamped_spin_acceleration: accel,
    })
}
