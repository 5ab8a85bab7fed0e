//! Attitude conversions between the ZYX Euler angles of eq. (1) and unit quaternions: the one
//! pair the plant (its outputs) and the controller (its quaternion attitude input) both use.
//!
//! Convention: R = Rz(ψ)·Ry(θ)·Rx(φ) maps body to world; quaternions are `[w, x, y, z]` with
//! w the scalar part.

/// Unit quaternion `[w, x, y, z]` of R = Rz(ψ)·Ry(θ)·Rx(φ), eq. (1), body → world.
pub fn quaternion_from_euler(euler: [f64; 3]) -> [f64; 4] {
    let [phi, theta, psi] = euler;
    let (sr, cr) = (0.5 * phi).sin_cos();
    let (sp, cp) = (0.5 * theta).sin_cos();
    let (sy, cy) = (0.5 * psi).sin_cos();
    // q = qz(ψ) ⊗ qy(θ) ⊗ qx(φ), multiplied out.
    [
        cy * cp * cr + sy * sp * sr,
        cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr,
        sy * cp * cr - cy * sp * sr,
    ]
}

/// ZYX Euler angles `[φ, θ, ψ]` (rad) of the rotation of unit quaternion `[w, x, y, z]`, read off
/// the elements of eq. (1): φ = atan2(R32, R33), θ = −asin(R31), ψ = atan2(R21, R11).
/// φ, ψ ∈ (−π, π], θ ∈ [−π/2, π/2].
pub fn euler_from_quaternion(q: [f64; 4]) -> [f64; 3] {
    let [w, x, y, z] = q;
    let r11 = 1.0 - 2.0 * (y * y + z * z);
    let r21 = 2.0 * (x * y + w * z);
    let r31 = 2.0 * (x * z - w * y);
    let r32 = 2.0 * (y * z + w * x);
    let r33 = 1.0 - 2.0 * (x * x + y * y);
    [r32.atan2(r33), -r31.clamp(-1.0, 1.0).asin(), r21.atan2(r11)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    /// The formula the controller's quaternion input used before the two were merged, kept here
    /// to show that the two agree (θ = asin(2(wy − zx)) is −asin(R31) with the operands of the
    /// subtraction swapped).
    fn earlier_controller_formula(q: [f64; 4]) -> [f64; 3] {
        let [w, x, y, z] = q;
        let phi = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
        let theta = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
        let psi = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
        [phi, theta, psi]
    }

    fn grid() -> impl Iterator<Item = [f64; 3]> {
        let a = [-3.0, -1.2, -0.4, 0.0, 0.3, 1.0, 2.9];
        let t = [-1.5, -0.7, -0.1, 0.0, 0.2, 0.8, 1.5];
        a.into_iter().flat_map(move |phi| {
            t.into_iter()
                .flat_map(move |th| a.map(|psi| [phi, th, psi]))
        })
    }

    #[test]
    fn agrees_with_nalgebra_and_the_earlier_formula_and_round_trips() {
        for e in grid() {
            let q = quaternion_from_euler(e);
            // Independent implementation: nalgebra builds Rz·Ry·Rx from (roll, pitch, yaw).
            let n = UnitQuaternion::from_euler_angles(e[0], e[1], e[2]);
            let nq = n.quaternion();
            for (a, b) in q.iter().zip([nq.w, nq.i, nq.j, nq.k]) {
                // Same products in another order: a few ulps of a unit-norm number.
                assert!((a - b).abs() < 1e-15, "{e:?}: {q:?} vs nalgebra");
            }
            let back = euler_from_quaternion(q);
            let (r, p, y) = n.euler_angles();
            let earlier = earlier_controller_formula(q);
            for i in 0..3 {
                // Away from θ = ±90° the angles are well conditioned: 1e-12 rad is rounding.
                // At |θ| = 1.5 rad the asin of a number near 1 loses ~8 digits of θ's
                // neighbours only through cos θ ≈ 0.07, still far inside 1e-9 rad.
                let tol = if e[1].abs() > 1.4 { 1e-9 } else { 1e-12 };
                assert!((back[i] - e[i]).abs() < tol, "{e:?} -> {back:?}");
                assert!(
                    (back[i] - [r, p, y][i]).abs() < tol,
                    "{e:?} nalgebra {r} {p} {y}"
                );
                // The two formulas are the same expression: equal up to the sign of a zero.
                assert!(back[i] == earlier[i], "{e:?}: {back:?} vs {earlier:?}");
            }
        }
    }
}
