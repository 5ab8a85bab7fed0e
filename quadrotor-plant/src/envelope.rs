//! The physical limit of single-rotor loss: analytic at hover, numerical along a reference
//! trajectory of altitude and Euler angles.
//!
//! With rotor r at thrust effectiveness k, full four-axis tracking needs the wrench
//! U = (thrust, τx, τy, τz) the reference trajectory demands, so the effective rotor thrusts
//! are fixed: f = B⁻¹·U with B the matrix of eq. (6) (f_i = k_i·ω_i², (rad/s)²). Rotor r can
//! give f_r only if f_r ≤ k·Ω_max², so the smallest workable k is max_t f_r(t)/Ω_max² (and the
//! healthy rotors must stay within [0, Ω_max²]). At hover f_r = m·g/(4·K_f), so k ≥ 1/(T/W).
//! The wrench along the trajectory assumes perfect tracking: thrust m·(g + z̈_d)/(cos φ cos θ),
//! torques from Euler's equations with the body rates and accelerations of the reference Euler
//! angles (ZYX) and the rotor gyroscopic term (rotor speeds √f_i, the `speed` reading of a fault;
//! the `thrust` reading spins rotor r faster, which changes τ by under 0.1 % here).
//!
//! This is written from the equations, not from the controller's code, so the campaign's
//! envelope is compared with an independent number.

use nalgebra::Vector4;
use serde::{Deserialize, Serialize};

use quadrotor_model::geometry::paper_effectiveness_matrix;
use quadrotor_model::VehicleParams;

/// Physical limits of single-rotor loss for one vehicle and scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Thrust-to-weight ratio with four healthy rotors at Ω_max.
    pub thrust_to_weight: f64,
    /// Smallest effectiveness of one rotor that can still hover with all four axes held.
    pub hover_min_effectiveness: f64,
    /// The largest loss, % (= 100·(1 − hover_min_effectiveness)).
    pub hover_max_loss_pct: f64,
    /// Per rotor 1..4: smallest effectiveness that can follow the whole reference trajectory.
    pub trajectory_min_effectiveness: [f64; 4],
    /// Per rotor: the largest loss, %.
    pub trajectory_max_loss_pct: [f64; 4],
    /// Per rotor: when along the trajectory that need is largest, s.
    pub trajectory_worst_time: [f64; 4],
    /// Whether the healthy rotors' needs stay within [0, Ω_max²] all along (else no loss at
    /// all can be tracked and the limits above are not reachable).
    pub healthy_rotors_feasible: bool,
}

/// Spin of rotors 1..4 about body z (+1 counter-clockwise from above), eq. (6)'s yaw row.
const SPIN: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

/// One sample of a reference trajectory: `[value, rate, acceleration]` of altitude z (m, world
/// frame, up) and of the ZYX Euler angles φ, θ, ψ (rad), in that order.
pub type TrajectorySample = [[f64; 3]; 4];

/// Effective thrusts f = B⁻¹·U (rad/s)² needed to follow the reference sample `r` exactly.
pub fn required_effective_thrusts(p: &VehicleParams, r: &TrajectorySample) -> [f64; 4] {
    let zdd = r[0][2];
    let (phi, th) = (r[1][0], r[2][0]);
    let (phid, thd, psid) = (r[1][1], r[2][1], r[3][1]);
    let (phidd, thdd, psidd) = (r[1][2], r[2][2], r[3][2]);
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = th.sin_cos();
    // Body rates of the ZYX Euler-angle trajectory and their derivatives.
    let wx = phid - st * psid;
    let wy = cf * thd + sf * ct * psid;
    let wz = -sf * thd + cf * ct * psid;
    let dwx = phidd - ct * thd * psid - st * psidd;
    let dwy = -sf * phid * thd + cf * thdd + cf * ct * phid * psid - sf * st * thd * psid
        + sf * ct * psidd;
    let dwz = -cf * phid * thd - sf * thdd - sf * ct * phid * psid - cf * st * thd * psid
        + cf * ct * psidd;
    let (ix, iy, iz) = (p.inertia_x, p.inertia_y, p.inertia_z);
    let thrust = p.mass * (p.gravity + zdd) / (cf * ct);
    let inv = paper_effectiveness_matrix(p)
        .try_inverse()
        .expect("eq. (6) is invertible for l, K_f, K_m > 0");
    let mut f = [p.hover_speed_squared(); 4];
    // The gyroscopic torque depends on the rotor speeds it helps decide: a few fixed-point
    // passes converge (the term is ~1e-3 of the torques).
    for _ in 0..4 {
        let h = p.rotor_inertia * (0..4).map(|i| SPIN[i] * f[i].max(0.0).sqrt()).sum::<f64>();
        let u = Vector4::new(
            thrust,
            ix * dwx + (iz - iy) * wy * wz + wy * h,
            iy * dwy + (ix - iz) * wz * wx - wx * h,
            iz * dwz + (iy - ix) * wx * wy,
        );
        f = (inv * u).into();
    }
    f
}

/// The limits for the vehicle `p` along the reference `trajectory` (time s, sample).
pub fn limits(
    p: &VehicleParams,
    trajectory: impl IntoIterator<Item = (f64, TrajectorySample)>,
) -> Limits {
    let w2max = p.omega_max * p.omega_max;
    let tw = p.thrust_to_weight();
    let mut worst = [f64::NEG_INFINITY; 4];
    let mut when = [0.0; 4];
    let mut feasible = true;
    for (t, sample) in trajectory {
        let f = required_effective_thrusts(p, &sample);
        for r in 0..4 {
            if f[r] > worst[r] {
                worst[r] = f[r];
                when[r] = t;
            }
            if !(0.0..=w2max).contains(&f[r]) {
                feasible = false;
            }
        }
    }
    let kmin = worst.map(|f| f / w2max);
    Limits {
        thrust_to_weight: tw,
        hover_min_effectiveness: 1.0 / tw,
        hover_max_loss_pct: 100.0 * (1.0 - 1.0 / tw),
        trajectory_min_effectiveness: kmin,
        trajectory_max_loss_pct: kmin.map(|k| 100.0 * (1.0 - k)),
        trajectory_worst_time: when,
        healthy_rotors_feasible: feasible,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 450-class frame, read from the shipped `vehicles/f450.toml`: every parameter differs
    /// from Table 1's.
    fn f450() -> VehicleParams {
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/f450.toml");
        quadrotor_model::VehicleFile::load(&file)
            .unwrap_or_else(|e| panic!("{e}"))
            .vehicle()
    }

    /// B⁻¹·U of eq. (6) solved by hand: the four rows' sums and differences give
    /// f1 = U1/(4K_f) + U3/(2lK_f) − U4/(4K_m), f2 = U1/(4K_f) − U2/(2lK_f) + U4/(4K_m),
    /// f3 = U1/(4K_f) − U3/(2lK_f) − U4/(4K_m), f4 = U1/(4K_f) + U2/(2lK_f) + U4/(4K_m).
    fn by_hand(p: &VehicleParams, u: [f64; 4]) -> [f64; 4] {
        let (kf, km, l) = (p.thrust_coefficient, p.drag_coefficient, p.arm_length);
        let t = u[0] / (4.0 * kf);
        let (x, y, z) = (
            u[1] / (2.0 * l * kf),
            u[2] / (2.0 * l * kf),
            u[3] / (4.0 * km),
        );
        [t + y - z, t - x + z, t - y - z, t + x + z]
    }

    #[test]
    fn limits_of_a_second_vehicle_match_a_hand_computation() {
        // Samples at rest in attitude (no body rates, so no gyroscopic or Coriolis term) with
        // angular and vertical accelerations: the wrench is m(g + z̈)/(cos φ cos θ) and
        // I·(φ̈, θ̈, ψ̈) at φ = θ = 0, so every vehicle figure (m, l, I, K_f, K_m, Ω_max) enters.
        let p = f450();
        let samples: Vec<(f64, TrajectorySample)> = vec![
            (
                0.0,
                [
                    [2.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0],
                ],
            ),
            (
                1.0,
                [
                    [2.0, 0.0, 1.5],
                    [0.0, 0.0, 4.0],
                    [0.0, 0.0, -3.0],
                    [0.0, 0.0, 2.0],
                ],
            ),
            (
                2.0,
                [
                    [2.0, 0.0, -0.5],
                    [0.0, 0.0, -3.0],
                    [0.0, 0.0, 2.5],
                    [0.0, 0.0, -4.0],
                ],
            ),
        ];
        let w2max = p.omega_max * p.omega_max;
        let mut worst = [f64::NEG_INFINITY; 4];
        let mut when = [0.0; 4];
        for (t, s) in &samples {
            let u = [
                p.mass * (p.gravity + s[0][2]),
                p.inertia_x * s[1][2],
                p.inertia_y * s[2][2],
                p.inertia_z * s[3][2],
            ];
            let f = by_hand(&p, u);
            let ours = required_effective_thrusts(&p, s);
            for r in 0..4 {
                // Same equations through an LU inverse: 1e-9 relative is far above its
                // rounding (condition number of B ~1e2) and far below any modelling slip.
                assert!(
                    (ours[r] - f[r]).abs() <= 1e-9 * f[r].abs(),
                    "t {t} rotor {r}"
                );
                if f[r] > worst[r] {
                    worst[r] = f[r];
                    when[r] = *t;
                }
            }
        }
        let l = limits(&p, samples.clone());
        // Hover: a rotor carries m·g/4 at K_f·Ω_max²·k (T/W 4.01 for this frame).
        let tw = 4.0 * p.thrust_coefficient * w2max / (p.mass * p.gravity);
        assert!((l.thrust_to_weight - tw).abs() <= 1e-12 * tw);
        assert!((l.hover_max_loss_pct - 100.0 * (1.0 - 1.0 / tw)).abs() <= 1e-9);
        for r in 0..4 {
            let k = worst[r] / w2max;
            assert!(
                (l.trajectory_min_effectiveness[r] - k).abs() <= 1e-9 * k,
                "rotor {r}"
            );
            assert_eq!(l.trajectory_worst_time[r], when[r], "rotor {r}");
        }
        // Rotors 1 and 3 need most at t = 2 s, rotors 2 and 4 at t = 1 s (hand figures above:
        // 5.2e5 / 4.8e5 / 5.0e5 / 5.1e5 (rad/s)²), so a mix-up of rows would show.
        assert_eq!(l.trajectory_worst_time, [2.0, 1.0, 2.0, 1.0]);
        assert!(l.healthy_rotors_feasible);
    }
}
