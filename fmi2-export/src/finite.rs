//! The finiteness test of values on a per-step path (the setters' range check of blocks that
//! allow any finite value, a model's check of its step results), cheaper than a test per value.
//!
//! `v * 0.0` is ±0 for a finite `v` and NaN for ±inf or NaN, and a sum of ±0 terms is ±0 (it
//! cannot overflow) while one NaN term makes it NaN. So values are all finite exactly when the
//! sum of their products with zero is zero. The sum is kept in four independent lanes, two
//! SIMD registers (SSE2 intrinsics on x86-64, plain Rust elsewhere): one multiply and one add per two values, no
//! compare or mask per value, no dependency chain longer than a quarter of the values.

/// Accumulates [`FiniteCheck::add`]ed values; [`FiniteCheck::all_finite`] says whether every
/// one of them was finite.
#[derive(Debug, Clone, Copy)]
pub struct FiniteCheck {
    /// The sums of whole pairs of values: lanes 0, 1 and 2, 3 each one SIMD register.
    lanes: [f64; 4],
    /// The sum of the values left over by pairs.
    odd: f64,
}

impl Default for FiniteCheck {
    fn default() -> Self {
        Self::new()
    }
}

impl FiniteCheck {
    /// No value yet (all finite).
    #[inline(always)]
    pub const fn new() -> Self {
        FiniteCheck {
            lanes: [0.0; 4],
            odd: 0.0,
        }
    }

    /// Takes `values` into the check.
    ///
    /// On x86_64 with SSE2 intrinsics (part of the architecture): left to itself the compiler
    /// vectorises the loop across chunks and shuffles every load into other lanes.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub fn add(&mut self, values: &[f64]) {
        use std::arch::x86_64::{
            _mm_add_pd, _mm_loadu_pd, _mm_mul_pd, _mm_setzero_pd, _mm_storeu_pd,
        };
        let chunks = values.chunks_exact(4);
        let rest = chunks.remainder();
        // SAFETY: SSE2 is part of x86_64; every load and store touches two values of `lanes`
        // or of one chunk (four values) or of `rest` (checked to hold two).
        unsafe {
            let zero = _mm_setzero_pd();
            let mut lo = _mm_loadu_pd(self.lanes.as_ptr());
            let mut hi = _mm_loadu_pd(self.lanes.as_ptr().add(2));
            for c in chunks {
                lo = _mm_add_pd(lo, _mm_mul_pd(_mm_loadu_pd(c.as_ptr()), zero));
                hi = _mm_add_pd(hi, _mm_mul_pd(_mm_loadu_pd(c.as_ptr().add(2)), zero));
            }
            if rest.len() >= 2 {
                lo = _mm_add_pd(lo, _mm_mul_pd(_mm_loadu_pd(rest.as_ptr()), zero));
            }
            _mm_storeu_pd(self.lanes.as_mut_ptr(), lo);
            _mm_storeu_pd(self.lanes.as_mut_ptr().add(2), hi);
        }
        if rest.len() % 2 == 1 {
            self.odd += rest[rest.len() - 1] * 0.0;
        }
    }

    /// Takes `values` into the check.
    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    pub fn add(&mut self, values: &[f64]) {
        let chunks = values.chunks_exact(4);
        let rest = chunks.remainder();
        for c in chunks {
            for (lane, &v) in self.lanes.iter_mut().zip(c) {
                *lane += v * 0.0;
            }
        }
        for &v in rest {
            self.odd += v * 0.0;
        }
    }

    /// Whether every value taken was finite.
    #[inline(always)]
    pub fn all_finite(self) -> bool {
        let [a, b, c, d] = self.lanes;
        (a + c) + (b + d) + self.odd == 0.0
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
