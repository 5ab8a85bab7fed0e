//! Rotor layout: the one definition from which the mixer of eq. (6)/(33) (for the controller)
//! and the force application points (for the plant) are both derived.
//!
//! Body frame: x forward, y left, z up along the rotor axes. Every rotor pushes along +z body.

use nalgebra::{Matrix4, Vector3};
use serde::{Deserialize, Serialize};

use crate::params::VehicleParams;

/// Direction a rotor turns, seen from above (from +z body looking down).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Spin {
    /// Counter-clockwise seen from above: the rotor's angular velocity is +z body, so the drag
    /// reaction on the airframe is −z (negative yaw torque).
    CounterClockwise,
    /// Clockwise seen from above: angular velocity −z body, reaction torque +z (positive yaw).
    Clockwise,
}

impl Spin {
    /// +1 for counter-clockwise (angular velocity along +z body), −1 for clockwise.
    pub fn sign(self) -> f64 {
        match self {
            Spin::CounterClockwise => 1.0,
            Spin::Clockwise => -1.0,
        }
    }
}

/// One rotor: where its thrust acts and which way it turns.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rotor {
    /// Mount point (hub) relative to the centre of mass, body frame, m.
    pub position: [f64; 3],
    /// Spin direction.
    pub spin: Spin,
}

/// The four rotors, numbered 1..4 as in eq. (6) (index 0..3 here).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RotorGeometry {
    /// Rotors 1..4.
    pub rotors: [Rotor; 4],
}

impl RotorGeometry {
    /// The "+" layout of eq. (6): rotor 1 at −x, 2 at −y, 3 at +x, 4 at +y, each at distance
    /// `arm_length`; rotors 1 and 3 counter-clockwise, 2 and 4 clockwise (so 2 and 4 yaw
    /// positive, the last row of eq. (6)).
    pub fn plus(arm_length: f64) -> Self {
        let l = arm_length;
        let r = |x: f64, y: f64, spin| Rotor {
            position: [x, y, 0.0],
            spin,
        };
        RotorGeometry {
            rotors: [
                r(-l, 0.0, Spin::CounterClockwise),
                r(0.0, -l, Spin::Clockwise),
                r(l, 0.0, Spin::CounterClockwise),
                r(0.0, l, Spin::Clockwise),
            ],
        }
    }

    /// The layout of eq. (6) for the given vehicle.
    pub fn from_params(params: &VehicleParams) -> Self {
        Self::plus(params.arm_length)
    }

    /// Effectiveness matrix B with `[U1, U2, U3, U4]ᵀ = B·[ω1², …, ω4²]ᵀ` for healthy rotors:
    /// U1 thrust along body z (N), U2..U4 body torques about x, y, z (N·m).
    ///
    /// Each column is derived from physics, not typed in: thrust K_f along +z at `position`
    /// gives the moment `position × (0, 0, K_f)` = `(K_f·y, −K_f·x, 0)`, and the drag reaction
    /// about z is `−spin·K_m`.
    pub fn effectiveness_matrix(&self, params: &VehicleParams) -> Matrix4<f64> {
        let kf = params.thrust_coefficient;
        let km = params.drag_coefficient;
        let mut b = Matrix4::zeros();
        for (i, rotor) in self.rotors.iter().enumerate() {
            let r = Vector3::from(rotor.position);
            let moment = r.cross(&Vector3::new(0.0, 0.0, kf));
            b[(0, i)] = kf;
            b[(1, i)] = moment.x;
            b[(2, i)] = moment.y;
            b[(3, i)] = moment.z - rotor.spin.sign() * km;
        }
        b
    }

    /// Net rotor angular momentum about body z per unit rotor inertia, `Σ spin_i·ω_i`, rad/s.
    /// The paper's Ω_R of eqs. (7)–(8) is minus this (it counts rotors 2 and 4 positive).
    pub fn net_rotor_speed(&self, omega: &[f64; 4]) -> f64 {
        self.rotors
            .iter()
            .zip(omega)
            .map(|(r, w)| r.spin.sign() * w)
            .sum()
    }
}

/// The matrix B of eq. (6) for the plus layout, typed in from the paper rather than derived
/// from rotor positions (so it checks [`RotorGeometry::effectiveness_matrix`]):
/// `[U1, U2, U3, U4]ᵀ = B·[ω1², …, ω4²]ᵀ`.
pub fn paper_effectiveness_matrix(p: &VehicleParams) -> Matrix4<f64> {
    let (kf, km, l) = (p.thrust_coefficient, p.drag_coefficient, p.arm_length);
    Matrix4::new(
        kf,
        kf,
        kf,
        kf, //
        0.0,
        -l * kf,
        0.0,
        l * kf, //
        l * kf,
        0.0,
        -l * kf,
        0.0, //
        -km,
        km,
        -km,
        km,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_layout_reproduces_eq6_exactly() {
        let p = VehicleParams::default();
        let b = RotorGeometry::from_params(&p).effectiveness_matrix(&p);
        let eq6 = paper_effectiveness_matrix(&p);
        // Exact: the derivation multiplies the same two numbers (0·x terms vanish exactly).
        assert_eq!(b, eq6);
    }

    #[test]
    fn net_rotor_speed_counts_ccw_positive() {
        let g = RotorGeometry::plus(0.2);
        assert_eq!(
            g.net_rotor_speed(&[1.0, 2.0, 3.0, 4.0]),
            1.0 - 2.0 + 3.0 - 4.0
        );
    }
}
