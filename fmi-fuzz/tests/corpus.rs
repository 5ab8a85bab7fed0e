//! The fixed corpus (`corpus/*.json`) replayed in one child process and checked against the
//! oracle; it must call all 34 functions and cover every kind of bad input listed below.
//! (`cargo xtask test` replays the same files under valgrind memcheck.)

mod common;

use std::path::Path;

use fmi_fuzz::calls::{Rename, Sequence, FUNCTIONS};

/// Bad-input and abuse kinds the corpus must contain (as the oracle classifies the calls).
const REQUIRED_KINDS: &[&str] = &[
    "nan",
    "inf",
    "huge",
    "denormal",
    "out-of-range",
    "unknown-vr",
    "wrong-type-vr",
    "set-output",
    "set-fixed-after-init",
    "null-array",
    "null-component",
    "null-pointer",
    "null-fmu-state",
    "illegal-order",
    "non-positive-or-non-finite-step",
    "wrong-communication-point",
    "bad-experiment-times",
    "truncated-blob",
    "corrupted-blob",
    "padded-blob",
    "empty-blob",
    "random-blob",
    "short-buffer",
    "wrong-guid",
    "wrong-fmu-type",
    "null-callbacks",
    "no-logger",
    "no-memory-callbacks",
    "empty-instance-name",
    "unknown-log-category",
    "bad-status-kind",
    "unsupported-function",
    "cross-instance-state",
    "interleaved-instances",
    "reset",
    "free-null-instance",
    "step-past-stop-time",
    "step-end-overflow",
    "bad-tolerance",
    "crafted-blob",
    "crafted-model-value",
];

fn corpus_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus")
}

/// The sequences of `dir/*.json`, in file order (none if `dir` does not exist).
fn sequences_in(dir: &Path) -> Vec<Sequence> {
    common::json_files_in(dir)
        .into_iter()
        .map(|(_, s): (_, Sequence)| {
            s.check().unwrap_or_else(|e| panic!("{e}"));
            s
        })
        .collect()
}

/// The generic corpus (FtStaController's names).
fn corpus() -> Vec<Sequence> {
    sequences_in(&corpus_dir())
}

/// The corpus for another FMU: the generic one renamed by `corpus/rename/<id>.json`, then that
/// FMU's own sequences in `corpus/<id>/` (what `cargo xtask test` replays under valgrind).
fn corpus_for(model_identifier: &str) -> Vec<Sequence> {
    let dir = corpus_dir();
    let rename = Rename::load(&dir.join("rename").join(format!("{model_identifier}.json")))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut seqs: Vec<Sequence> = corpus().iter().map(|s| rename.apply(s)).collect();
    seqs.extend(sequences_in(&dir.join(model_identifier)));
    seqs
}

#[test]
fn corpus_replays_cleanly_and_covers_the_api_and_the_bad_inputs() {
    let seqs = corpus();
    // A few dozen sequences: fewer means files went missing.
    assert!(seqs.len() >= 30, "only {} corpus files", seqs.len());
    replay_and_check_coverage("FtStaController", &seqs, REQUIRED_KINDS);
}

/// Replays `seqs` on the FMU `model_identifier` against the oracle, checks that they call all
/// 34 functions and contain every kind of `required_kinds`, and prints what they covered.
fn replay_and_check_coverage(model_identifier: &str, seqs: &[Sequence], required_kinds: &[&str]) {
    let fmu = common::fmu_of(model_identifier);
    let summary = common::run_and_check_on(fmu, seqs).unwrap_or_else(|(k, e)| {
        let name = seqs.get(k).map_or("(batch)", |s| s.name.as_str());
        panic!("{model_identifier} corpus `{name}`: {e}")
    });
    let missing_fns: Vec<&str> = FUNCTIONS
        .iter()
        .copied()
        .filter(|f| !summary.functions.contains(*f))
        .collect();
    assert!(
        missing_fns.is_empty(),
        "{model_identifier} corpus never calls {missing_fns:?}"
    );
    let missing_kinds: Vec<&str> = required_kinds
        .iter()
        .copied()
        .filter(|k| !summary.kinds.contains(k))
        .collect();
    assert!(
        missing_kinds.is_empty(),
        "{model_identifier} corpus lacks {missing_kinds:?}"
    );
    println!(
        "corpus {model_identifier}: {} sequences, {} calls; statuses OK {} / Warning {} / \
         Discard {} / Error {} / Fatal {}; {} of 34 functions; {} bad-input kinds: {}",
        seqs.len(),
        summary.calls,
        summary.statuses[0],
        summary.statuses[1],
        summary.statuses[2],
        summary.statuses[3],
        summary.statuses[4],
        FUNCTIONS.len() - missing_fns.len(),
        summary.kinds.len(),
        summary.kinds.iter().copied().collect::<Vec<_>>().join(", ")
    );
}

/// The bad-input and abuse kinds the plant's and the reference's corpus must contain: those of
/// the controller's list that their variables allow (neither has a tunable parameter, the
/// reference has no input).
const REQUIRED_KINDS_OTHERS: &[&str] = &[
    "nan",
    "inf",
    "out-of-range",
    "unknown-vr",
    "wrong-type-vr",
    "set-output",
    "set-fixed-after-init",
    "null-array",
    "null-component",
    "null-pointer",
    "null-fmu-state",
    "illegal-order",
    "non-positive-or-non-finite-step",
    "wrong-communication-point",
    "truncated-blob",
    "corrupted-blob",
    "padded-blob",
    "empty-blob",
    "random-blob",
    "crafted-blob",
    "damaged-model-data",
    "crafted-model-value",
    "short-buffer",
    "cross-instance-state",
    "wrong-guid",
    "null-callbacks",
    "no-memory-callbacks",
    "reset",
    "step-past-stop-time",
];

fn replay_other(model_identifier: &str) {
    let seqs = corpus_for(model_identifier);
    replay_and_check_coverage(model_identifier, &seqs, REQUIRED_KINDS_OTHERS);
}

#[test]
fn corpus_replays_cleanly_on_the_plant() {
    replay_other("QuadrotorPlant");
}

#[test]
fn corpus_replays_cleanly_on_the_reference() {
    replay_other("Reference");
}
