//! Property test: random FMI call sequences against the real `.so` in child processes.
//!
//! Properties (checked by `fmi_fuzz::oracle` against FMI 2.0.4 §4.2.4): no crash, no hang
//! (timeout per child), every status one the standard allows for that call in that state,
//! Reals read with fmi2OK finite, fmi2FreeInstance always returns (each sequence ends with
//! every instance freed and the runner reports the end). A failure shrinks to a minimal
//! sequence printed as corpus JSON. Case count: `FMI_FUZZ_CASES` (default 64), sequences per
//! case: up to `FMI_FUZZ_BATCH` (default 6), seed: `FMI_FUZZ_SEED`.

mod common;

use fmi_fuzz::calls::Sequence;
use fmi_fuzz::gen::{sequence, Names};

#[test]
fn random_call_sequences_obey_the_fmi2_state_machine() {
    fuzz("FtStaController", 64);
}

/// The plant and the reference get half the controller's cases by default: the generator and
/// the oracle are the same (driven by each model description), and the three tests together
/// must stay within a few seconds.
#[test]
fn random_call_sequences_obey_the_fmi2_state_machine_plant() {
    fuzz("QuadrotorPlant", 32);
}

#[test]
fn random_call_sequences_obey_the_fmi2_state_machine_reference() {
    fuzz("Reference", 32);
}

/// `default_cases` proptest cases (`FMI_FUZZ_CASES` overrides) against the FMU `model_identifier`.
fn fuzz(model_identifier: &str, default_cases: u64) {
    let fmu = common::fmu_of(model_identifier);
    let names = Names::of(&fmu.md);
    common::campaign(
        model_identifier,
        default_cases,
        sequence(&names),
        |seqs: &[Sequence]| common::run_and_check_on(fmu, seqs),
    );
}
