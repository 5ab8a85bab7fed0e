//! The finiteness test of values on a per-step path (the setters' range check of blocks that
//! allow any finite value, a model's check of its step results), cheaper than a test per value.
//!
//! `v * 0.0` is ±0 for a finite `v` and NaN for ±inf or NaN, and a sum of ±0 terms is ±0 (it
//! cannot overflow) while one NaN term makes it NaN. So values are all finite exactly when the
//! sum of their products with zero is zero. The sum is kept in four independent lanes, which
//! the compiler holds in two SIMD registers: one multiply and one add per two values, no
//! compare or mask per value, no dependency chain longer than a quarter of the values.

/// Accumulates [`FiniteCheck::add`]ed values; [`FiniteCheck::all_finite`] says whether every
/// one of them was finite.
#[derive(Debug, Clone, Copy)]
pub struct FiniteCheck([f64; 4]);

impl Default for FiniteCheck {
    fn default() -> Self {
        Self::new()
    }
}

impl FiniteCheck {
    /// No value yet (all finite).
    #[inline(always)]
    pub const fn new() -> Self {
        FiniteCheck([0.0; 4])
    }

    /// Takes `values` into the check.
    #[inline(always)]
    pub fn add(&mut self, values: &[f64]) {
        let chunks = values.chunks_exact(4);
        let rest = chunks.remainder();
        for c in chunks {
            for (lane, &v) in self.0.iter_mut().zip(c) {
                *lane += v * 0.0;
            }
        }
        for (lane, &v) in self.0.iter_mut().zip(rest) {
            *lane += v * 0.0;
        }
    }

    /// Whether every value taken was finite.
    #[inline(always)]
    pub fn all_finite(self) -> bool {
        let [a, b, c, d] = self.0;
        (a + b) + (c + d) == 0.0
    }
}

/// Whether every value of `values` is finite (see the module documentation).
#[inline(always)]
pub fn all_finite(values: &[f64]) -> bool {
    let mut check = FiniteCheck::new();
    check.add(values);
    check.all_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against `f64::is_finite` value by value (the independent definition), for every
    /// position of one non-finite value among finite ones of all magnitudes, in arrays of
    /// every length up to 13 (whole chunks and every remainder).
    #[test]
    fn agrees_with_is_finite() {
        let finite = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
        ];
        for len in 0..=13 {
            let base: Vec<f64> = (0..len).map(|i| finite[i % finite.len()]).collect();
            assert!(all_finite(&base), "{base:?}");
            for at in 0..len {
                for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN] {
                    let mut v = base.clone();
                    v[at] = bad;
                    assert_eq!(all_finite(&v), v.iter().all(|x| x.is_finite()), "{v:?}");
                    assert!(!all_finite(&v), "{v:?}");
                }
            }
        }
    }

    /// Values added in several parts count together.
    #[test]
    fn parts_add_up() {
        let mut check = FiniteCheck::new();
        check.add(&[1.0, 2.0, 3.0]);
        check.add(&[f64::MAX; 2]);
        assert!(check.all_finite());
        check.add(&[0.0, f64::NAN]);
        assert!(!check.all_finite());
    }
}
