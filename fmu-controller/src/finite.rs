//! The finiteness checks of the controller FMU's step: every output, the attitude reference
//! and the state the next step starts from must be finite, or the step is refused with the
//! group named.

use fmi2_export::finite::FiniteCheck;
use ftsta_control::{ControllerOutputs, ControllerState};

pub(crate) use fmi2_export::finite::all_finite;

/// The groups a step's results are checked in, with the names a refusal gives them, in the
/// order it looks for the first non-finite one.
#[inline(always)]
fn groups<'a>(o: &'a ControllerOutputs, s: &'a ControllerState) -> [(&'static str, &'a [f64]); 7] {
    [
        ("omega_cmd", &o.omega_cmd),
        ("u", &o.u),
        ("s", &o.s),
        ("k_est", &o.k_est),
        ("super-twisting integrals", &s.sta_integral),
        ("effectiveness estimate", &s.estimator.k_hat),
        ("last rotor command", &s.last_omega_cmd),
    ]
}

/// Err naming the first output group (or the state, or the attitude reference) that is not
/// finite; `attitude_reference` may be empty (nothing of it to check).
#[inline]
pub(crate) fn non_finite_refusal(
    o: &ControllerOutputs,
    s: &ControllerState,
    attitude_reference: &[f64],
) -> Result<(), String> {
    // Every step passes here: one pass over all groups, the search by group only to name one.
    let mut check = FiniteCheck::new();
    for (_, group) in groups(o, s) {
        check.add(group);
    }
    check.add(attitude_reference);
    if check.all_finite() {
        Ok(())
    } else {
        name_non_finite(o, s, attitude_reference)
    }
}

/// The refusal of [`non_finite_refusal`], out of the step's way.
#[cold]
#[inline(never)]
fn name_non_finite(
    o: &ControllerOutputs,
    s: &ControllerState,
    attitude_reference: &[f64],
) -> Result<(), String> {
    if let Some((name, v)) = groups(o, s).into_iter().find(|(_, v)| !all_finite(v)) {
        return Err(format!(
            "these inputs give a non-finite {name} ({v:?}): they are outside the controller's \
             numeric range; outputs and internal state are left as they were"
        ));
    }
    if !all_finite(attitude_reference) {
        return Err(format!(
            "these inputs give a non-finite attitude reference ({attitude_reference:?}): they are \
             outside the controller's numeric range; outputs and internal state are left as they \
             were"
        ));
    }
    Ok(())
}
