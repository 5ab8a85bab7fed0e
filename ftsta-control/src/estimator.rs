//! Loss-of-effectiveness estimation, eqs. (30)–(31), from commanded vs measured rotor speed.
//!
//! Eq. (30) defines the loss on rotor *speed*, `LE = (ω_d − ω)/ω_d`, while eq. (33) scales
//! *thrust*; thrust goes with ω², so the thrust effectiveness seen from speeds is
//! `k = (ω/ω_d)²` (= (1 − LE)²). That is what this estimator reports.

use serde::{Deserialize, Serialize};

use crate::params::{check_closed, check_open, ParamError};

/// Upper bound on one raw sample (ω/ω_d)² and on the filtered ratio.
const MAX_RATIO: f64 = 1.5;

/// Estimator settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorConfig {
    /// Time constant of the first-order low-pass on the raw ratio (ω/ω_d)², s.
    pub time_constant: f64,
    /// Below this commanded speed the ratio is too noisy to trust and the estimate is held, rad/s.
    pub min_command_speed: f64,
    /// Activation threshold on the estimated loss 1 − k: below it the rotor is taken as healthy
    /// (k = 1), so measurement noise does not perturb a healthy allocation.
    pub activation_threshold: f64,
    /// Time constant of the motors' first-order response, s; 0 = ideal motors (the paper).
    /// With lagging motors the measured speed is compared with the speed a healthy motor would
    /// have reached under the same commands, not with the command itself, so the lag is not
    /// mistaken for a loss of effectiveness.
    #[serde(default)]
    pub motor_time_constant: f64,
    /// Hysteresis on the activation threshold: a rotor taken as faulty (loss ≥ threshold) is
    /// taken as healthy again only when the loss falls below threshold − hysteresis, so noise
    /// on a loss near the threshold cannot toggle the allocation every step. 0 = no hysteresis;
    /// at or above the threshold a rotor once taken as faulty stays so.
    #[serde(default)]
    pub activation_hysteresis: f64,
    /// With lagging motors (`motor_time_constant` > 0): estimate the speed per unit command ρ
    /// by regressing the measured speed increments on the commands, (E1)–(E4) of the crate
    /// docs, instead of comparing the measured speed with a healthy motor model started from
    /// the first measurement. Off: the model comparison (a loss present before the first
    /// sample is then seen only as fast as the motor's own lag, τ).
    #[serde(default)]
    pub lag_regression: bool,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        EstimatorConfig {
            time_constant: 0.005,
            min_command_speed: 50.0,
            activation_threshold: 0.05,
            motor_time_constant: 0.0,
            activation_hysteresis: 0.0,
            lag_regression: false,
        }
    }
}

impl EstimatorConfig {
    /// Refuses out-of-range settings, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_open("estimator.time_constant", self.time_constant, 0.0, 1e6)?;
        check_closed(
            "estimator.min_command_speed",
            self.min_command_speed,
            0.0,
            1e6,
        )?;
        check_closed(
            "estimator.activation_threshold",
            self.activation_threshold,
            0.0,
            1.0,
        )?;
        check_closed(
            "estimator.motor_time_constant",
            self.motor_time_constant,
            0.0,
            1e3,
        )?;
        check_closed(
            "estimator.activation_hysteresis",
            self.activation_hysteresis,
            0.0,
            1.0,
        )?;
        Ok(())
    }
}

/// Filtered effectiveness per rotor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EstimatorState {
    /// Low-pass filtered ratio (ω/ω_d)² per rotor, in [0, 1.5]. Not clipped at 1 before the
    /// filter: clipping noisy samples at 1 would bias a healthy rotor's estimate low.
    pub k_hat: [f64; 4],
    /// Speed a healthy motor would have now under the commands so far (the reference for the
    /// ratio), rad/s; meaningful once `has_expected` is set.
    pub expected_speed: [f64; 4],
    /// Whether `expected_speed` has been initialised from a measurement.
    pub has_expected: bool,
    /// Rotors currently taken as faulty (the allocator uses their k̂), updated with hysteresis.
    #[serde(default)]
    pub active: [bool; 4],
    /// Sums of the regression (E2): Σ a^(N−j)·x_j·y_j per rotor.
    #[serde(default)]
    pub regression_xy: [f64; 4],
    /// Sums of the regression (E2): Σ a^(N−j)·x_j² per rotor.
    #[serde(default)]
    pub regression_xx: [f64; 4],
    /// The previous sample of the measured speeds, rad/s (for the increments of (E1)).
    #[serde(default)]
    pub last_measured: [f64; 4],
    /// Whether `last_measured` holds a sample.
    #[serde(default)]
    pub has_measured: bool,
}

impl Default for EstimatorState {
    fn default() -> Self {
        EstimatorState {
            k_hat: [1.0; 4],
            expected_speed: [0.0; 4],
            has_expected: false,
            active: [false; 4],
            regression_xy: [0.0; 4],
            regression_xx: [0.0; 4],
            last_measured: [0.0; 4],
            has_measured: false,
        }
    }
}

/// `1 − e^(−dt/T)`: the gain of a first-order lag of time constant `T` discretised exactly for
/// an input held over `dt`.
pub fn lag_gain(dt: f64, time_constant: f64) -> f64 {
    1.0 - (-dt / time_constant).exp()
}

/// The motor model's gain, [`lag_gain`] of `motor_time_constant`; 0 (unused) for ideal motors.
pub fn motor_gain(dt: f64, config: &EstimatorConfig) -> f64 {
    if config.motor_time_constant > 0.0 {
        lag_gain(dt, config.motor_time_constant)
    } else {
        0.0
    }
}

impl EstimatorState {
    /// Folds in one sample: `measured` speeds at the end of an interval of length `dt` over which
    /// `commanded` was held. Rotors whose expected speed is below the minimum keep their estimate;
    /// so do all four when no rotor's measured speed is positive.
    pub fn update(
        &mut self,
        config: &EstimatorConfig,
        commanded: &[f64; 4],
        measured: &[f64; 4],
        dt: f64,
    ) {
        // Exact discretisations of first-order lags for an input held over dt, so neither the
        // estimate nor the motor model depends on the communication step.
        let gain = lag_gain(dt, config.time_constant);
        let motor = motor_gain(dt, config);
        self.update_with_gains(config, commanded, measured, gain, motor);
    }

    /// [`EstimatorState::update`] with its two gains given: `gain` = [`lag_gain`]`(dt,
    /// time_constant)`, `motor` = [`motor_gain`]`(dt, config)` (a controller keeps
    /// them while the step length does not change).
    pub fn update_with_gains(
        &mut self,
        config: &EstimatorConfig,
        commanded: &[f64; 4],
        measured: &[f64; 4],
        gain: f64,
        motor: f64,
    ) {
        if config.motor_time_constant > 0.0 {
            if !self.has_expected {
                // The motors' state before the first command is only known from measurement.
                self.expected_speed = measured.map(|w| w.max(0.0));
                self.has_expected = true;
            }
            for (expected, &cmd) in self.expected_speed.iter_mut().zip(commanded) {
                *expected += motor * (cmd - *expected);
            }
        } else {
            self.expected_speed = *commanded;
            self.has_expected = true;
        }
        // A sample in which no rotor turns says nothing about how the rotors share the thrust,
        // which is all the allocator uses k for: either no measurement has arrived yet (an FMI
        // master whose connections start at 0.0, as fmpy's do, hands the controller all-zero
        // speeds on its first steps) or every motor has stopped, when no redistribution can
        // help. Driving all four k toward 0 on it would only make the next allocation overdrive
        // every rotor while the filter recovers. One rotor at 0 among turning ones is a loss
        // and is estimated as such.
        let any_turning = measured.iter().any(|&w| w > 0.0);
        if config.lag_regression && config.motor_time_constant > 0.0 {
            // Not even as the regression's first sample: its increments would start from 0.
            if any_turning {
                self.update_regression(config, commanded, measured, gain, motor);
            }
        } else {
            for ((k, &expected), &meas) in self
                .k_hat
                .iter_mut()
                .zip(&self.expected_speed)
                .zip(measured)
            {
                if any_turning && expected > config.min_command_speed && expected > 0.0 {
                    // Bounded so one wild sample cannot drag the filter far.
                    let ratio = (meas.max(0.0) / expected).powi(2).min(MAX_RATIO);
                    *k = (*k + gain * (ratio - *k)).clamp(0.0, MAX_RATIO);
                }
            }
        }
        for (active, &k) in self.active.iter_mut().zip(&self.k_hat) {
            let loss = 1.0 - k.min(1.0);
            if loss >= config.activation_threshold {
                *active = true;
            } else if loss < config.activation_threshold - config.activation_hysteresis {
                *active = false;
            }
        }
    }

    /// (E1)–(E4): the speed per unit command from the increments of the measured speeds,
    /// `y = ω_m(t_j) − a·ω_m(t_{j−1}) = ρ·x`, `x = (1 − a)·u` (`motor` = 1 − a), by least squares
    /// with the forgetting factor a, then k = ρ̂² through the estimator's low-pass (`gain`).
    fn update_regression(
        &mut self,
        config: &EstimatorConfig,
        commanded: &[f64; 4],
        measured: &[f64; 4],
        gain: f64,
        motor: f64,
    ) {
        let a = 1.0 - motor;
        if !self.has_measured {
            // One sample gives no increment.
            self.last_measured = measured.map(|w| w.max(0.0));
            self.has_measured = true;
            return;
        }
        for i in 0..4 {
            let meas = measured[i].max(0.0);
            if commanded[i] > config.min_command_speed {
                let x = motor * commanded[i];
                let y = meas - a * self.last_measured[i];
                self.regression_xy[i] = a * self.regression_xy[i] + x * y;
                self.regression_xx[i] = a * self.regression_xx[i] + x * x;
                let rho = (self.regression_xy[i] / self.regression_xx[i]).max(0.0);
                // Bounded so one wild sample cannot drag the filter far.
                let ratio = (rho * rho).min(MAX_RATIO);
                self.k_hat[i] =
                    (self.k_hat[i] + gain * (ratio - self.k_hat[i])).clamp(0.0, MAX_RATIO);
            }
            self.last_measured[i] = meas;
        }
    }

    /// The effectiveness the allocator should use: k̂ clipped to [0, 1] on the rotors taken as
    /// faulty, 1 on the others. Without hysteresis a rotor is faulty exactly when its loss
    /// 1 − k̂ reaches the activation threshold; with it, see
    /// [`EstimatorConfig::activation_hysteresis`].
    pub fn effectiveness(&self, config: &EstimatorConfig) -> [f64; 4] {
        std::array::from_fn(|i| {
            let k = self.k_hat[i].min(1.0);
            let faulty = if config.activation_hysteresis > 0.0 {
                self.active[i]
            } else {
                1.0 - k >= config.activation_threshold
            };
            if faulty {
                k
            } else {
                1.0
            }
        })
    }

    /// The speed each rotor reaches per unit command as the estimator sees it, √k̂ clipped to
    /// [0, 1] (k̂ is (ω/ω_expected)², the ratio of squared speeds), with the same activation
    /// rule as [`Self::effectiveness`].
    pub fn speed_ratio(&self, config: &EstimatorConfig) -> [f64; 4] {
        self.effectiveness(config).map(f64::sqrt)
    }
}
