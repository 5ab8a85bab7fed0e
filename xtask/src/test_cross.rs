//! `cargo xtask test` stage "cross": the FMUs' Windows x86-64 and Linux aarch64 binaries run,
//! not only built. The C hosts of `tests/c`, cross-compiled with Debian's mingw-w64 and aarch64
//! gcc, load them: `host.c` flies its 10 s hover with the controller FMU, `closed_loop.c` runs
//! the three FMUs of PaperFault.ssp (controller, plant, references) against the Rust host's
//! Gauss–Seidel master, and `closed_loop_fmi3.c` runs them through FMI 3.0 and FMI 2.0 (the
//! `-fmi3.fmu` archives' own `x86_64-windows` / `aarch64-linux` binaries). Windows binaries run
//! under Debian's wine64, aarch64 ones under qemu-user with the aarch64 sysroot. Each run's
//! outputs are compared with the native run's.
//!
//! The Windows binaries are the ones in the archives (`binaries/win64`); the aarch64 ones, which
//! FMI 2.0 has no folder for, are the `cross-test` build of `cargo xtask fmu --test-build`, placed
//! in the unpacked archives under the FMI 3.0 folder `binaries/aarch64-linux`, where the hosts
//! built for aarch64 look (tests/c/fmi_host.h).
//!
//! A tool or target that cannot be had is a failure, never a skip: the setup installs the Debian
//! packages of [`DEBIAN_PACKAGES`], `cargo xtask fmu` the Rust targets.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::cross::{Platform, LINUX_AARCH64, WINDOWS_X86_64};
use crate::fmu::{CROSS_TEST_PROFILE, FMUS};
use crate::stage::{bin_dir, fmi2_headers, run_plain, run_tee, unpack, ClosedLoopCase, Tally};

/// Debian packages the stage needs, with why (installed by the test command's setup).
pub const DEBIAN_PACKAGES: [(&str, &str); 5] = [
    (
        "gcc-mingw-w64-x86-64",
        "linking the Windows FMU binaries, building the C hosts for Windows",
    ),
    (
        "gcc-aarch64-linux-gnu",
        "linking the aarch64 FMU binaries, building the C hosts for aarch64",
    ),
    (
        "libc6-dev-arm64-cross",
        "the aarch64 C library to link and run against",
    ),
    ("wine64", "running the Windows binaries"),
    ("qemu-user", "running the aarch64 binaries"),
];

/// Debian's wine64 loader (the `wine` wrapper is in another package).
const WINE: &str = "/usr/lib/wine/wine64";
/// The wine server of the same package: `-w` waits until it has exited.
const WINESERVER: &str = "/usr/lib/wine/wineserver";
/// qemu-user's aarch64 emulator and the sysroot its dynamic loader and libraries come from.
const QEMU: &str = "qemu-aarch64";
const AARCH64_SYSROOT: &str = "/usr/aarch64-linux-gnu";

/// The hover traces of another platform must equal the native one's to
/// |a − n| ≤ 1e-9·max(1, |n|) per value (positions in m, angles in rad, rates in rad/s, rotor
/// commands in rad/s). Both builds run the same Rust and C code with IEEE-754 doubles and no
/// contraction into FMA (Rust never contracts; the hosts are compiled with -std=c11, where gcc
/// does not either), so what differs is the math library: glibc on both Linux targets, wine's
/// msvcrt on Windows, each within an ulp or so of the exact sin, cos, tan and sqrt. The hover is
/// a stable loop, so such last-bit differences stay small (measured: identical on aarch64,
/// 1.8e-13 on Windows after 10 000 steps); the bound leaves four orders of magnitude above
/// that, and sits five below the host's own hover bound of 1e-4, which a wrong value
/// reference, a step of lag or a wrong sign miss by far (docs/platforms.md).
const HOVER_REL_TOL: f64 = 1e-9;

/// The closed loop of the three FMUs on another platform, against the Rust master on this
/// one: the same measure and the same reasoning as [`HOVER_REL_TOL`], over a loop that holds
/// the rapier plant's contact-free rigid body and the references' sines as well.
const CLOSED_LOOP_REL_TOL: &str = "1e-9";

/// The FMI 3.0 loop of `closed_loop_fmi3.c` on another platform, against the same host and
/// archives on this one: the same measure and reasoning as [`HOVER_REL_TOL`] (one library per
/// platform, the same Rust and C code, only the math library differs); the host itself checks
/// that the FMI 3.0 run equals the FMI 2.0 run on that platform to the bit.
const FMI3_LOOP_REL_TOL: f64 = 1e-9;
/// Its length, s (half a second of the hover's climb: unoptimised binaries, twice per run).
const FMI3_LOOP_STOP: &str = "0.5";

/// The closed loop every platform runs: PaperFault.ssp with the RK4 plant and with the rapier
/// plant, each for a short time (the cross-test build is unoptimised, and qemu interprets).
const CASES: [ClosedLoopCase; 2] = [
    ClosedLoopCase::new("rk4", "0.5", &["plant.plant=1"]),
    ClosedLoopCase::new("rapier", "0.2", &[]),
];
const STEP: &str = "0.001";

/// One platform the stage runs on: how to build a C program for it and how to run one.
struct Runner {
    platform: &'static Platform,
    /// C compiler and its extra flags and libraries.
    cc: &'static str,
    cflags: &'static [&'static str],
    libs: &'static [&'static str],
    /// File name suffix of its executables.
    exe: &'static str,
}

const RUNNERS: [Runner; 2] = [
    Runner {
        platform: &WINDOWS_X86_64,
        cc: "x86_64-w64-mingw32-gcc",
        // mingw's own printf and strtod (C99, correctly rounded) instead of msvcrt's; static, so
        // the executables need no mingw DLL at run time.
        cflags: &["-D__USE_MINGW_ANSI_STDIO=1", "-static"],
        libs: &["-lm", "-pthread"],
        exe: ".exe",
    },
    Runner {
        platform: &LINUX_AARCH64,
        cc: "aarch64-linux-gnu-gcc",
        cflags: &[],
        libs: &["-ldl", "-lm", "-pthread"],
        exe: "",
    },
];

/// The stage's working folder.
fn work_dir() -> PathBuf {
    crate::target_dir().join("cross")
}

/// A command that runs `program` (built for `platform`) on this machine.
fn emulated(platform: &Platform, program: &Path) -> Command {
    if platform.triple == WINDOWS_X86_64.triple {
        let mut cmd = Command::new(WINE);
        cmd.arg(program)
            .env("WINEPREFIX", work_dir().join("wine-prefix"))
            .env("WINEDEBUG", "-all")
            // No Mono or Gecko: console programs need neither, and their installers would ask.
            .env("WINEDLLOVERRIDES", "mscoree,mshtml=")
            .env_remove("DISPLAY");
        cmd
    } else {
        let mut cmd = Command::new(QEMU);
        cmd.arg("-L").arg(AARCH64_SYSROOT).arg(program);
        cmd
    }
}

/// Waits for the wine server of the stage's prefix to exit (it lingers a few seconds after the
/// last program), so the stage leaves no process behind.
fn stop_wine() {
    let _ = Command::new(WINESERVER)
        .arg("-w")
        .env("WINEPREFIX", work_dir().join("wine-prefix"))
        .status();
}

/// Compiles `source` of tests/c for the runner's platform into `out`.
fn compile(
    root: &Path,
    headers: &[&Path],
    r: &Runner,
    source: &str,
    out: &Path,
) -> Result<(), String> {
    let mut cmd = Command::new(r.cc);
    cmd.args(["-std=c11", "-O2", "-Wall", "-Wextra", "-Werror"])
        .args(r.cflags);
    for h in headers {
        cmd.arg("-I").arg(h);
    }
    run_plain(cmd.arg(root.join(source)).arg("-o").arg(out).args(r.libs))
}

/// The aarch64 cdylib named `library` that `cargo xtask fmu --test-build` built.
fn aarch64_library(library: &str) -> PathBuf {
    crate::fmu::Build::Test
        .cross_target_dir()
        .join(LINUX_AARCH64.triple)
        .join(CROSS_TEST_PROFILE)
        .join(LINUX_AARCH64.library_file(library))
}

/// Puts the aarch64 library of the FMU `model_identifier` into the unpacked FMU `dir`.
fn add_aarch64_binary(dir: &Path, model_identifier: &str) -> Result<(), String> {
    let fmu = FMUS
        .iter()
        .find(|f| f.model_identifier == model_identifier)
        .ok_or_else(|| format!("no FMU crate has the model identifier {model_identifier}"))?;
    let from = aarch64_library(&fmu.library_name());
    let to = dir.join(LINUX_AARCH64.fmi3_binary(model_identifier));
    fs::create_dir_all(to.parent().expect("has a parent"))
        .map_err(|e| format!("cannot create {}: {e}", to.display()))?;
    fs::copy(&from, &to).map_err(|e| {
        format!(
            "cannot copy {} to {}: {e} (`cargo xtask fmu --test-build` builds it)",
            from.display(),
            to.display()
        )
    })?;
    Ok(())
}

/// A CSV of numbers with a header line.
fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let text =
        fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| format!("{} is empty", path.display()))?
        .split(',')
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let row: Result<Vec<f64>, _> = line.split(',').map(str::parse::<f64>).collect();
        let row = row.map_err(|e| format!("{} line {}: {e}", path.display(), i + 2))?;
        if row.len() != header.len() {
            return Err(format!(
                "{} line {}: {} values for {} columns",
                path.display(),
                i + 2,
                row.len(),
                header.len()
            ));
        }
        rows.push(row);
    }
    Ok((header, rows))
}

/// The largest |a − n| / max(1, |n|) between two traces of the same columns and rows, with the
/// column and the time (first column) where it is; Err when their shapes differ.
fn max_difference(
    native: &(Vec<String>, Vec<Vec<f64>>),
    other: &(Vec<String>, Vec<Vec<f64>>),
) -> Result<(f64, String, f64), String> {
    if native.0 != other.0 || native.1.len() != other.1.len() || native.1.is_empty() {
        return Err(format!(
            "the traces differ in shape: {} rows of {:?} against {} rows of {:?}",
            native.1.len(),
            native.0,
            other.1.len(),
            other.0
        ));
    }
    let mut worst = (0.0_f64, native.0[0].clone(), 0.0);
    for (n, o) in native.1.iter().zip(&other.1) {
        for (j, (a, b)) in n.iter().zip(o).enumerate() {
            let d = (b - a).abs() / a.abs().max(1.0);
            // NaN compares false: count it as the worst possible.
            let d = if d.is_nan() { f64::INFINITY } else { d };
            if d > worst.0 {
                worst = (d, native.0[j].clone(), n[0]);
            }
        }
    }
    Ok(worst)
}

/// Counts PASS / FAIL lines of a C host into `tally`.
fn count(line: &str, tally: &mut Tally) {
    if line.starts_with("PASS ") {
        tally.passed += 1;
    } else if line.starts_with("FAIL ") {
        tally.failed += 1;
    }
}

/// Runs `cmd` (a C host), counting its checks; a non-zero exit without a failed check is one
/// failure.
fn run_host(cmd: &mut Command, tally: &mut Tally) -> Result<(), String> {
    let before = tally.failed;
    let status = run_tee(cmd, |l| count(l, tally))?;
    if !status.success() && tally.failed == before {
        tally.failed += 1;
        println!("FAIL {cmd:?} exited with {status}");
    }
    Ok(())
}

/// Records one check in `tally` and prints it as the C hosts do.
fn check(tally: &mut Tally, ok: bool, name: &str, detail: &str) {
    println!("{} {name}: {detail}", if ok { "PASS" } else { "FAIL" });
    if ok {
        tally.passed += 1;
    } else {
        tally.failed += 1;
    }
}

/// The stage: see the module documentation.
pub fn run(root: &Path, cargo: &str) -> Result<(Tally, String), String> {
    let work = work_dir();
    fs::create_dir_all(&work).map_err(|e| format!("cannot create {}: {e}", work.display()))?;
    let headers = fmi2_headers(root, cargo)?;

    // One unpacked controller FMU and one unpacked SSP with the archives' binaries plus the
    // aarch64 ones, shared by every platform.
    let fmu_dir = work.join("FtStaController");
    unpack(
        &crate::target_dir().join("fmu/FtStaController.fmu"),
        &fmu_dir,
    )?;
    add_aarch64_binary(&fmu_dir, "FtStaController")?;
    let ssp = crate::target_dir().join("ssp/PaperFault.ssp");
    let ssp_dir = work.join("ssp");
    unpack(&ssp, &ssp_dir)?;
    let resources = ssp_dir.join("resources");
    for entry in fs::read_dir(&resources)
        .map_err(|e| format!("cannot read {}: {e}", resources.display()))?
        .filter_map(|e| e.ok())
    {
        let path = entry.path();
        if path.extension().is_some_and(|x| x == "fmu") {
            let dir = path.with_extension("");
            unpack(&path, &dir)?;
            let md = fs::read_to_string(dir.join("modelDescription.xml"))
                .map_err(|e| format!("cannot read the description in {}: {e}", dir.display()))?;
            let id = FMUS
                .iter()
                .map(|f| f.model_identifier)
                .find(|id| md.contains(&format!("modelIdentifier=\"{id}\"")))
                .ok_or_else(|| format!("{} is none of the workspace's FMUs", path.display()))?;
            add_aarch64_binary(&dir, id)?;
        }
    }

    // The native references: the hover trace of the native host, the Rust master's CSVs.
    let mut tally = Tally::default();
    let native_host = work.join("host-native");
    compile_native(root, &headers, &native_host)?;
    let native_trace = work.join("hover-native.csv");
    println!("-- native host (reference trace)");
    run_host(
        Command::new(&native_host).arg(&fmu_dir).arg(&native_trace),
        &mut tally,
    )?;
    let native = read_csv(&native_trace)?;

    // The FMI 3.0 loop: FMI 2.0 and 3.0 archives unpacked side by side (the FMI 2.0 ones given
    // the aarch64 binary, which the FMI 3.0 ones carry), and the native run's trace.
    let headers3 = crate::test_fmi3::fmi3_headers(&headers)?;
    let loop_dir = work.join("fmi3-loop");
    crate::test_fmi3::unpack_loop(&loop_dir, unpack)?;
    for model in crate::test_fmi3::models() {
        add_aarch64_binary(&loop_dir.join("fmi2").join(model), model)?;
    }
    let native_loop3 = work.join("closed_loop_fmi3-native");
    run_plain(
        Command::new("gcc")
            .args(["-std=c11", "-O2", "-Wall", "-Wextra", "-Werror", "-I"])
            .arg(&headers)
            .arg("-I")
            .arg(&headers3)
            .arg(root.join("tests/c/closed_loop_fmi3.c"))
            .arg("-o")
            .arg(&native_loop3)
            .args(["-ldl", "-lm"]),
    )?;
    let native3_trace = work.join("fmi3-loop-native.csv");
    println!("-- native closed_loop_fmi3.c (reference trace)");
    run_host(
        Command::new(&native_loop3)
            .arg(loop_dir.join("fmi2"))
            .arg(loop_dir.join("fmi3"))
            .args([STEP, FMI3_LOOP_STOP])
            .arg(&native3_trace),
        &mut tally,
    )?;
    let native3 = read_csv(&native3_trace)?;
    let mut references = Vec::new();
    for case in &CASES {
        let csv = work.join(format!("closed-loop-{}.csv", case.name));
        let mut cmd = Command::new(bin_dir().join("rapier-plant"));
        run_plain(case.host_run(cmd.current_dir(root), &ssp, STEP, &csv))?;
        references.push(csv);
    }

    let mut notes = Vec::new();
    for r in &RUNNERS {
        let triple = r.platform.triple;
        println!("-- {triple}");
        let host = work.join(format!("host-{triple}{}", r.exe));
        let closed_loop = work.join(format!("closed_loop-{triple}{}", r.exe));
        compile(root, &[&headers], r, "tests/c/host.c", &host)?;
        compile(root, &[&headers], r, "tests/c/closed_loop.c", &closed_loop)?;
        let loop3 = work.join(format!("closed_loop_fmi3-{triple}{}", r.exe));
        compile(
            root,
            &[&headers, &headers3],
            r,
            "tests/c/closed_loop_fmi3.c",
            &loop3,
        )?;
        if r.platform.triple == WINDOWS_X86_64.triple {
            // Found first beside the executable by the DLL search order.
            run_plain(
                Command::new(r.cc)
                    .args(["-shared", "-O2", "-Wall", "-Wextra", "-Werror"])
                    .arg(root.join("tests/c/bcryptprimitives.c"))
                    .arg("-o")
                    .arg(work.join("bcryptprimitives.dll"))
                    .arg("-ladvapi32"),
            )?;
        }

        let trace = work.join(format!("hover-{triple}.csv"));
        let _ = fs::remove_file(&trace);
        println!("-- {triple}: host.c (hover, threads, refusals, cycles)");
        run_host(
            emulated(r.platform, &host).arg(&fmu_dir).arg(&trace),
            &mut tally,
        )?;
        match read_csv(&trace).and_then(|t| max_difference(&native, &t)) {
            Ok((d, column, t)) => {
                check(
                    &mut tally,
                    d <= HOVER_REL_TOL,
                    &format!("{triple}: the 10 s hover equals the native run"),
                    &if d == 0.0 {
                        format!("identical to the bit over {} steps", native.1.len())
                    } else {
                        format!(
                            "max |a - n| / max(1, |n|) = {d:.3e} (tolerance {HOVER_REL_TOL:.0e}), \
                             at {column}, t = {t:.3} s"
                        )
                    },
                );
                notes.push(format!("{triple} hover {d:.1e}"));
            }
            Err(e) => check(
                &mut tally,
                false,
                &format!("{triple}: the 10 s hover equals the native run"),
                &e,
            ),
        }
        for (case, csv) in CASES.iter().zip(&references) {
            println!(
                "-- {triple}: closed_loop.c, {} plant, {} s",
                case.name, case.stop
            );
            let mut cmd = emulated(r.platform, &closed_loop);
            cmd.arg(format!("--rel-tol={CLOSED_LOOP_REL_TOL}"))
                .arg(&ssp_dir)
                .arg(csv)
                .arg(STEP)
                .args(case.overrides);
            run_host(&mut cmd, &mut tally)?;
        }
        println!("-- {triple}: closed_loop_fmi3.c, FMI 3.0 and FMI 2.0, {FMI3_LOOP_STOP} s");
        let trace = work.join(format!("fmi3-loop-{triple}.csv"));
        let _ = fs::remove_file(&trace);
        let mut cmd = emulated(r.platform, &loop3);
        cmd.arg(loop_dir.join("fmi2"))
            .arg(loop_dir.join("fmi3"))
            .args([STEP, FMI3_LOOP_STOP])
            .arg(&trace);
        run_host(&mut cmd, &mut tally)?;
        let name = format!("{triple}: the FMI 3.0 closed loop equals the native run");
        match read_csv(&trace).and_then(|t| max_difference(&native3, &t)) {
            Ok((d, column, t)) => {
                check(
                    &mut tally,
                    d <= FMI3_LOOP_REL_TOL,
                    &name,
                    &if d == 0.0 {
                        format!("identical to the bit over {} steps", native3.1.len())
                    } else {
                        format!(
                            "max |a - n| / max(1, |n|) = {d:.3e} (tolerance \
                             {FMI3_LOOP_REL_TOL:.0e}), at {column}, t = {t:.3} s, over {} steps",
                            native3.1.len()
                        )
                    },
                );
                notes.push(format!("{triple} fmi3 loop {d:.1e}"));
            }
            Err(e) => check(&mut tally, false, &name, &e),
        }
        if r.platform.triple == WINDOWS_X86_64.triple {
            stop_wine();
        }
    }
    Ok((tally, notes.join(", ")))
}

/// `cargo xtask test-cross`: the stage by itself, on what `cargo xtask fmu --test-build` and
/// the test build left in target/.
pub fn run_alone(args: &[String]) -> Result<(), String> {
    if let Some(arg) = args.first() {
        return Err(format!(
            "unexpected argument `{arg}` (usage: cargo xtask test-cross)"
        ));
    }
    let (tally, note) = run(&crate::root(), &crate::cargo())?;
    println!("{} passed, {} failed  {note}", tally.passed, tally.failed);
    if tally.failed > 0 {
        Err(format!("{} failed", tally.failed))
    } else {
        Ok(())
    }
}

/// Compiles the native host for the reference trace (the same flags as the test command's C
/// host stage).
fn compile_native(root: &Path, headers: &Path, out: &Path) -> Result<(), String> {
    run_plain(
        Command::new("gcc")
            .args(["-std=c11", "-O2", "-Wall", "-Wextra", "-Werror", "-I"])
            .arg(headers)
            .arg(root.join("tests/c/host.c"))
            .arg("-o")
            .arg(out)
            .args(["-ldl", "-lm", "-pthread"]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(rows: &[[f64; 2]]) -> (Vec<String>, Vec<Vec<f64>>) {
        (
            vec!["time".into(), "z".into()],
            rows.iter().map(|r| r.to_vec()).collect(),
        )
    }

    #[test]
    fn the_difference_is_relative_above_one_and_absolute_below() {
        let native = trace(&[[0.001, 0.5], [0.002, 400.0]]);
        let other = trace(&[[0.001, 0.5 + 1e-10], [0.002, 400.0 + 4e-7]]);
        let (d, column, t) = max_difference(&native, &other).unwrap();
        // 4e-7 / 400 = 1e-9 beats 1e-10 / max(1, 0.5) = 1e-10.
        assert!((d - 1e-9).abs() < 1e-12, "{d}");
        assert_eq!((column.as_str(), t), ("z", 0.002));
    }

    #[test]
    fn a_nan_or_a_missing_row_is_never_within_tolerance() {
        let native = trace(&[[0.001, 0.5], [0.002, 0.5]]);
        let nan = trace(&[[0.001, 0.5], [0.002, f64::NAN]]);
        assert_eq!(max_difference(&native, &nan).unwrap().0, f64::INFINITY);
        let short = trace(&[[0.001, 0.5]]);
        assert!(max_difference(&native, &short).is_err());
    }
}
