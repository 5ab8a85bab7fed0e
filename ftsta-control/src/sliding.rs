//! Sliding surface (13) and the three switching laws: sign (19)–(23), the continuous function
//! (24), and super-twisting (25)–(29).
//!
//! Error convention (see the crate docs): `e = x − x_d`, `s = ė + λe`. The switching term `v`
//! is what the law asks of `ṡ`, in the channel's acceleration units (m/s² or rad/s²); the
//! channel turns it into a force or torque through the model, so `k` means the same thing on
//! every channel whatever its inertia.

use serde::{Deserialize, Serialize};

use crate::params::{check_closed, check_open, ParamError};

/// λ and k of one channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelGains {
    /// Slope λ of the sliding surface s = ė + λe, 1/s.
    pub lambda: f64,
    /// Switching gain k: the bound on the matched disturbance (sign and continuous laws, in
    /// m/s² or rad/s²) or on its rate (super-twisting, m/s³ or rad/s³; α = 1.5√k, β = 1.1k).
    pub k: f64,
}

impl ChannelGains {
    /// Refuses non-positive λ or k, naming `{prefix}.lambda` / `{prefix}.k`.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        check_open(&format!("{prefix}.lambda"), self.lambda, 0.0, 1e6)?;
        check_closed(&format!("{prefix}.k"), self.k, 0.0, 1e9)?;
        Ok(())
    }
}

/// The switching law added to the equivalent control.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SwitchingLaw {
    /// `v = −k·sign(s)`, eqs. (19)–(23). Chatters.
    Sign,
    /// `v = −k·fun(s/width)`, eq. (24) with an even exponent `n`, its argument clipped to
    /// [−1, 1] (see the crate docs: outside that interval eq. (24) falls back towards 0).
    Continuous {
        /// Even exponent n ≥ 2 of eq. (24).
        n: u32,
        /// Boundary-layer width: |s| at which fun reaches ±1 (m/s or rad/s).
        width: f64,
    },
    /// `v = −α√|s|·sign(s) + w`, `ẇ = −β·sign(s)`, α = 1.5√k, β = 1.1k, eqs. (25)–(29).
    SuperTwisting,
}

impl SwitchingLaw {
    /// Refuses an odd or zero exponent and a non-positive boundary layer.
    pub fn validate(&self) -> Result<(), ParamError> {
        if let SwitchingLaw::Continuous { n, width } = *self {
            if n == 0 || n % 2 != 0 || n > 64 {
                return Err(ParamError::OutOfRange {
                    field: "continuous_exponent".into(),
                    value: n as f64,
                    allowed: "even integers 2..=64".into(),
                });
            }
            check_open("boundary_layer", width, 0.0, 1e6)?;
        }
        Ok(())
    }

    /// Whether the law carries the integral state `w`.
    pub fn has_integral(&self) -> bool {
        matches!(self, SwitchingLaw::SuperTwisting)
    }

    /// The switching term `v` for sliding variable `s` and integral state `w`.
    pub fn switching_term(&self, gains: &ChannelGains, s: f64, w: f64) -> f64 {
        match *self {
            SwitchingLaw::Sign => -gains.k * sign(s),
            SwitchingLaw::Continuous { n, width } => -gains.k * continuous_sign(s / width, n),
            SwitchingLaw::SuperTwisting => {
                -super_twisting_alpha(gains.k) * s.abs().sqrt() * sign(s) + w
            }
        }
    }

    /// Rate of the integral state, `ẇ = −β·sign(s)` (0 for laws without one).
    pub fn integral_rate(&self, gains: &ChannelGains, s: f64) -> f64 {
        match self {
            SwitchingLaw::SuperTwisting => -super_twisting_beta(gains.k) * sign(s),
            _ => 0.0,
        }
    }
}

/// α = 1.5·√k of eqs. (25)–(29).
pub fn super_twisting_alpha(k: f64) -> f64 {
    1.5 * k.sqrt()
}

/// β = 1.1·k of eqs. (25)–(29).
pub fn super_twisting_beta(k: f64) -> f64 {
    1.1 * k
}

/// Sliding surface (13), `s = ė + λe`.
pub fn surface(error: f64, error_rate: f64, lambda: f64) -> f64 {
    error_rate + lambda * error
}

/// sign with sign(0) = 0 (the set-valued sign's centre), so a system at rest on s = 0 gets no kick.
pub fn sign(s: f64) -> f64 {
    if s > 0.0 {
        1.0
    } else if s < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Eq. (24), `[(1+s)^n − (1−s)^n] / [(1+s)^n + (1−s)^n]`, with `s` clipped to [−1, 1].
///
/// For |s| < 1 this equals `tanh(n·atanh(s))`: odd, increasing, ±1 at ±1. For |s| > 1 the
/// literal formula decays back to 0 (n = 2 gives 2s/(1+s²)), which would switch the control
/// off far from the surface; clipping keeps it a saturation-like replacement of sign.
pub fn continuous_sign(s: f64, n: u32) -> f64 {
    let s = s.clamp(-1.0, 1.0);
    let a = (1.0 + s).powi(n as i32);
    let b = (1.0 - s).powi(n as i32);
    (a - b) / (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn continuous_function_equals_tanh_form_and_is_clipped() {
        for n in [2u32, 4, 6] {
            for i in -99..=99 {
                let s = i as f64 / 100.0;
                // Closed form tanh(n·atanh s) is an independent expression of eq. (24); the
                // two agree to rounding (1e-12 covers powi vs tanh/atanh rounding at |s| ≤ 0.99).
                let expected = (n as f64 * s.atanh()).tanh();
                assert!(
                    (continuous_sign(s, n) - expected).abs() < 1e-12,
                    "n={n} s={s}"
                );
            }
            assert_eq!(continuous_sign(5.0, n), 1.0);
            assert_eq!(continuous_sign(-5.0, n), -1.0);
        }
    }

    #[test]
    fn validation_names_the_field() {
        let e = SwitchingLaw::Continuous { n: 3, width: 1.0 }
            .validate()
            .unwrap_err()
            .to_string();
        assert!(e.contains("continuous_exponent"), "{e}");
        let g = ChannelGains {
            lambda: -1.0,
            k: 1.0,
        };
        assert!(g
            .validate("gains.phi")
            .unwrap_err()
            .to_string()
            .contains("gains.phi.lambda"));
    }
}
