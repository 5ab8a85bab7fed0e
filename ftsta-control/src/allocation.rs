//! Control allocation: rotor speeds squared from U1..U4 through the inverse of `B·diag(k)`
//! (eqs. (31)–(33)), with the rotor limits `[0, Ω_max²]` enforced by prioritised
//! desaturation: thrust is kept first, then roll and pitch; yaw is given up first.
//!
//! Desaturation in stages, each taken only when the previous one is infeasible:
//! 1. the exact solution `a = (B·diag(k))⁻¹·U`;
//! 2. yaw torque moved to the nearest value inside the feasible yaw interval (thrust, roll and
//!    pitch exact) — with four live rotors `a` is affine in the yaw torque, so the interval is
//!    the intersection of one interval per rotor;
//! 3. roll and pitch torques scaled by the largest factor `c ∈ [0, 1]` for which some yaw torque
//!    is feasible (bisection: the feasible set is convex), thrust exact;
//! 4. thrust scaled down by the largest feasible factor with no roll/pitch torque.
//!
//! A rotor with effectiveness below [`DEAD_ROTOR_THRESHOLD`] is taken out of the matrix: the
//! other three meet thrust, roll and pitch and yaw is given up. Nothing here divides by k, so
//! k → 0 yields no NaN.

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};
use serde::{Deserialize, Serialize};

use crate::geometry::RotorGeometry;
use crate::params::VehicleParams;

/// Effectiveness below which a rotor is treated as dead and removed from the allocation.
pub const DEAD_ROTOR_THRESHOLD: f64 = 0.02;

/// Which rotor effectiveness the allocator uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AllocationMode {
    /// Fault-unaware: k = 1 for every rotor.
    Nominal,
    /// k estimated from commanded vs measured rotor speed, eqs. (30)–(31) (the paper).
    Estimated,
    /// k supplied by the caller.
    External,
}

/// The result of one allocation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Allocation {
    /// Commanded ω_i², within [0, Ω_max²], (rad/s)².
    pub omega_squared: [f64; 4],
    /// Commanded ω_i, within [0, Ω_max], rad/s.
    pub omega: [f64; 4],
    /// U1..U4 that `omega_squared` produces with the effectiveness used.
    pub achieved: [f64; 4],
    /// A rotor limit was active or an axis was given up.
    pub saturated: bool,
    /// The yaw torque request was not met.
    pub yaw_given_up: bool,
    /// Factor applied to the roll and pitch torque requests (1 = met).
    pub roll_pitch_scale: f64,
    /// Factor applied to the thrust request (1 = met).
    pub thrust_scale: f64,
    /// Axes (thrust, roll, pitch, yaw) over which the live rotors have no authority at all
    /// (yaw with three live rotors; roll, pitch and yaw with fewer): their achieved value is a
    /// by-product, not an attempt.
    pub uncontrolled: [bool; 4],
}

/// Allocator for one vehicle: holds B of eq. (6) and the rotor limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocator {
    b: Matrix4<f64>,
    /// B⁻¹, once: (B·diag(k))⁻¹ = diag(1/k)·B⁻¹, so no per-step inversion is needed.
    b_inv: Option<Matrix4<f64>>,
    /// The signed zeros the off-diagonal terms of the product `B·diag(k)` add to each entry
    /// (see [`scale_columns`]).
    b_zeros: Matrix4<f64>,
    /// The same for `diag(1/k)·B⁻¹` (see [`scale_rows`]).
    b_inv_zeros: Matrix4<f64>,
    max_speed_squared: f64,
    max_speed: f64,
}

/// Bisection steps: halves [0, 1] down to 2⁻⁴⁸ ≈ 4e-15, at the rounding level of the factors.
const BISECTION_STEPS: usize = 48;

impl Allocator {
    /// Allocator for `params` with the mixer derived from `geometry`.
    pub fn new(params: &VehicleParams, geometry: &RotorGeometry) -> Self {
        let b = geometry.effectiveness_matrix(params);
        let b_inv = b.try_inverse();
        Allocator {
            b,
            b_inv,
            b_zeros: column_scaling_zeros(&b),
            b_inv_zeros: b_inv.map_or(Matrix4::zeros(), |m| row_scaling_zeros(&m)),
            max_speed_squared: params.omega_max * params.omega_max,
            max_speed: params.omega_max,
        }
    }

    /// The nominal effectiveness matrix B.
    pub fn matrix(&self) -> &Matrix4<f64> {
        &self.b
    }

    /// Rotor speeds for the virtual controls `u` = [U1 (N), U2, U3, U4 (N·m)] with rotor
    /// effectiveness `k` (each clipped to [0, 1]).
    pub fn allocate(&self, u: &[f64; 4], k: &[f64; 4]) -> Allocation {
        let k = k.map(|x| {
            if x.is_finite() {
                x.clamp(0.0, 1.0)
            } else {
                0.0
            }
        });
        let m = scale_columns(&self.b, &self.b_zeros, &k);
        if u.iter().any(|x| !x.is_finite()) {
            return self.finish(&m, u, [0.0; 4], true, true, 0.0, 0.0, [true; 4]);
        }
        let thrust = u[0].max(0.0);
        // A fixed buffer, not a Vec: this runs every step and must not allocate.
        let mut live_buf = [0usize; 4];
        let mut n_live = 0;
        for i in (0..4).filter(|&i| k[i] >= DEAD_ROTOR_THRESHOLD) {
            live_buf[n_live] = i;
            n_live += 1;
        }
        let live = &live_buf[..n_live];
        match live.len() {
            4 => self.allocate_four(&m, u, thrust, &k),
            3 => self.allocate_three(&m, u, thrust, live, &k),
            _ => self.allocate_thrust_only(&m, u, thrust, live),
        }
    }

    fn allocate_four(
        &self,
        m: &Matrix4<f64>,
        u: &[f64; 4],
        thrust: f64,
        k: &[f64; 4],
    ) -> Allocation {
        // Every k here is at least DEAD_ROTOR_THRESHOLD, so 1/k is bounded.
        let inv = match self.b_inv {
            Some(b_inv) => scale_rows(&b_inv, &self.b_inv_zeros, &k.map(|x| 1.0 / x)),
            None => match m.try_inverse() {
                Some(inv) => inv,
                None => return self.allocate_thrust_only(m, u, thrust, &[0, 1, 2, 3]),
            },
        };
        let t_part: Vector4<f64> = inv.column(0) * thrust;
        let rp_part: Vector4<f64> = inv.column(1) * u[1] + inv.column(2) * u[2];
        let yaw_dir: Vector4<f64> = inv.column(3).into();
        let amax = self.max_speed_squared;
        let base = |t: f64, c: f64| t_part * t + rp_part * c;
        // Feasible yaw torques for fixed thrust and roll/pitch factors, as an interval.
        let yaw_interval = |t: f64, c: f64| -> Option<(f64, f64)> {
            let a0 = base(t, c);
            let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
            for i in 0..4 {
                let (b, y) = (a0[i], yaw_dir[i]);
                if y.abs() < 1e-300 {
                    if b < -1e-9 * amax || b > amax * (1.0 + 1e-12) {
                        return None;
                    }
                    continue;
                }
                let (l, h) = ((0.0 - b) / y, (amax - b) / y);
                let (l, h) = if y > 0.0 { (l, h) } else { (h, l) };
                lo = lo.max(l);
                hi = hi.min(h);
            }
            (lo <= hi).then_some((lo, hi))
        };
        // Stage 1 and 2: thrust, roll and pitch exact; yaw as close to the request as feasible.
        if let Some((lo, hi)) = yaw_interval(1.0, 1.0) {
            let yaw = u[3].clamp(lo, hi);
            let a = base(1.0, 1.0) + yaw_dir * yaw;
            let given_up = yaw != u[3];
            let none = [false; 4];
            return self.finish(m, u, a.into(), given_up, given_up, 1.0, 1.0, none);
        }
        // Stage 3: the largest roll/pitch factor with some feasible yaw.
        if yaw_interval(1.0, 0.0).is_some() {
            let c = largest_feasible(|c| yaw_interval(1.0, c).is_some());
            let (lo, hi) = yaw_interval(1.0, c).unwrap_or((0.0, 0.0));
            let a = base(1.0, c) + yaw_dir * u[3].clamp(lo, hi);
            return self.finish(m, u, a.into(), true, true, c, 1.0, [false; 4]);
        }
        // Stage 4: thrust itself out of reach.
        let t = largest_feasible(|t| yaw_interval(t, 0.0).is_some());
        let (lo, hi) = yaw_interval(t, 0.0).unwrap_or((0.0, 0.0));
        let a = base(t, 0.0) + yaw_dir * u[3].clamp(lo, hi);
        self.finish(m, u, a.into(), true, true, 0.0, t, [false; 4])
    }

    fn allocate_three(
        &self,
        m: &Matrix4<f64>,
        u: &[f64; 4],
        thrust: f64,
        live: &[usize],
        k: &[f64; 4],
    ) -> Allocation {
        let dead = (0..4).find(|i| !live.contains(i)).unwrap_or(3);
        // Keep commanding the dead rotor at its nominal share of thrust so the estimator keeps
        // seeing it (it holds its estimate below the minimum command); its small known
        // contribution is subtracted from what the live rotors must make.
        let kf = self.b[(0, dead)];
        let a_dead = (thrust / (4.0 * kf)).clamp(0.0, self.max_speed_squared);
        let dead_contrib = m.column(dead) * a_dead;
        let target = Vector3::new(
            thrust - dead_contrib[0],
            u[1] - dead_contrib[1],
            u[2] - dead_contrib[2],
        );
        let mut a3 = Matrix3::zeros();
        for (j, &i) in live.iter().enumerate() {
            for r in 0..3 {
                a3[(r, j)] = m[(r, i)];
            }
        }
        let Some(inv) = a3.try_inverse() else {
            return self.allocate_thrust_only(m, u, thrust, live);
        };
        let t_part = inv * Vector3::new(target[0], 0.0, 0.0);
        let rp_part = inv * Vector3::new(0.0, target[1], target[2]);
        let amax = self.max_speed_squared;
        let feasible = |t: f64, c: f64| {
            let a = t_part * t + rp_part * c;
            a.iter()
                .all(|&x| x >= -1e-9 * amax && x <= amax * (1.0 + 1e-12))
        };
        let (t, c) = if feasible(1.0, 1.0) {
            (1.0, 1.0)
        } else if feasible(1.0, 0.0) {
            (1.0, largest_feasible(|c| feasible(1.0, c)))
        } else {
            (largest_feasible(|t| feasible(t, 0.0)), 0.0)
        };
        let a_live = t_part * t + rp_part * c;
        let mut a = [0.0; 4];
        a[dead] = if k[dead] > 0.0 { a_dead } else { 0.0 };
        for (j, &i) in live.iter().enumerate() {
            a[i] = a_live[j];
        }
        self.finish(m, u, a, true, true, c, t, [false, false, false, true])
    }

    fn allocate_thrust_only(
        &self,
        m: &Matrix4<f64>,
        u: &[f64; 4],
        thrust: f64,
        live: &[usize],
    ) -> Allocation {
        let per_unit: f64 = live.iter().map(|&i| m[(0, i)]).sum();
        let mut a = [0.0; 4];
        let mut t_scale = 0.0;
        if per_unit > 0.0 {
            let share = (thrust / per_unit).min(self.max_speed_squared);
            for &i in live {
                a[i] = share;
            }
            t_scale = if thrust > 0.0 {
                share * per_unit / thrust
            } else {
                1.0
            };
        }
        self.finish(m, u, a, true, true, 0.0, t_scale, [false, true, true, true])
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        m: &Matrix4<f64>,
        u: &[f64; 4],
        a: [f64; 4],
        saturated: bool,
        yaw_given_up: bool,
        roll_pitch_scale: f64,
        thrust_scale: f64,
        uncontrolled: [bool; 4],
    ) -> Allocation {
        let omega_squared = a.map(|x| x.clamp(0.0, self.max_speed_squared));
        let omega = omega_squared.map(|x| x.sqrt().min(self.max_speed));
        let achieved: [f64; 4] = (m * Vector4::from(omega_squared)).into();
        let at_limit = omega_squared
            .iter()
            .any(|&x| x <= 0.0 || x >= self.max_speed_squared);
        let thrust_clipped = u[0] < 0.0;
        Allocation {
            omega_squared,
            omega,
            achieved,
            saturated: saturated || at_limit || thrust_clipped,
            yaw_given_up,
            roll_pitch_scale,
            thrust_scale,
            uncontrolled,
        }
    }
}

// The allocator runs every step; the two products with a diagonal matrix it needs were 4×4
// matrix products (64 multiplications each). Each entry of such a product is one non-zero term
// plus three terms `x·0` (signed zeros, their signs those of the constant matrix): adding the
// zeros changes a non-zero term not at all, and a zero term only in its sign. So the product is
// exactly `term + zeros`, with `zeros` the sum of the three signed zeros, fixed by the constant
// matrix and computed once (bit for bit the product nalgebra computes, signed zeros included).

/// `zeros[(i, j)]` = Σ_{l ≠ j} `a[(i, l)]·0` for `a·diag(k)`.
fn column_scaling_zeros(a: &Matrix4<f64>) -> Matrix4<f64> {
    Matrix4::from_fn(|i, j| {
        (0..4)
            .filter(|&l| l != j)
            .fold(None, |acc: Option<f64>, l| {
                let z = a[(i, l)] * 0.0;
                Some(acc.map_or(z, |s| z + s))
            })
            .unwrap_or(0.0)
    })
}

/// `zeros[(i, j)]` = Σ_{l ≠ i} `0·a[(l, j)]` for `diag(d)·a`.
fn row_scaling_zeros(a: &Matrix4<f64>) -> Matrix4<f64> {
    Matrix4::from_fn(|i, j| {
        (0..4)
            .filter(|&l| l != i)
            .fold(None, |acc: Option<f64>, l| {
                let z = 0.0 * a[(l, j)];
                Some(acc.map_or(z, |s| z + s))
            })
            .unwrap_or(0.0)
    })
}

/// `a·diag(k)`, equal bit for bit to the matrix product (finite `a` and `k`).
fn scale_columns(a: &Matrix4<f64>, zeros: &Matrix4<f64>, k: &[f64; 4]) -> Matrix4<f64> {
    Matrix4::from_fn(|i, j| a[(i, j)] * k[j] + zeros[(i, j)])
}

/// `diag(d)·a`, equal bit for bit to the matrix product (finite `a` and `d`).
fn scale_rows(a: &Matrix4<f64>, zeros: &Matrix4<f64>, d: &[f64; 4]) -> Matrix4<f64> {
    Matrix4::from_fn(|i, j| d[i] * a[(i, j)] + zeros[(i, j)])
}

/// Largest x in [0, 1] with `ok(x)`, given `ok(0)` and a convex feasible set (bisection).
fn largest_feasible(ok: impl Fn(f64) -> bool) -> f64 {
    if ok(1.0) {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod diagonal_product_tests {
    //! The scaled matrices against nalgebra's matrix products with a diagonal matrix, bit for
    //! bit (signed zeros included): the allocator's results must not depend on the shortcut.
    use super::*;

    /// Effectiveness values of every kind the allocator sees: 1, 0, −0 (what `clamp` leaves of
    /// −0), the dead-rotor threshold and values between.
    const K: [f64; 7] = [
        1.0,
        0.0,
        -0.0,
        DEAD_ROTOR_THRESHOLD,
        0.4,
        0.123_456_789,
        0.999_999,
    ];

    fn matrices() -> Vec<Matrix4<f64>> {
        let params = VehicleParams::default();
        let b = RotorGeometry::from_params(&params).effectiveness_matrix(&params);
        let mut v = vec![b, b.try_inverse().unwrap()];
        // A matrix with zeros of both signs and negative entries in every row and column.
        v.push(Matrix4::from_fn(|i, j| match (i + 2 * j) % 4 {
            0 => 0.0,
            1 => -0.0,
            2 => -1.5 - i as f64,
            _ => 2.25 + j as f64,
        }));
        v
    }

    fn same_bits(a: &Matrix4<f64>, b: &Matrix4<f64>) -> bool {
        a.iter()
            .zip(b.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits())
    }

    #[test]
    fn scaled_columns_and_rows_equal_the_matrix_products() {
        for a in matrices() {
            let (zc, zr) = (column_scaling_zeros(&a), row_scaling_zeros(&a));
            for k0 in K {
                for k1 in K {
                    let k = [k0, k1, K[(k0.to_bits() % 7) as usize], 0.4];
                    let by_product = a * Matrix4::from_diagonal(&Vector4::from(k));
                    assert!(
                        same_bits(&scale_columns(&a, &zc, &k), &by_product),
                        "{a} {k:?}"
                    );
                    let by_product = Matrix4::from_diagonal(&Vector4::from(k)) * a;
                    assert!(
                        same_bits(&scale_rows(&a, &zr, &k), &by_product),
                        "{a} {k:?}"
                    );
                }
            }
        }
    }
}
