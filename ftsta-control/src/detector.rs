//! Thrust-fault detection from the attitude dynamics: a loss of *thrust* effectiveness
//! (propeller damage) leaves the rotor at its commanded speed, so the speed-based estimator of
//! eqs. (30)–(31) cannot see it; the body does. The detector compares the measured angular
//! acceleration with the one the controller's own model (B matrix, inertia, rotor gyroscopic
//! and spin-up torques) gives for the *measured* rotor speeds, and maps the torque residual to a
//! per-rotor effectiveness.
//!
//! Model (body frame, world z up): `J·ω̇ = τ(ω_R) − ω × (J·ω) − ω × (h·e_z) + τ_spin-up`, with
//! `τ(ω_R)` the torque rows of `B·[ω_1², …, ω_4²]ᵀ`. A thrust loss δ on rotor i (thrust and drag
//! × (1 − δ)) changes the true torque by `−δ·b_i·ω_i²`, `b_i` the torque part of column i of B,
//! so the residual `r = J·ω̇ + ω × (J·ω) + ω × (h·e_z) − τ(ω_R) − τ_spin-up` is `−δ·b_i·ω_i²`
//! whatever the controller does. Under the single-fault hypothesis each rotor's loss is the
//! least-squares fit `δ_i = −rᵀ·s_i / (s_iᵀ·s_i)`, `s_i = b_i·ω_i²`: in the "+" layout the four
//! torque signatures are pairwise distinct (opposite rotors have opposite roll/pitch moments), so
//! the residual of a loss on rotor i fits only rotor i with δ > 0.
//!
//! ω̇ comes from the difference of two gyro samples; the raw δ_i is low-passed with time
//! constant T_f (exact discretisation, so the result does not depend on the step). Differencing
//! then low-passing white gyro noise of σ gives ≈ √2·σ·(1 − e^(−h/T_f))/h of ω̇ noise (0.14 rad/s²
//! for σ = 0.01 rad/s, h = 1 ms, T_f = 10 ms, against ≈ 84 rad/s² of roll acceleration for a
//! total loss of one rotor of the paper's vehicle in hover).
//!
//! The altitude channel is not used: differencing the measured vertical velocity (0.02 m/s noise
//! at 1 kHz) gives tens of m/s² of noise, and a 10 % mass mismatch alone would read as a 10 %
//! loss on every rotor. The torque residual with inertia mismatch ε reads as a loss of ε of the
//! torque being commanded, spread over the rotors that produce it: small in flight near hover.
//!
//! Off by default ([`DetectorConfig::enabled`] = false): the controller is then the paper's, bit
//! for bit.

use serde::{Deserialize, Serialize};

use crate::geometry::RotorGeometry;
use crate::params::{check_closed, check_open, ParamError, VehicleParams};

/// Bound on one raw loss sample, so one wild gyro sample cannot drag the filter far.
const MAX_RAW_LOSS: f64 = 3.0;

/// Detector settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DetectorConfig {
    /// Whether the detector runs and its estimate is used (allocation 1 and loss-mode entry).
    pub enabled: bool,
    /// Estimated loss δ (in [0, 1]) at which a rotor is taken as damaged: its effectiveness
    /// 1 − δ is then used; below, 1. Released when δ falls below half of it (hysteresis).
    pub threshold: f64,
    /// Time constant of the first-order low-pass on the raw loss, s.
    pub time_constant: f64,
    /// Below this rotor speed the rotor's signature is too small to fit and its estimate is
    /// held, rad/s.
    pub min_rotor_speed: f64,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        DetectorConfig {
            enabled: false,
            threshold: 0.3,
            time_constant: 0.01,
            min_rotor_speed: 50.0,
        }
    }
}

impl DetectorConfig {
    /// Refuses out-of-range settings, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_closed("detector.threshold", self.threshold, 0.01, 1.0)?;
        check_open("detector.time_constant", self.time_constant, 0.0, 1e3)?;
        check_closed("detector.min_rotor_speed", self.min_rotor_speed, 0.0, 1e6)
    }
}

/// Detector state: plain data.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DetectorState {
    /// Whether `last_body_rates` and `last_rotor_speeds` hold a sample.
    pub has_last: bool,
    /// Body rates of the previous sample, rad/s.
    pub last_body_rates: [f64; 3],
    /// Rotor speeds of the previous sample, rad/s.
    pub last_rotor_speeds: [f64; 4],
    /// Filtered loss estimate δ per rotor (may be negative: more torque than modelled).
    pub loss: [f64; 4],
    /// Rotor taken as damaged (index), with hysteresis.
    pub damaged: Option<usize>,
}

impl DetectorState {
    /// Folds in one sample: `body_rates` (p, q, r, body frame) and `rotor_speeds` measured now,
    /// `dt` after the previous sample. `motor_time_constant` (s, 0 = ideal motors) decides
    /// whether the rotors' spin-up torque is part of the model (ideal motors jump and exert
    /// none) and which speeds acted over the interval (ideal: the ones measured now; lagging:
    /// the mean of the two samples). `gain` = [`crate::estimator::lag_gain`]`(dt,
    /// time_constant)` is the filter's gain (a controller keeps it while the step length does
    /// not change).
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        config: &DetectorConfig,
        params: &VehicleParams,
        geometry: &RotorGeometry,
        body_rates: &[f64; 3],
        rotor_speeds: &[f64; 4],
        motor_time_constant: f64,
        dt: f64,
        gain: f64,
    ) {
        if !self.has_last || dt <= 0.0 {
            self.has_last = true;
            self.last_body_rates = *body_rates;
            self.last_rotor_speeds = *rotor_speeds;
            return;
        }
        let lag = motor_time_constant > 0.0;
        let w: [f64; 3] = std::array::from_fn(|a| 0.5 * (body_rates[a] + self.last_body_rates[a]));
        let wdot: [f64; 3] =
            std::array::from_fn(|a| (body_rates[a] - self.last_body_rates[a]) / dt);
        let speeds: [f64; 4] = std::array::from_fn(|i| {
            let now = rotor_speeds[i].max(0.0);
            if lag {
                0.5 * (now + self.last_rotor_speeds[i].max(0.0))
            } else {
                now
            }
        });
        let (ix, iy, iz) = (params.inertia_x, params.inertia_y, params.inertia_z);
        let h = params.rotor_inertia * geometry.net_rotor_speed(&speeds);
        // Torque the model needs for the measured motion: J·ω̇ + ω × (J·ω) + ω × (h·e_z).
        let mut needed = [
            ix * wdot[0] + (iz - iy) * w[1] * w[2] + w[1] * h,
            iy * wdot[1] + (ix - iz) * w[2] * w[0] - w[0] * h,
            iz * wdot[2] + (iy - ix) * w[0] * w[1],
        ];
        if lag {
            // Spin-up reaction −J_R·Σ spin_i·ω̇_i, as the plant applies it.
            let mut spin_up = 0.0;
            for (i, rotor) in geometry.rotors.iter().enumerate() {
                spin_up -= rotor.spin.sign()
                    * (rotor_speeds[i].max(0.0) - self.last_rotor_speeds[i].max(0.0))
                    / dt;
            }
            needed[2] -= params.rotor_inertia * spin_up;
        }
        let kf = params.thrust_coefficient;
        let km = params.drag_coefficient;
        let mut signatures = [[0.0; 3]; 4];
        for (i, rotor) in geometry.rotors.iter().enumerate() {
            let [x, y, _] = rotor.position;
            let w2 = speeds[i] * speeds[i];
            // Torque part of column i of B times ω_i²: (K_f·y, −K_f·x, −spin·K_m)·ω_i².
            signatures[i] = [kf * y * w2, -kf * x * w2, -rotor.spin.sign() * km * w2];
            for (n, v) in needed.iter_mut().zip(&signatures[i]) {
                *n -= v;
            }
        }
        let residual = needed;
        for (i, s) in signatures.iter().enumerate() {
            if speeds[i] <= config.min_rotor_speed {
                continue;
            }
            let norm: f64 = s.iter().map(|v| v * v).sum();
            if norm <= 0.0 {
                continue;
            }
            let fit: f64 = -(0..3).map(|a| residual[a] * s[a]).sum::<f64>() / norm;
            let raw = fit.clamp(-MAX_RAW_LOSS, MAX_RAW_LOSS);
            self.loss[i] += gain * (raw - self.loss[i]);
        }
        // Single-fault hypothesis: the rotor with the largest loss is the candidate.
        let (j, worst) = self
            .loss
            .iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |b, (i, &v)| if v > b.1 { (i, v) } else { b },
            );
        self.damaged = match self.damaged {
            Some(d) if self.loss[d] >= 0.5 * config.threshold && d == j => Some(d),
            _ if worst >= config.threshold => Some(j),
            Some(d) if self.loss[d] >= 0.5 * config.threshold => Some(d),
            _ => None,
        };
        self.last_body_rates = *body_rates;
        self.last_rotor_speeds = *rotor_speeds;
    }

    /// Thrust effectiveness per rotor as the detector sees it: 1 − δ (in [0, 1]) on the rotor
    /// taken as damaged, 1 on the others.
    pub fn effectiveness(&self) -> [f64; 4] {
        let mut k = [1.0; 4];
        if let Some(d) = self.damaged {
            k[d] = (1.0 - self.loss[d]).clamp(0.0, 1.0);
        }
        k
    }

    /// Whether every number of the state is finite.
    pub fn is_finite(&self) -> bool {
        self.last_body_rates
            .iter()
            .chain(&self.last_rotor_speeds)
            .chain(&self.loss)
            .all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates the rigid body of the model with one rotor's thrust and drag scaled by
    /// `1 − delta` (explicit Euler at `dt`, a second implementation of Euler's equations written
    /// with nalgebra's cross product) and feeds the detector.
    fn fly(delta: f64, rotor: usize, steps: usize, dt: f64) -> DetectorState {
        use nalgebra::{Matrix3, Vector3};
        let p = VehicleParams::default();
        let g = RotorGeometry::from_params(&p);
        let cfg = DetectorConfig {
            enabled: true,
            ..DetectorConfig::default()
        };
        let b = g.effectiveness_matrix(&p);
        let j = Matrix3::from_diagonal(&Vector3::new(p.inertia_x, p.inertia_y, p.inertia_z));
        let mut w = Vector3::new(0.1, -0.2, 0.3);
        let speeds = [380.0, 350.0, 360.0, 370.0];
        let mut state = DetectorState::default();
        for _ in 0..steps {
            state.update(
                &cfg,
                &p,
                &g,
                &w.into(),
                &speeds,
                0.0,
                dt,
                crate::estimator::lag_gain(dt, cfg.time_constant),
            );
            let mut tau = Vector3::zeros();
            for (i, &s) in speeds.iter().enumerate() {
                let k = if i == rotor { 1.0 - delta } else { 1.0 };
                tau += Vector3::new(b[(1, i)], b[(2, i)], b[(3, i)]) * k * s * s;
            }
            let h = p.rotor_inertia * g.net_rotor_speed(&speeds);
            let wdot = j.try_inverse().unwrap()
                * (tau - w.cross(&(j * w)) - w.cross(&Vector3::new(0.0, 0.0, h)));
            w += wdot * dt;
        }
        state
    }

    #[test]
    fn healthy_rotors_read_no_loss() {
        // The same model, no noise: what remains is the explicit-Euler integration against the
        // detector's midpoint rates in the gyroscopic term, O(h·ω̇) ≈ 1e-5 of loss here; 1e-4
        // is that with margin and three orders below the threshold.
        let s = fly(0.0, 0, 200, 1e-3);
        assert!(s.loss.iter().all(|l| l.abs() < 1e-4), "{:?}", s.loss);
        assert_eq!(s.damaged, None);
    }

    #[test]
    fn the_lost_fraction_is_found_on_the_right_rotor() {
        // Euler integration and the detector's midpoint rates differ by O(dt·ω̇) in the
        // gyroscopic term: 1e-3 of loss is ample. After 200 steps = 20 T_f the filter has
        // converged to e^-20.
        for rotor in 0..4 {
            for delta in [0.4, 1.0] {
                let s = fly(delta, rotor, 200, 1e-3);
                assert_eq!(
                    s.damaged,
                    Some(rotor),
                    "rotor {rotor}, {delta}: {:?}",
                    s.loss
                );
                assert!((s.loss[rotor] - delta).abs() < 1e-3, "{:?}", s.loss);
                let k = s.effectiveness();
                assert!((k[rotor] - (1.0 - delta)).abs() < 1e-3);
                for (i, ki) in k.iter().enumerate() {
                    if i != rotor {
                        assert_eq!(*ki, 1.0);
                    }
                }
            }
        }
    }

    #[test]
    fn detection_time_follows_the_filter() {
        // A step loss δ = 1 reaches the threshold 0.3 after T_f·ln(1/0.7) = 3.6 ms of the
        // first-order filter; in steps of 1 ms the loss must be flagged at the 4th or 5th
        // update (one update only stores the first sample).
        let flagged = (1..=10).find(|&n| fly(1.0, 2, n, 1e-3).damaged.is_some());
        assert_eq!(flagged, Some(5));
    }
}
