//! The FMI 3.0 stage of the C hosts: `tests/c/closed_loop_fmi3.c` runs the three FMUs in closed
//! loop through their FMI 3.0 API and through their FMI 2.0 API (the archives of
//! `cargo xtask fmu`, unpacked), and checks the two runs are the same to the bit and that the
//! loop holds its altitude. About 3 s (10 000 steps of 1 ms, twice).

use std::path::Path;
use std::process::Command;

/// The FMUs of the loop, in the master's order.
const MODELS: [&str; 3] = ["Reference", "FtStaController", "QuadrotorPlant"];

/// The FMI 3.0 headers beside the FMI 2.0 ones at `headers2` (fmi-sys ships both standards'
/// headers side by side).
pub fn fmi3_headers(headers2: &Path) -> Result<std::path::PathBuf, String> {
    headers2
        .parent()
        .and_then(|p| p.parent())
        .map(|p| p.join("fmi-standard3").join("headers"))
        .filter(|p| p.join("fmi3FunctionTypes.h").is_file())
        .ok_or_else(|| format!("no FMI 3.0 headers beside {}", headers2.display()))
}

/// Unpacks the FMI 2.0 and FMI 3.0 archive of every FMU of the loop into `work/fmi2/<model>`
/// and `work/fmi3/<model>` (the folders `closed_loop_fmi3.c` takes).
pub fn unpack_loop(
    work: &Path,
    unpack: impl Fn(&Path, &Path) -> Result<(), String>,
) -> Result<(), String> {
    let fmus = crate::target_dir().join("fmu");
    for model in MODELS {
        unpack(
            &fmus.join(format!("{model}.fmu")),
            &work.join("fmi2").join(model),
        )?;
        unpack(
            &fmus.join(format!("{model}-fmi3.fmu")),
            &work.join("fmi3").join(model),
        )?;
    }
    Ok(())
}

/// The FMUs of the loop.
pub fn models() -> [&'static str; 3] {
    MODELS
}

/// Builds and runs the FMI 3 closed loop with the FMI 2 headers at `headers2` (FMI 3's are
/// beside them in fmi-sys) and `unpack` (archive, folder); returns (passed, failed) checks,
/// one per line the host prints.
pub fn c_host(
    root: &Path,
    headers2: &Path,
    unpack: impl Fn(&Path, &Path) -> Result<(), String>,
) -> Result<(u64, u64), String> {
    let work = crate::target_dir().join("c-host-fmi3");
    unpack_loop(&work, unpack)?;
    let headers3 = fmi3_headers(headers2)?;
    let host = work.join("closed_loop_fmi3");
    let built = Command::new("gcc")
        .args(["-std=c11", "-O2", "-g", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(headers2)
        .arg("-I")
        .arg(&headers3)
        .arg(root.join("tests/c/closed_loop_fmi3.c"))
        .arg("-o")
        .arg(&host)
        .args(["-ldl", "-lm"])
        .status()
        .map_err(|e| format!("cannot run gcc: {e}"))?;
    if !built.success() {
        return Err(format!("gcc tests/c/closed_loop_fmi3.c failed: {built}"));
    }
    let out = Command::new(&host)
        .arg(work.join("fmi2"))
        .arg(work.join("fmi3"))
        .args(["0.001", "10"])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", host.display()))?;
    eprint!("{}", String::from_utf8_lossy(&out.stderr));
    let (mut passed, mut failed) = (0, 0);
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        println!("{line}");
        if line.starts_with("PASS ") {
            passed += 1;
        } else if line.starts_with("FAIL ") {
            failed += 1;
        }
    }
    if !out.status.success() && failed == 0 {
        println!("FAIL closed_loop_fmi3 exited with {}", out.status);
        failed += 1;
    }
    Ok((passed, failed))
}
