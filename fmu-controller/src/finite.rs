//! The finiteness checks of the controller FMU's step: every output and the state the next step
//! starts from must be finite, or the step is refused with the group named.

use ftsta_control::{ControllerOutputs, ControllerState};

/// Whether every value is finite, without a branch per value (this runs on every step) and
/// without a chain of dependent float operations: each value's test stands alone, combined
/// with integer ANDs.
pub(crate) fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(true, |ok, v| ok & v.is_finite())
}

/// [`all_finite`] for a fixed size, so the loop unrolls.
fn finite<const N: usize>(values: &[f64; N]) -> bool {
    values.iter().fold(true, |ok, v| ok & v.is_finite())
}

/// Err naming the first output group (or the state) that is not finite.
#[inline]
pub(crate) fn non_finite_refusal(o: &ControllerOutputs, s: &ControllerState) -> Result<(), String> {
    // Every step passes here: one unrolled pass, the search by group only to name one.
    let ok = finite(&o.omega_cmd)
        & finite(&o.u)
        & finite(&o.s)
        & finite(&o.k_est)
        & finite(&s.sta_integral)
        & finite(&s.estimator.k_hat)
        & finite(&s.last_omega_cmd);
    if ok {
        Ok(())
    } else {
        name_non_finite(o, s)
    }
}

/// The refusal of [`non_finite_refusal`], out of the step's way.
#[cold]
#[inline(never)]
fn name_non_finite(o: &ControllerOutputs, s: &ControllerState) -> Result<(), String> {
    let groups: [(&str, &[f64]); 7] = [
        ("omega_cmd", &o.omega_cmd),
        ("u", &o.u),
        ("s", &o.s),
        ("k_est", &o.k_est),
        ("super-twisting integrals", &s.sta_integral),
        ("effectiveness estimate", &s.estimator.k_hat),
        ("last rotor command", &s.last_omega_cmd),
    ];
    match groups.iter().find(|(_, v)| !all_finite(v)) {
        None => Ok(()),
        Some((name, v)) => Err(format!(
            "these inputs give a non-finite {name} ({v:?}): they are outside the controller's \
             numeric range; outputs and internal state are left as they were"
        )),
    }
}
