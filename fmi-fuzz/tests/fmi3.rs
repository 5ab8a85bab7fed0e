//! FMI 3.0 Co-Simulation: the committed corpus (`corpus/<id>-fmi3/*.json`) replayed on each of
//! the three FMI 3.0 FMUs (`target/fmu/<id>-fmi3.fmu`), and a bounded proptest campaign of
//! random sequences, each batch in a child `fmi-fuzz-run --fmi3` (crash and hang caught) and
//! checked against `fmi_fuzz::fmi3::oracle` (the FMI 3.0 CS state machine). Case count:
//! `FMI_FUZZ_CASES` (default 64 per FMU), batch `FMI_FUZZ_BATCH`, seed `FMI_FUZZ_SEED`.

mod common;

use std::path::{Path, PathBuf};

use fmi_fuzz::fmi3::exec::{fmu3_path_of, Fmu3};
use fmi_fuzz::fmi3::gen::sequence3;
use fmi_fuzz::fmi3::oracle::Oracle3;
use fmi_fuzz::fmi3::Sequence3;
use fmi_fuzz::fmu::MODEL_IDENTIFIERS;
use fmi_fuzz::gen::Names;
use fmi_fuzz::oracle::Summary;

/// The FMI 3.0 FMU `model_identifier`, unpacked for this test alone: dropped (and its
/// temporary directory removed) when the test ends, which a process-wide static never is.
fn fmu3_of(model_identifier: &str) -> Fmu3 {
    assert!(
        MODEL_IDENTIFIERS.contains(&model_identifier),
        "no FMU `{model_identifier}` in this workspace"
    );
    Fmu3::open(&fmu3_path_of(model_identifier)).unwrap_or_else(|e| {
        panic!("{e} (build it with `cargo xtask fmu --test-build --host-only`)")
    })
}

/// Runs `seqs` in one child process and checks each against the FMI 3.0 oracle.
fn run_and_check3(fmu: &Fmu3, seqs: &[Sequence3]) -> Result<Summary, (usize, String)> {
    let input = serde_json::to_vec(seqs).expect("sequences serialize");
    let records =
        common::run_child_with(&["--fmi3"], &fmu.dir, input).map_err(|e| (usize::MAX, e))?;
    let mut total = Summary::default();
    for (k, seq) in seqs.iter().enumerate() {
        let mine: Vec<_> = records.iter().filter(|r| r.seq == k).cloned().collect();
        total.absorb(Oracle3::check(&fmu.md, seq, &mine).map_err(|e| (k, e))?);
    }
    Ok(total)
}

fn corpus3(model_identifier: &str) -> Vec<Sequence3> {
    let dir: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("corpus")
        .join(format!("{model_identifier}-fmi3"));
    let seqs: Vec<Sequence3> = common::json_files_in(&dir)
        .into_iter()
        .map(|(p, mut s): (_, Sequence3)| {
            if s.name.is_empty() {
                s.name = p.display().to_string();
            }
            s.check().unwrap_or_else(|e| panic!("{e}"));
            s
        })
        .collect();
    seqs
}

fn replay(model_identifier: &str) {
    let fmu = &fmu3_of(model_identifier);
    let seqs = corpus3(model_identifier);
    assert!(seqs.len() >= 4, "only {} corpus files", seqs.len());
    let s = run_and_check3(fmu, &seqs).unwrap_or_else(|(k, e)| {
        let name = seqs.get(k).map_or("(batch)", |s| s.name.as_str());
        panic!("{model_identifier} FMI 3 corpus `{name}`: {e}")
    });
    let missing: Vec<&str> = REQUIRED_FUNCTIONS
        .iter()
        .chain(REQUIRED_KINDS)
        .copied()
        .filter(|k| !s.functions.contains(*k) && !s.kinds.contains(k))
        .collect();
    assert!(
        missing.is_empty(),
        "{model_identifier} FMI 3 corpus lacks {missing:?}"
    );
    println!(
        "corpus {model_identifier}-fmi3: {} sequences, {}",
        seqs.len(),
        s.describe()
    );
}

/// What every FMU's corpus must exercise (as the oracle classifies the calls).
const REQUIRED_KINDS: &[&str] = &[
    "illegal-order",
    "null-instance",
    "wrong-token",
    "unknown-or-mistyped-vr",
    "set-not-settable",
    "nan",
    "out-of-range",
    "non-positive-or-non-finite-step",
    "wrong-communication-point",
    "step-past-stop-time",
    "step-end-overflow",
    "rounded-communication-point",
    "bad-experiment-times",
    "null-fmu-state",
    "damaged-frame",
    "damaged-model-data",
    "empty-blob",
    "reset",
];

/// The functions every FMU's corpus must call.
const REQUIRED_FUNCTIONS: &[&str] = &[
    "fmi3GetVersion",
    "fmi3InstantiateCoSimulation",
    "fmi3FreeInstance",
    "fmi3SetDebugLogging",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterStepMode",
    "fmi3DoStep",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat64",
    "fmi3SetFloat64",
    "fmi3GetInt32",
    "fmi3SetInt32",
    "fmi3GetBoolean",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
];

#[test]
fn fmi3_corpus_replays_cleanly_on_the_controller() {
    replay("FtStaController");
}

#[test]
fn fmi3_corpus_replays_cleanly_on_the_plant() {
    replay("QuadrotorPlant");
}

#[test]
fn fmi3_corpus_replays_cleanly_on_the_reference() {
    replay("Reference");
}

fn fuzz3(model_identifier: &str) {
    let fmu = &fmu3_of(model_identifier);
    let names = Names::of(&fmu.md);
    let label = format!("{model_identifier}-fmi3");
    common::campaign(&label, 64, sequence3(&names), |seqs: &[Sequence3]| {
        run_and_check3(fmu, seqs)
    });
}

#[test]
fn random_call_sequences_obey_the_fmi3_state_machine() {
    fuzz3("FtStaController");
}

#[test]
fn random_call_sequences_obey_the_fmi3_state_machine_plant() {
    fuzz3("QuadrotorPlant");
}

#[test]
fn random_call_sequences_obey_the_fmi3_state_machine_reference() {
    fuzz3("Reference");
}
