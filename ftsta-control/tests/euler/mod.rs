//! Euler's equations of the quadrotor written out by hand from eq. (6)'s rotor layout: the model
//! the equilibrium tests check the library against, independent of its mixer.

use ftsta_control::VehicleParams;

/// Body angular acceleration of the Table 1 vehicle with rotor speeds `w` (rad/s) at body rates
/// `omega` under yaw damping `gamma`, rotors of eq. (6) typed in: 1 at −x CCW, 2 at −y CW,
/// 3 at +x CCW, 4 at +y CW.
pub fn angular_acceleration(
    p: &VehicleParams,
    w: [f64; 4],
    omega: [f64; 3],
    gamma: f64,
) -> [f64; 3] {
    let l = p.arm_length;
    let t = w.map(|x| p.thrust_coefficient * x * x);
    let spin = [1.0, -1.0, 1.0, -1.0];
    // r × (0, 0, T) for r = (x, y, 0) is (y T, −x T, 0).
    let tau_x = -l * t[1] + l * t[3];
    let tau_y = l * t[0] - l * t[2];
    let tau_z: f64 = (0..4)
        .map(|i| -spin[i] * p.drag_coefficient * w[i] * w[i])
        .sum();
    let h: f64 = (0..4).map(|i| spin[i] * p.rotor_inertia * w[i]).sum();
    let [wx, wy, wz] = omega;
    let (ix, iy, iz) = (p.inertia_x, p.inertia_y, p.inertia_z);
    [
        (tau_x - (iz - iy) * wy * wz - h * wy) / ix,
        (tau_y - (ix - iz) * wz * wx + h * wx) / iy,
        (tau_z - (iy - ix) * wx * wy - gamma * wz) / iz,
    ]
}
