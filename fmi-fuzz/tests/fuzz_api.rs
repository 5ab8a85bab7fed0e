//! Property test: random FMI call sequences against the real `.so` in child processes.
//!
//! Properties (checked by `fmi_fuzz::oracle` against FMI 2.0.4 §4.2.4): no crash, no hang
//! (timeout per child), every status one the standard allows for that call in that state,
//! Reals read with fmi2OK finite, fmi2FreeInstance always returns (each sequence ends with
//! every instance freed and the runner reports the end). A failure shrinks to a minimal
//! sequence printed as corpus JSON. Case count: `FMI_FUZZ_CASES` (default 64), sequences per
//! case: up to `FMI_FUZZ_BATCH` (default 6), seed: `FMI_FUZZ_SEED`.

mod common;

use std::cell::RefCell;

use fmi_fuzz::calls::Sequence;
use fmi_fuzz::gen::{sequence, Names};
use fmi_fuzz::oracle::Summary;
use proptest::collection::vec;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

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
    let cases = common::env_number("FMI_FUZZ_CASES", default_cases) as u32;
    let batch = common::env_number("FMI_FUZZ_BATCH", 6).max(1) as usize;
    let seed = common::env_number("FMI_FUZZ_SEED", 0x6d69_2066_757a_7a31);
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 2048,
        ..Config::default()
    };
    let mut seed_bytes = [0u8; 32];
    seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let mut runner = TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes),
    );
    let names = Names::of(&fmu.md);
    let totals = RefCell::new((0usize, Summary::default()));
    let result = runner.run(&vec(sequence(&names), 1..=batch), |seqs: Vec<Sequence>| {
        match common::run_and_check_on(fmu, &seqs) {
            Ok(s) => {
                let mut t = totals.borrow_mut();
                t.0 += seqs.len();
                t.1.calls += s.calls;
                for i in 0..6 {
                    t.1.statuses[i] += s.statuses[i];
                }
                t.1.kinds.extend(s.kinds);
                t.1.functions.extend(s.functions);
                Ok(())
            }
            Err((k, why)) => {
                // A crash or hang cannot be pinned on one sequence: show the whole batch.
                let culprit: Vec<&Sequence> = if k < seqs.len() {
                    vec![&seqs[k]]
                } else {
                    seqs.iter().collect()
                };
                let json = serde_json::to_string_pretty(&culprit).expect("serializes");
                Err(TestCaseError::fail(format!(
                    "{why}\nreproducer (save as fmi-fuzz/corpus/<name>.json and replay with \
                     `fmi-fuzz-run FILE`):\n{json}"
                )))
            }
        }
    });
    let (sequences, s) = totals.into_inner();
    println!(
        "fuzz {model_identifier}: {cases} cases, {sequences} sequences, {} calls; statuses OK {} / Warning {} / \
         Discard {} / Error {} / Fatal {}; {} of 34 functions; kinds: {}",
        s.calls,
        s.statuses[0],
        s.statuses[1],
        s.statuses[2],
        s.statuses[3],
        s.statuses[4],
        s.functions.iter().filter(|f| f.starts_with("fmi2")).count(),
        s.kinds.iter().copied().collect::<Vec<_>>().join(", ")
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}
