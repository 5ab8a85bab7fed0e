//! `cargo xtask test`: every test of the project, also on a fresh machine.
//!
//! In order: setup (Debian packages through apt-get when missing and running as root, else a
//! stop with the exact command; the Rust targets of the other platforms; the Python virtualenv
//! `.venv` from `tests/python/requirements.txt`, rebuilt when that file changes), with one
//! dev-profile build of every test and binary of the workspace, official-header checks on,
//! compiling meanwhile (it needs only libclang, installed first); `cargo xtask fmu --test-build
//! --host-only` (the FMUs and SSPs packaged from that build's libraries, so no second, release
//! build of every dependency), after which the other platforms' libraries compile in the
//! background while `cargo test` of the build, the C hosts of `tests/c` (built with gcc
//! against the FMI headers shipped in the fmi-sys crate's sources: the controller host, and the
//! closed loop of the three FMUs of PaperFault.ssp checked against the Rust host's
//! Gauss–Seidel master; run, then run again under valgrind memcheck), the fuzz corpus under
//! valgrind and the one-node Slurm cluster run; then the archives with every platform, pytest
//! on `tests/python`, and the C hosts cross-compiled on the Windows binaries under wine and the
//! aarch64 ones under qemu (`test_cross.rs`). Every suite runs even when an earlier one failed,
//! so one run shows
//! every failure; the last line is `N passed, N failed` over everything that ran.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::stage::{
    bin_dir, fmi2_headers, run_plain, run_tee, unpack, Background, ClosedLoopCase, Tally,
    OFFICIAL_HEADERS,
};

#[path = "test_slurm.rs"]
pub(crate) mod test_slurm;

/// Debian packages the tests need: libclang for bindgen in fmi-sys (feature `official-headers`: the FMU
/// itself never needs it), valgrind for the C host's memcheck, gcc to build that host.
const DEBIAN_PACKAGES: [(&str, &str); 1] = [("valgrind", "memcheck of the C host")];

/// The Debian packages the test build itself needs, installed before it starts.
const BUILD_PACKAGES: [(&str, &str); 2] = [
    (
        "libclang-dev",
        "bindgen in fmi-sys, feature official-headers",
    ),
    ("gcc", "linking, and building the C host"),
];

/// The file that records which requirements `.venv` was built from.
const VENV_STAMP: &str = ".venv/requirements.stamp";

/// What one suite gave.
struct SuiteResult {
    name: &'static str,
    tally: Tally,
    elapsed: Duration,
    note: String,
}

/// Runs the task; `args` are the arguments after `test`.
pub fn run(args: &[String]) -> Result<(), String> {
    if let Some(arg) = args.first() {
        return Err(format!(
            "unexpected argument `{arg}` (usage: cargo xtask test)"
        ));
    }
    let root = crate::root();
    let cargo = crate::cargo();
    let mut results = Vec::new();

    section("setup");
    let started = Instant::now();
    // Every dev-profile binary of the run comes from this one build of the whole workspace with
    // the official-header checks on: cargo resolves dependency features per set of selected
    // packages, so any other selection (`cargo run -p rapier-plant`, `-p fmi-fuzz`, a second
    // `cargo test` with the features) would compile nalgebra, rapier and their dependents again.
    // Later steps run the binaries it leaves in target/debug (FTSTA_BIN_DIR).
    let test_args = [
        "test",
        "--workspace",
        "--features",
        OFFICIAL_HEADERS,
        "--no-fail-fast",
    ];
    // The build needs only the packages of BUILD_PACKAGES; it compiles while the rest of the
    // setup (apt, rustup, pip: mostly waiting on downloads and dpkg) runs on the other core.
    let setup = debian_packages(&BUILD_PACKAGES).and_then(|()| {
        let mut args = test_args.to_vec();
        args.push("--no-run");
        Background::spawn(
            Command::new(&cargo).current_dir(&root).args(&args),
            crate::target_dir().join("xtask/test-build.log"),
        )
    });
    let (python, build) = match setup.and_then(|build| {
        let rest: Vec<(&str, &str)> = DEBIAN_PACKAGES
            .iter()
            .chain(&crate::test_cross::DEBIAN_PACKAGES)
            .copied()
            .collect();
        debian_packages(&rest)?;
        crate::cross::ensure_toolchains(&crate::cross::CROSS_PLATFORMS)?;
        // The Slurm stage's packages too, while the build runs (the stage itself says why when
        // the cluster cannot run here).
        test_slurm::install();
        Ok((virtualenv(&root)?, build))
    }) {
        Ok(r) => r,
        Err(e) => {
            // Nothing can run without the setup; still close with the line CI reads.
            println!("0 passed, 1 failed");
            return Err(format!("setup: {e}"));
        }
    };
    crate::report_stage("test", "setup", started.elapsed());

    section(
        "cargo test --workspace, official FMI headers (libclang): build (started with the setup)",
    );
    let built = suite(&mut results, "build", || {
        build.finish()?;
        let bin_dir = bin_dir();
        for bin in ["rapier-plant", "fmi-fuzz-run", "examples/open_loop"] {
            if !bin_dir.join(bin).is_file() {
                return Err(format!(
                    "the test build left no {}",
                    bin_dir.join(bin).display()
                ));
            }
        }
        Ok((
            Tally {
                passed: 1,
                ..Tally::default()
            },
            String::new(),
        ))
    });

    // The FMUs with this machine's binary first, for every stage but pytest (which checks the
    // distribution layout) and the cross one; the other platforms' libraries compile in the
    // background meanwhile, in a target dir of their own (crate::fmu::Build::cross_target_dir),
    // and the archives are written again with them before pytest.
    section("cargo xtask fmu --host-only, then the other platforms' libraries in the background");
    let mut cross_build = None;
    let fmu_built = built
        && suite(&mut results, "fmu", || {
            let built = build_fmu(&root, &cargo, &["--host-only"])?;
            cross_build = Some(Background::spawn(
                &mut crate::fmu::cross_command(crate::fmu::Build::Test),
                crate::target_dir().join("xtask/cross-build.log"),
            )?);
            Ok(built)
        });
    if !built {
        not_run(&mut results, "fmu", "the test build failed");
    }

    section("cargo test --workspace, official FMI headers (libclang)");
    suite(&mut results, "cargo test", || {
        cargo_test(&root, &cargo, &test_args)
    });

    let fmu_path = fmu_path();
    section("C host (tests/c)");
    if fmu_built {
        suite(&mut results, "c host", || c_host(&root, &cargo, &fmu_path));
        suite(&mut results, "c host fmi3", || {
            let (passed, failed) =
                crate::test_fmi3::c_host(&root, &fmi2_headers(&root, &cargo)?, unpack)?;
            Ok((
                Tally {
                    passed,
                    failed,
                    ..Tally::default()
                },
                String::new(),
            ))
        });
    } else {
        not_run(&mut results, "c host", "the FMU did not build");
    }

    // fmi-fuzz: the fixed fuzz corpus replayed under valgrind memcheck, one runner process per
    // FMU.
    section("fuzz corpus under valgrind (fmi-fuzz)");
    if fmu_built {
        suite(&mut results, "fuzz corpus", || {
            fuzz_corpus_valgrind(&root, &fmu_path)
        });
    } else {
        not_run(&mut results, "fuzz corpus", "the FMU did not build");
    }

    test_slurm::stage(&mut results, fmu_built, &fmu_path);

    section("the other platforms' libraries (background build), then cargo xtask fmu --test-build");
    let all_platforms = fmu_built
        && suite(&mut results, "fmu cross", || {
            cross_build
                .take()
                .ok_or("the background build of the other platforms did not start")?
                .finish()?;
            // Finds those libraries built (cargo only checks them) and writes every archive
            // with all its platforms, and the SSPs.
            build_fmu(&root, &cargo, &[])
        });
    if !fmu_built {
        not_run(&mut results, "fmu cross", "the FMU did not build");
    }

    section("pytest tests/python");
    if all_platforms {
        suite(&mut results, "pytest", || pytest(&root, &python, &cargo));
    } else {
        not_run(
            &mut results,
            "pytest",
            "the FMUs with every platform did not build",
        );
    }

    section("Windows x86-64 under wine, Linux aarch64 under qemu (tests/c)");
    if all_platforms {
        suite(&mut results, "cross", || {
            crate::test_cross::run(&root, &cargo)
        });
    } else {
        not_run(
            &mut results,
            "cross",
            "the FMUs with every platform did not build",
        );
    }

    section("summary");
    let mut total = Tally::default();
    for r in &results {
        println!(
            "  {:<12} {:>5} passed, {:>3} failed, {:>3} skipped {:>7.1} s  {}",
            r.name,
            r.tally.passed,
            r.tally.failed,
            r.tally.skipped,
            r.elapsed.as_secs_f64(),
            r.note
        );
        total.passed += r.tally.passed;
        total.failed += r.tally.failed;
        total.skipped += r.tally.skipped;
    }
    // The one closing line CI reads: alone on its line.
    if total.skipped > 0 {
        println!(
            "{} passed, {} failed, {} skipped",
            total.passed, total.failed, total.skipped
        );
    } else {
        println!("{} passed, {} failed", total.passed, total.failed);
    }
    if total.failed > 0 {
        Err(format!("{} failed", total.failed))
    } else if total.passed == 0 {
        Err("no test ran".into())
    } else {
        Ok(())
    }
}

/// The test build's `rapier-plant`.
fn test_build_host() -> Command {
    Command::new(bin_dir().join("rapier-plant"))
}

fn fmu_path() -> PathBuf {
    std::env::var_os("FTSTA_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| crate::target_dir().join("fmu/FtStaController.fmu"))
}

fn section(title: &str) {
    println!("\n==== xtask test: {title} ====");
}

/// Runs one suite, records it, and says whether it had no failure.
fn suite(
    results: &mut Vec<SuiteResult>,
    name: &'static str,
    body: impl FnOnce() -> Result<(Tally, String), String>,
) -> bool {
    let started = Instant::now();
    let (tally, note) = match body() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("xtask test: {name}: {e}");
            (
                Tally {
                    failed: 1,
                    ..Tally::default()
                },
                e,
            )
        }
    };
    let ok = tally.failed == 0;
    crate::report_stage("test", name, started.elapsed());
    results.push(SuiteResult {
        name,
        tally,
        elapsed: started.elapsed(),
        note,
    });
    ok
}

/// A suite that could not run counts as one failure, with the reason.
fn not_run(results: &mut Vec<SuiteResult>, name: &'static str, why: &str) {
    eprintln!("xtask test: {name} not run: {why}");
    results.push(SuiteResult {
        name,
        tally: Tally {
            failed: 1,
            ..Tally::default()
        },
        elapsed: Duration::ZERO,
        note: format!("not run: {why}"),
    });
}

// ------------------------------------------------------------------------------------------
// Setup

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false)
}

fn debian_package_installed(package: &str) -> bool {
    Command::new("dpkg-query")
        .args(["-W", "-f=${Status}", package])
        .output()
        .map(|o| o.status.success() && String::from_utf8_lossy(&o.stdout).contains("ok installed"))
        .unwrap_or(false)
}

fn apt_install(packages: &[&str]) -> Result<(), String> {
    let list = packages.join(" ");
    let command = format!("apt-get update && apt-get install -y {list}");
    if !is_root() {
        return Err(format!(
            "missing Debian packages: {list}. Run as root:\n    {command}\nthen `cargo xtask test` again"
        ));
    }
    println!("installing missing Debian packages: {list}");
    // One index update per run: the setup installs in two rounds (the build's packages first).
    static UPDATED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    if !UPDATED.swap(true, std::sync::atomic::Ordering::SeqCst) {
        run_plain(
            Command::new("apt-get")
                .arg("update")
                .env("DEBIAN_FRONTEND", "noninteractive"),
        )?;
    }
    run_plain(
        Command::new("apt-get")
            .args(["install", "-y", "--no-install-recommends"])
            .args(packages)
            .env("DEBIAN_FRONTEND", "noninteractive"),
    )
}

/// Installs those of `all` (package, why) that are missing.
fn debian_packages(all: &[(&str, &str)]) -> Result<(), String> {
    let missing: Vec<&str> = all
        .iter()
        .filter(|(p, _)| !debian_package_installed(p))
        .map(|(p, _)| *p)
        .collect();
    if missing.is_empty() {
        println!(
            "Debian packages present: {}",
            all.iter()
                .map(|(p, why)| format!("{p} ({why})"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        return Ok(());
    }
    apt_install(&missing)
}

/// The Python interpreter that builds the venv: $FTSTA_PYTHON, else python3.11, else python3.
fn base_python() -> String {
    if let Ok(p) = std::env::var("FTSTA_PYTHON") {
        return p;
    }
    if crate::cross::runs("python3.11") {
        "python3.11".into()
    } else {
        "python3".into()
    }
}

/// Makes `.venv` hold exactly tests/python/requirements.txt; returns its interpreter.
fn virtualenv(root: &Path) -> Result<PathBuf, String> {
    let requirements = root.join("tests/python/requirements.txt");
    let wanted = fs::read_to_string(&requirements)
        .map_err(|e| format!("cannot read {}: {e}", requirements.display()))?;
    let venv = root.join(".venv");
    let python = venv.join("bin/python");
    let stamp = root.join(VENV_STAMP);
    if python.is_file() && fs::read_to_string(&stamp).ok().as_deref() == Some(wanted.as_str()) {
        println!(".venv is up to date with tests/python/requirements.txt");
        return Ok(python);
    }
    // A changed requirements file rebuilds the venv from scratch, so nothing that was dropped
    // from the file lingers in it.
    if venv.exists() {
        println!("tests/python/requirements.txt changed: rebuilding .venv");
        fs::remove_dir_all(&venv).map_err(|e| format!("cannot remove {}: {e}", venv.display()))?;
    }
    let base = base_python();
    println!("creating .venv with {base}");
    let create = || run_plain(Command::new(&base).args(["-m", "venv"]).arg(&venv));
    if create().is_err() {
        // Debian's python3 keeps venv (ensurepip) in a separate package.
        let _ = fs::remove_dir_all(&venv);
        apt_install(&["python3-venv"])?;
        create()?;
    }
    run_plain(
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--disable-pip-version-check",
                "--quiet",
                "-r",
            ])
            .arg(&requirements),
    )?;
    fs::write(&stamp, &wanted).map_err(|e| format!("cannot write {}: {e}", stamp.display()))?;
    Ok(python)
}

// ------------------------------------------------------------------------------------------
// Suites

/// `cargo xtask fmu --test-build` with `extra` arguments.
fn build_fmu(root: &Path, cargo: &str, extra: &[&str]) -> Result<(Tally, String), String> {
    run_plain(
        Command::new(cargo)
            .current_dir(root)
            .args(["xtask", "fmu", "--test-build"])
            .args(extra)
            .env(crate::fmu::BIN_DIR_VAR, bin_dir()),
    )?;
    let path = fmu_path();
    if !path.is_file() {
        return Err(format!(
            "`cargo xtask fmu` succeeded but {} does not exist",
            path.display()
        ));
    }
    Ok((
        Tally {
            passed: 1,
            ..Tally::default()
        },
        path.display().to_string(),
    ))
}

/// Adds the counts of a libtest line `test result: ok. 12 passed; 0 failed; 1 ignored; ...`.
fn parse_libtest_summary(line: &str, tally: &mut Tally) -> bool {
    let Some(rest) = line.trim().strip_prefix("test result: ") else {
        return false;
    };
    for part in rest.split(';') {
        let words: Vec<&str> = part.split_whitespace().collect();
        // "ok. 12 passed" or "FAILED. 3 passed" at the start, then "0 failed", ...
        let (Some(count), Some(kind)) = (words.get(words.len().wrapping_sub(2)), words.last())
        else {
            continue;
        };
        let Ok(count) = count.parse::<u64>() else {
            continue;
        };
        match *kind {
            "passed" => tally.passed += count,
            "failed" => tally.failed += count,
            "ignored" => tally.skipped += count,
            _ => {}
        }
    }
    true
}

/// `cargo <args>` (a test command with `--no-fail-fast`, so every test binary runs, not just
/// those before the first failing one), counting the libtest summaries.
fn cargo_test(root: &Path, cargo: &str, args: &[&str]) -> Result<(Tally, String), String> {
    let mut tally = Tally::default();
    let mut summaries = 0;
    let status = run_tee(Command::new(cargo).current_dir(root).args(args), |line| {
        if parse_libtest_summary(line, &mut tally) {
            summaries += 1;
        }
    })?;
    if !status.success() && tally.failed == 0 {
        // A build failure or a crashed test binary: no per-test count says so.
        tally.failed += 1;
        return Ok((tally, format!("cargo test failed ({status})")));
    }
    Ok((tally, format!("{summaries} test binaries")))
}

/// Reads pytest's closing line, e.g. `==== 3 failed, 40 passed, 2 skipped in 9.12s (0:00:09) ====`,
/// into `tally`; false for any other line.
fn parse_pytest_summary(line: &str, tally: &mut Tally) -> bool {
    let line = line.trim().trim_matches('=').trim();
    let Some((counts, duration)) = line.rsplit_once(" in ") else {
        return false;
    };
    // The duration is a number of seconds, maybe followed by "(h:mm:ss)".
    let seconds = duration.split_whitespace().next().unwrap_or("");
    if seconds
        .strip_suffix('s')
        .and_then(|n| n.parse::<f64>().ok())
        .is_none()
    {
        return false;
    }
    let mut found = false;
    let mut t = Tally::default();
    for part in counts.split(',') {
        let words: Vec<&str> = part.split_whitespace().collect();
        let [count, kind] = words[..] else {
            continue;
        };
        let Ok(count) = count.parse::<u64>() else {
            continue;
        };
        found = true;
        match kind {
            "passed" | "xpassed" => t.passed += count,
            "failed" | "error" | "errors" => t.failed += count,
            "skipped" | "xfailed" | "deselected" => t.skipped += count,
            _ => {}
        }
    }
    if found {
        *tally = t;
    }
    found
}

fn pytest(root: &Path, python: &Path, cargo: &str) -> Result<(Tally, String), String> {
    let mut tally = Tally::default();
    let mut seen = false;
    let status = run_tee(
        Command::new(python)
            .current_dir(root)
            .args([
                "-m",
                "pytest",
                "tests/python",
                "-p",
                "no:cacheprovider",
                "-rsP",
            ])
            .env("CARGO", cargo)
            .env(crate::fmu::BIN_DIR_VAR, bin_dir())
            .env("PYTHONDONTWRITEBYTECODE", "1"),
        |line| seen |= parse_pytest_summary(line, &mut tally),
    )?;
    match (status.code(), seen) {
        (Some(5), _) => Err("pytest collected no tests".into()),
        (Some(0), true) => Ok((tally, String::new())),
        (_, false) => {
            tally.failed += 1;
            Ok((tally, format!("no pytest closing line ({status})")))
        }
        (_, true) if tally.failed == 0 => {
            tally.failed += 1;
            Ok((tally, format!("pytest exited with {status}")))
        }
        _ => Ok((tally, String::new())),
    }
}

/// valgrind memcheck as every suite here runs it: any invalid access or use of uninitialised
/// memory, or any definite or indirect leak, turns into exit code 99.
fn memcheck() -> Command {
    let mut cmd = Command::new("valgrind");
    cmd.args([
        "--error-exitcode=99",
        "--leak-check=full",
        "--show-leak-kinds=definite,indirect",
        "--errors-for-leak-kinds=definite,indirect",
        // The hosts unload the FMUs before exiting: keep their symbols for the report.
        "--keep-debuginfo=yes",
        "--quiet",
    ]);
    cmd
}

/// The SSP the C closed loop runs: the paper's fault scenario (rotor 4 at k = 0.4 as a speed
/// fault from t = 0, fault-aware allocation).
const CLOSED_LOOP_SSP: &str = "PaperFault.ssp";
/// Communication step of the closed loop, s (the scenario's).
const CLOSED_LOOP_STEP: &str = "0.001";

/// Natively: 3 s with the rapier plant (the archive as generated), then 0.5 s with the RK4 plant.
/// Under memcheck only the RK4 case: the rapier plant costs ~10 ms of CPU more per step than the
/// RK4 one under memcheck (measured over 50 steps), so its 3 s would add ~30 s, half the test
/// budget, while the RK4 plant goes through the same FMU entry points, the same parameter
/// binding and the same master; 0.5 s (500 steps of three FMUs) covers the fault and the
/// transient of the references in ~3.3 s of CPU.
const CLOSED_LOOP_CASES: [ClosedLoopCase; 2] = [
    ClosedLoopCase::new("rapier", "3.0", &[]),
    ClosedLoopCase::new("rk4", "0.5", &["plant.plant=1"]),
];

/// Unpacks an SSP into `dir` and each FMU `resources/X.fmu` in it into `resources/X/`.
fn unpack_ssp(ssp: &Path, dir: &Path) -> Result<(), String> {
    unpack(ssp, dir)?;
    let resources = dir.join("resources");
    let entries = fs::read_dir(&resources)
        .map_err(|e| format!("cannot read {}: {e}", resources.display()))?;
    for entry in entries.filter_map(|e| e.ok()) {
        let path = entry.path();
        if path.extension().is_some_and(|x| x == "fmu") {
            unpack(&path, &path.with_extension(""))?;
        }
    }
    Ok(())
}

fn c_host(root: &Path, cargo: &str, fmu: &Path) -> Result<(Tally, String), String> {
    let work = crate::target_dir().join("c-host");
    let unpacked = work.join("FtStaController");
    let host = work.join("host");
    let closed_loop = work.join("closed_loop");
    let headers = fmi2_headers(root, cargo)?;
    println!("FMI 2.0 headers: {}", headers.display());
    unpack(fmu, &unpacked)?;
    for (source, out, libs) in [
        ("tests/c/host.c", &host, &["-ldl", "-lm", "-pthread"][..]),
        ("tests/c/closed_loop.c", &closed_loop, &["-ldl", "-lm"][..]),
    ] {
        run_plain(
            Command::new("gcc")
                .args(["-std=c11", "-O2", "-g", "-Wall", "-Wextra", "-Werror", "-I"])
                .arg(&headers)
                .arg(root.join(source))
                .arg("-o")
                .arg(out)
                .args(libs),
        )?;
    }

    // The closed loop's archive, unpacked, and the Rust host's Gauss–Seidel run of each case
    // (the test build's host and FMUs).
    let ssp = crate::target_dir().join("ssp").join(CLOSED_LOOP_SSP);
    let ssp_dir = work.join("ssp");
    unpack_ssp(&ssp, &ssp_dir)?;
    let mut csvs = Vec::new();
    for case in &CLOSED_LOOP_CASES {
        let csv = work.join(format!("closed-loop-{}.csv", case.name));
        let mut cmd = test_build_host();
        run_plain(case.host_run(cmd.current_dir(root), &ssp, CLOSED_LOOP_STEP, &csv))?;
        csvs.push(csv);
    }
    // The closed-loop host's command line for a case: program, archive, CSV, step, overrides.
    let closed_loop_args = |case: &ClosedLoopCase, csv: &Path| -> Vec<std::ffi::OsString> {
        let mut args = vec![
            closed_loop.clone().into_os_string(),
            ssp_dir.clone().into_os_string(),
            csv.as_os_str().to_owned(),
            CLOSED_LOOP_STEP.into(),
        ];
        args.extend(case.overrides.iter().map(|o| o.into()));
        args
    };

    let mut tally = Tally::default();
    let count = |line: &str, tally: &mut Tally| {
        if line.starts_with("PASS ") {
            tally.passed += 1;
        } else if line.starts_with("FAIL ") {
            tally.failed += 1;
        }
    };
    println!("-- native run");
    let status = run_tee(Command::new(&host).arg(&unpacked), |l| count(l, &mut tally))?;
    if !status.success() && tally.failed == 0 {
        tally.failed += 1;
        eprintln!("c host exited with {status}");
    }
    for (case, csv) in CLOSED_LOOP_CASES.iter().zip(&csvs) {
        println!("-- closed loop, {} plant, {} s", case.name, case.stop);
        let before = tally.failed;
        let args = closed_loop_args(case, csv);
        let status = run_tee(Command::new(&args[0]).args(&args[1..]), |l| {
            count(l, &mut tally)
        })?;
        if !status.success() && tally.failed == before {
            tally.failed += 1;
            eprintln!("closed loop exited with {status}");
        }
    }

    // Memcheck: the hosts' own checks run again and must pass too.
    println!("-- under valgrind memcheck");
    let mut under_valgrind = Tally::default();
    let status = run_tee(memcheck().arg(&host).arg(&unpacked), |l| {
        count(l, &mut under_valgrind)
    })?;
    let mut clean = status.success() && under_valgrind.failed == 0;
    let (rk4, rk4_csv) = (&CLOSED_LOOP_CASES[1], &csvs[1]);
    println!(
        "-- closed loop under valgrind memcheck, {} plant, {} s",
        rk4.name, rk4.stop
    );
    let status = run_tee(memcheck().args(closed_loop_args(rk4, rk4_csv)), |l| {
        count(l, &mut under_valgrind)
    })?;
    clean &= status.success() && under_valgrind.failed == 0;
    if clean {
        tally.passed += 1;
        println!(
            "PASS valgrind memcheck (host, closed loop): no errors, no definite or indirect leaks"
        );
    } else {
        tally.failed += 1;
        println!("FAIL valgrind memcheck: {status}, {} host check(s) failed under it (exit code 99 = memcheck errors)", under_valgrind.failed);
    }
    Ok((tally, String::new()))
}

// ------------------------------------------------------------------------------------------
// fmi-fuzz: corpus replay under valgrind

/// The FMUs whose corpus is replayed under memcheck, one runner process each: the controller
/// with the generic corpus as written, the other two with it renamed
/// (`fmi-fuzz/corpus/rename/<id>.json`) plus their own sequences (`fmi-fuzz/corpus/<id>/`);
/// and each one's FMI 3.0 archive with `fmi-fuzz/corpus/<id>-fmi3/`.
const FUZZED_FMUS: [&str; 3] = ["FtStaController", "QuadrotorPlant", "Reference"];

/// The `*.json` files of `dir`, sorted (none if it does not exist).
fn json_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    if !dir.is_dir() {
        return Ok(Vec::new());
    }
    let mut files: Vec<PathBuf> = fs::read_dir(dir)
        .map_err(|e| format!("cannot read {}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    Ok(files)
}

/// Replays the fuzz corpus in one `fmi-fuzz-run` process per FMU and FMI version under
/// memcheck, with the C host's settings: zero errors and zero definite or indirect leaks, else
/// exit code 99. The six processes are independent (each unpacks its own FMU), so they run at the same time
/// and their output is printed afterwards, one FMU after the other.
fn fuzz_corpus_valgrind(root: &Path, fmu: &Path) -> Result<(Tally, String), String> {
    let runner = bin_dir().join("fmi-fuzz-run");
    let corpus_dir = root.join("fmi-fuzz/corpus");
    let generic = json_files(&corpus_dir)?;
    if generic.is_empty() {
        return Err(format!("no corpus files in {}", corpus_dir.display()));
    }
    let mut runs = Vec::new();
    for id in FUZZED_FMUS {
        let path = if id == "FtStaController" {
            fmu.to_path_buf()
        } else {
            crate::target_dir().join("fmu").join(format!("{id}.fmu"))
        };
        let unpacked = crate::target_dir().join("fmi-fuzz").join(id);
        unpack(&path, &unpacked)?;
        let mut cmd = memcheck();
        cmd.arg(&runner).args(["--quiet", "--fmu"]).arg(&unpacked);
        let mut files = generic.clone();
        if id != "FtStaController" {
            cmd.arg("--rename")
                .arg(corpus_dir.join("rename").join(format!("{id}.json")));
            files.extend(json_files(&corpus_dir.join(id))?);
        }
        cmd.args(&files).stdin(Stdio::null());
        runs.push((id.to_string(), files.len(), cmd));
        // The FMI 3.0 archive of the same FMU with its own corpus (`corpus/<id>-fmi3/`).
        let id3 = format!("{id}-fmi3");
        let unpacked = crate::target_dir().join("fmi-fuzz").join(&id3);
        unpack(
            &crate::target_dir().join("fmu").join(format!("{id3}.fmu")),
            &unpacked,
        )?;
        let files = json_files(&corpus_dir.join(&id3))?;
        if files.is_empty() {
            return Err(format!("no FMI 3 corpus files in fmi-fuzz/corpus/{id3}"));
        }
        let mut cmd = memcheck();
        cmd.arg(&runner)
            .args(["--fmi3", "--quiet", "--fmu"])
            .arg(&unpacked);
        cmd.args(&files).stdin(Stdio::null());
        runs.push((id3, files.len(), cmd));
    }
    let outputs: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = runs
            .iter_mut()
            .map(|(_, _, cmd)| scope.spawn(move || cmd.output()))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a runner thread does not panic"))
            .collect()
    });
    let mut tally = Tally::default();
    let mut notes = Vec::new();
    for ((id, n_files, cmd), output) in runs.iter().zip(outputs) {
        let output = output.map_err(|e| format!("cannot start {cmd:?}: {e}"))?;
        println!("-- {id}: {n_files} corpus files");
        print!("{}", String::from_utf8_lossy(&output.stdout));
        eprint!("{}", String::from_utf8_lossy(&output.stderr));
        if output.status.success() {
            tally.passed += 1;
            println!(
                "PASS valgrind memcheck over {n_files} corpus files on {id}: no errors, no definite or indirect leaks"
            );
        } else {
            tally.failed += 1;
            println!(
                "FAIL valgrind memcheck over the fuzz corpus on {id}: {} (exit code 99 = memcheck errors)",
                output.status
            );
        }
        notes.push(format!("{id} {n_files}"));
    }
    Ok((tally, format!("corpus files: {}", notes.join(", "))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn libtest_summary_is_counted() {
        let mut t = Tally::default();
        assert!(parse_libtest_summary(
            "test result: ok. 12 passed; 0 failed; 2 ignored; 0 measured; 0 filtered out; finished in 0.01s",
            &mut t
        ));
        assert!(parse_libtest_summary(
            "test result: FAILED. 3 passed; 1 failed; 0 ignored; 0 measured; 0 filtered out",
            &mut t
        ));
        assert_eq!((t.passed, t.failed, t.skipped), (15, 1, 2));
        assert!(!parse_libtest_summary("running 12 tests", &mut t));
    }

    #[test]
    fn pytest_summary_is_counted() {
        // (summary line, passed, failed, skipped): errors count as failures.
        let cases = [
            (
                "==== 2 failed, 40 passed, 3 skipped, 1 error in 12.34s ====",
                (40, 3, 3),
            ),
            (
                "======================= 156 passed in 689.07s (0:11:29) ========================",
                (156, 0, 0),
            ),
            ("45 passed in 1.2s", (45, 0, 0)),
        ];
        for (line, counts) in cases {
            let mut t = Tally::default();
            assert!(parse_pytest_summary(line, &mut t), "{line}");
            assert_eq!((t.passed, t.failed, t.skipped), counts, "{line}");
        }
        let mut t = Tally::default();
        assert!(!parse_pytest_summary("test_state.py ....  [ 40%]", &mut t));
    }
}
