//! Angle wrapping, defined once for the controller's yaw error and the host's error measures.

use std::f64::consts::{PI, TAU};

/// Wraps an angle (or an angle difference), rad, to (−π, π].
///
/// Used on the yaw tracking error so a reference and a measurement that differ by whole turns
/// give the short way round.
pub fn wrap_to_pi(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w == -PI {
        PI
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_the_half_open_interval() {
        // Multiples of π and small offsets: the arithmetic is exact to a few ulp of 2π.
        assert!((wrap_to_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert_eq!(wrap_to_pi(-PI), PI);
        assert!((wrap_to_pi(0.1 + TAU) - 0.1).abs() < 1e-12);
        assert!((wrap_to_pi(-0.1 - TAU) + 0.1).abs() < 1e-12);
        assert_eq!(wrap_to_pi(0.0), 0.0);
    }
}
