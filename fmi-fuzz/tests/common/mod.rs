//! Shared by the tests: the FMU (unpacked once per test binary) and the child-process runner.

#![allow(dead_code)]

pub mod drive;

use std::io::{Read, Write};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::Duration;

use fmi_fuzz::calls::{Record, Sequence};
use fmi_fuzz::fmu::Fmu;
use fmi_fuzz::oracle::{Oracle, Summary};
use wait_timeout::ChildExt;

/// The FMU at `$FTSTA_FMU` or `target/fmu/FtStaController.fmu`, unpacked and loaded once.
pub fn fmu() -> &'static Fmu {
    fmu_of("FtStaController")
}

/// One of the workspace's FMUs by model identifier (`fmi_fuzz::fmu::MODEL_IDENTIFIERS`),
/// unpacked and loaded once.
pub fn fmu_of(model_identifier: &str) -> &'static Fmu {
    static FMUS: [OnceLock<Fmu>; 3] = [OnceLock::new(), OnceLock::new(), OnceLock::new()];
    let k = fmi_fuzz::fmu::MODEL_IDENTIFIERS
        .iter()
        .position(|m| *m == model_identifier)
        .unwrap_or_else(|| panic!("no FMU `{model_identifier}` in this workspace"));
    FMUS[k].get_or_init(|| {
        let dir = unpacked_once(&fmi_fuzz::fmu::fmu_path_of(model_identifier));
        match Fmu::open(&dir) {
            Ok(f) => f,
            Err(e) => panic!("{e}"),
        }
    })
}

/// The archive unpacked under cargo's tmp dir for tests, in a folder named by its size and
/// modification time, shared by every test process that opens the same build. A static is
/// never dropped, so a temporary directory held by one would outlive every run: each test
/// binary left a copy of the FMU in /tmp. Unpacked beside and renamed into place, so that
/// processes running in parallel never see a half-written folder.
fn unpacked_once(archive: &std::path::Path) -> std::path::PathBuf {
    let meta = std::fs::metadata(archive).unwrap_or_else(|e| {
        panic!(
            "cannot read {}: {e}. Run `cargo xtask fmu` first (or set FTSTA_FMU)",
            archive.display()
        )
    });
    let modified = meta
        .modified()
        .ok()
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .map_or(0, |d| d.as_nanos());
    let stem = archive
        .file_stem()
        .map_or_else(|| "fmu".to_string(), |s| s.to_string_lossy().into_owned());
    let root = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fmi-fuzz-unpacked");
    let dir = root.join(format!("{stem}-{}-{modified}", meta.len()));
    if dir.join("modelDescription.xml").is_file() {
        return dir;
    }
    std::fs::create_dir_all(&root).expect("cannot create the unpack folder");
    let staging = tempfile::Builder::new()
        .prefix(".unpacking-")
        .tempdir_in(&root)
        .expect("cannot create a staging folder");
    if let Err(e) = fmi_fuzz::fmu::unpack(archive, staging.path()) {
        panic!("{e}");
    }
    let staged = staging.keep();
    // Another process may have put the same build in place first: theirs is as good.
    if std::fs::rename(&staged, &dir).is_err() {
        let _ = std::fs::remove_dir_all(&staged);
    }
    dir
}

/// Timeout of one child process, s (`FMI_FUZZ_TIMEOUT`, default 20: a batch takes well under
/// a second; the margin is for a loaded machine and debug builds).
pub fn timeout() -> Duration {
    let s = std::env::var("FMI_FUZZ_TIMEOUT")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .unwrap_or(20.0);
    Duration::from_secs_f64(s)
}

/// Runs `sequences` in one child `fmi-fuzz-run`; Err says how it crashed or hung, with the
/// last call it reported.
pub fn run_child(sequences: &[Sequence]) -> Result<Vec<Record>, String> {
    run_child_on(fmu(), sequences)
}

/// [`run_child`] against `fmu`.
pub fn run_child_on(fmu: &Fmu, sequences: &[Sequence]) -> Result<Vec<Record>, String> {
    let input = serde_json::to_vec(sequences).expect("sequences serialize");
    run_child_with(&[], &fmu.dir, input)
}

/// Runs `fmi-fuzz-run <args> --fmu <fmu_dir>` in a child process on `input` (JSON sequences
/// of either version) and parses its records; Err says how it crashed or hung.
pub fn run_child_with(
    args: &[&str],
    fmu_dir: &std::path::Path,
    input: Vec<u8>,
) -> Result<Vec<Record>, String> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fmi-fuzz-run"))
        .args(args)
        .arg("--fmu")
        .arg(fmu_dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start fmi-fuzz-run: {e}"))?;
    let mut stdin = child.stdin.take().expect("piped");
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&input);
    });
    let mut stdout = child.stdout.take().expect("piped");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let mut stderr = child.stderr.take().expect("piped");
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let status = match child.wait_timeout(timeout()).map_err(|e| e.to_string())? {
        Some(s) => s,
        None => {
            let _ = child.kill();
            let _ = child.wait();
            let out = reader.join().unwrap_or_default();
            return Err(format!(
                "HANG: no exit within {:?}; last call reported: {}",
                timeout(),
                out.lines().last().unwrap_or("(none)")
            ));
        }
    };
    let _ = writer.join();
    let out = reader.join().unwrap_or_default();
    let err = err_reader.join().unwrap_or_default();
    if !status.success() {
        return Err(format!(
            "CRASH: fmi-fuzz-run exited with {status}; last call reported: {}; stderr: {}",
            out.lines().last().unwrap_or("(none)"),
            err.trim()
        ));
    }
    out.lines()
        .map(|l| serde_json::from_str(l).map_err(|e| format!("bad record `{l}`: {e}")))
        .collect()
}

/// The whole number in the environment variable `name`, `default` when it is unset; panics
/// naming the variable when it is not one.
pub fn env_number(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .map(|v| {
            v.parse()
                .unwrap_or_else(|_| panic!("{name} = `{v}` is not a whole number"))
        })
        .unwrap_or(default)
}

/// Runs `sequences` in a child process against `fmu` and checks each against the oracle (the
/// FMU's model description drives it) and merges their summaries; the error names the
/// sequence that failed.
pub fn run_and_check_on(fmu: &Fmu, sequences: &[Sequence]) -> Result<Summary, (usize, String)> {
    let records = run_child_on(fmu, sequences).map_err(|e| (usize::MAX, e))?;
    let mut total = Summary::default();
    for (k, seq) in sequences.iter().enumerate() {
        let mine: Vec<Record> = records.iter().filter(|r| r.seq == k).cloned().collect();
        total.absorb(Oracle::check(&fmu.md, seq, &mine).map_err(|e| (k, e))?);
    }
    Ok(total)
}

/// The JSON files of `dir`, in name order, each parsed as an `S` (none if `dir` does not
/// exist); panics naming the file that does not parse.
pub fn json_files_in<S: serde::de::DeserializeOwned>(
    dir: &std::path::Path,
) -> Vec<(std::path::PathBuf, S)> {
    if !dir.is_dir() {
        return Vec::new();
    }
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).expect("readable");
            let s = serde_json::from_str(&text)
                .unwrap_or_else(|e| panic!("{}: not a sequence: {e}", p.display()));
            (p, s)
        })
        .collect()
}

/// A proptest campaign: `FMI_FUZZ_CASES` cases (default `default_cases`) of up to
/// `FMI_FUZZ_BATCH` (default 6) sequences from `sequence`, seeded by `FMI_FUZZ_SEED`, each
/// batch checked by `check` (a child process and an oracle); prints the totals under `label`
/// and panics with the shrunk reproducer (corpus JSON) on a failure.
pub fn campaign<S, G>(
    label: &str,
    default_cases: u64,
    sequence: G,
    check: impl Fn(&[S]) -> Result<Summary, (usize, String)>,
) where
    S: serde::Serialize + std::fmt::Debug + Clone,
    G: proptest::strategy::Strategy<Value = S>,
{
    use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
    let cases = env_number("FMI_FUZZ_CASES", default_cases) as u32;
    let batch = env_number("FMI_FUZZ_BATCH", 6).max(1) as usize;
    let seed = env_number("FMI_FUZZ_SEED", 0x6d69_2066_757a_7a31);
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
    let totals = std::cell::RefCell::new((0usize, Summary::default()));
    let strategy = proptest::collection::vec(sequence, 1..=batch);
    let result = runner.run(&strategy, |seqs: Vec<S>| match check(&seqs) {
        Ok(s) => {
            let mut t = totals.borrow_mut();
            t.0 += seqs.len();
            t.1.absorb(s);
            Ok(())
        }
        Err((k, why)) => {
            // A crash or hang cannot be pinned on one sequence: show the whole batch.
            let culprit: Vec<&S> = if k < seqs.len() {
                vec![&seqs[k]]
            } else {
                seqs.iter().collect()
            };
            let json = serde_json::to_string_pretty(&culprit).expect("serializes");
            Err(TestCaseError::fail(format!(
                "{why}\nreproducer (save under fmi-fuzz/corpus/ and replay with \
                 `fmi-fuzz-run FILE`):\n{json}"
            )))
        }
    });
    let (sequences, s) = totals.into_inner();
    println!(
        "fuzz {label}: {cases} cases, {sequences} sequences, {}",
        s.describe()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}
