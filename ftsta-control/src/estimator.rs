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
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        EstimatorConfig {
            time_constant: 0.005,
            min_command_speed: 50.0,
            activation_threshold: 0.05,
            motor_time_constant: 0.0,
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
}

impl Default for EstimatorState {
    fn default() -> Self {
        EstimatorState {
            k_hat: [1.0; 4],
            expected_speed: [0.0; 4],
            has_expected: false,
        }
    }
}

impl EstimatorState {
    /// Folds in one sample: `measured` speeds at the end of an interval of length `dt` over which
    /// `commanded` was held. Rotors whose expected speed is below the minimum keep their estimate.
    pub fn update(
        &mut self,
        config: &EstimatorConfig,
        commanded: &[f64; 4],
        measured: &[f64; 4],
        dt: f64,
    ) {
        // Exact discretisations of first-order lags for an input held over dt, so neither the
        // estimate nor the motor model depends on the communication step.
        let gain = 1.0 - (-dt / config.time_constant).exp();
        if config.motor_time_constant > 0.0 {
            if !self.has_expected {
                // The motors' state before the first command is only known from measurement.
                self.expected_speed = measured.map(|w| w.max(0.0));
                self.has_expected = true;
            }
            let motor = 1.0 - (-dt / config.motor_time_constant).exp();
            for (expected, &cmd) in self.expected_speed.iter_mut().zip(commanded) {
                *expected += motor * (cmd - *expected);
            }
        } else {
            self.expected_speed = *commanded;
            self.has_expected = true;
        }
        for ((k, &expected), &meas) in self
            .k_hat
            .iter_mut()
            .zip(&self.expected_speed)
            .zip(measured)
        {
            if expected > config.min_command_speed && expected > 0.0 {
                // Bounded so one wild sample cannot drag the filter far.
                let ratio = (meas.max(0.0) / expected).powi(2).min(MAX_RATIO);
                *k = (*k + gain * (ratio - *k)).clamp(0.0, MAX_RATIO);
            }
        }
    }

    /// The effectiveness the allocator should use: k̂ clipped to [0, 1], or 1 where the loss is
    /// below the activation threshold.
    pub fn effectiveness(&self, config: &EstimatorConfig) -> [f64; 4] {
        self.k_hat.map(|k| {
            let k = k.min(1.0);
            if 1.0 - k < config.activation_threshold {
                1.0
            } else {
                k
            }
        })
    }
}
