//! The reference signals of the quadrotor closed loop, value and first two time derivatives:
//! constant, step, sine, and a table interpolated linearly. The host's scenarios
//! (`cosim::scenario`) and `Reference.fmu` (`fmu-reference`) both evaluate these functions, so
//! a run with the host's references and one with the FMU's agree bit for bit.
//!
//! Units are the channel's (m for z, x, y; rad for φ, θ, ψ); time in s.
#![warn(missing_docs)]

use serde::{Deserialize, Serialize};

/// Value, first and second time derivative of a reference at one time.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Sample {
    /// Value (m or rad).
    pub value: f64,
    /// First time derivative.
    pub rate: f64,
    /// Second time derivative.
    pub accel: f64,
}

/// `value` at all times.
pub fn constant(value: f64) -> Sample {
    Sample {
        value,
        ..Sample::default()
    }
}

/// `from` before `time`, `to` from `time` on. The derivatives are zero: the jump's impulse is
/// not passed on, as with a step input in a block diagram.
pub fn step(from: f64, to: f64, time: f64, t: f64) -> Sample {
    constant(if t >= time { to } else { from })
}

/// `offset + amplitude·sin(omega·t + phase)` (ω in rad/s) and its derivatives.
pub fn sine(amplitude: f64, omega: f64, phase: f64, offset: f64, t: f64) -> Sample {
    let (s, c) = (omega * t + phase).sin_cos();
    sine_from(amplitude, omega, offset, s, c)
}

/// [`sine`] from `s = sin(ω·t + phase)` and `c = cos(ω·t + phase)` computed by the caller, so
/// sines of one argument can share one `sin_cos`; bit for bit [`sine`]'s result for that `s`,
/// `c`.
pub fn sine_from(amplitude: f64, omega: f64, offset: f64, s: f64, c: f64) -> Sample {
    Sample {
        value: offset + amplitude * s,
        rate: amplitude * omega * c,
        accel: -amplitude * omega * omega * s,
    }
}

/// Samples `(ts, v)` interpolated linearly, held at the first and last value outside their time
/// range. `ts` is strictly increasing with at least one entry and as long as `v` (the callers
/// validate their tables). The second derivative is zero between samples.
pub fn table(ts: &[f64], v: &[f64], t: f64) -> Sample {
    let n = ts.len();
    if t <= ts[0] {
        return constant(v[0]);
    }
    if t >= ts[n - 1] {
        return constant(v[n - 1]);
    }
    // First sample strictly after t: t lies in [ts[k-1], ts[k]).
    let k = ts.partition_point(|&x| x <= t);
    let slope = (v[k] - v[k - 1]) / (ts[k] - ts[k - 1]);
    Sample {
        value: v[k - 1] + slope * (t - ts[k - 1]),
        rate: slope,
        accel: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_switches_at_its_time_with_zero_derivatives() {
        assert_eq!(step(1.0, 3.0, 2.0, 1.999), constant(1.0));
        assert_eq!(step(1.0, 3.0, 2.0, 2.0), constant(3.0));
    }

    #[test]
    fn a_sine_has_its_analytic_derivatives() {
        // 0.5·sin(2t + 0.3) + 1 at t = 0.7: value, 0.5·2·cos, −0.5·4·sin. Same operations in
        // another order: within a few ulp (1e-15 on values of order 1).
        let (a, w, p, o, t) = (0.5, 2.0, 0.3, 1.0, 0.7);
        let x = sine(a, w, p, o, t);
        let arg: f64 = w * t + p;
        assert!((x.value - (o + a * arg.sin())).abs() < 1e-15);
        assert!((x.rate - a * w * arg.cos()).abs() < 1e-15);
        assert!((x.accel + a * w * w * arg.sin()).abs() < 1e-15);
    }

    #[test]
    fn a_table_interpolates_and_holds() {
        let (ts, v) = ([0.0, 1.0, 3.0], [0.0, 2.0, 1.0]);
        assert_eq!(table(&ts, &v, -1.0), constant(0.0));
        assert_eq!(table(&ts, &v, 5.0), constant(1.0));
        // Halfway along the second segment: 2 + (−0.5)·1 = 1.5, slope −0.5; exact in binary.
        assert_eq!(
            table(&ts, &v, 2.0),
            Sample {
                value: 1.5,
                rate: -0.5,
                accel: 0.0
            }
        );
        // On a sample time the segment after it applies (its slope).
        assert_eq!(table(&ts, &v, 1.0).rate, -0.5);
    }
}
