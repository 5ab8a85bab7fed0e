//! The FMI 3.0 stage of the C hosts: `tests/c/closed_loop_fmi3.c` runs the three FMUs in closed
//! loop through their FMI 3.0 API and through their FMI 2.0 API (the archives of
//! `cargo xtask fmu`, unpacked), and checks the two runs are the same to the bit and that the
//! loop holds its altitude. About 3 s (10 000 steps of 1 ms, twice).

use std::path::Path;
use std::process::Command;

use crate::test::{fmi2_headers, run_plain, run_tee, unpack, Tally};

/// The FMUs of the loop, in the master's order.
const MODELS: [&str; 3] = ["Reference", "FtStaController", "QuadrotorPlant"];

/// Builds and runs the FMI 3 closed loop; one tally line per check the host prints.
pub fn c_host(root: &Path, cargo: &str) -> Result<(Tally, String), String> {
    let work = crate::target_dir().join("c-host-fmi3");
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
    let headers2 = fmi2_headers(root, cargo)?;
    // fmi-sys ships both standards' headers side by side.
    let headers3 = headers2
        .parent()
        .and_then(|p| p.parent())
        .map(|p| p.join("fmi-standard3").join("headers"))
        .filter(|p| p.join("fmi3FunctionTypes.h").is_file())
        .ok_or_else(|| format!("no FMI 3.0 headers beside {}", headers2.display()))?;
    let host = work.join("closed_loop_fmi3");
    run_plain(
        Command::new("gcc")
            .args(["-std=c11", "-O2", "-g", "-Wall", "-Wextra", "-Werror", "-I"])
            .arg(&headers2)
            .arg("-I")
            .arg(&headers3)
            .arg(root.join("tests/c/closed_loop_fmi3.c"))
            .arg("-o")
            .arg(&host)
            .args(["-ldl", "-lm"]),
    )?;
    let mut tally = Tally::default();
    let status = run_tee(
        Command::new(&host)
            .arg(work.join("fmi2"))
            .arg(work.join("fmi3"))
            .args(["0.001", "10"]),
        |line| {
            if line.starts_with("PASS ") {
                tally.passed += 1;
            } else if line.starts_with("FAIL ") {
                tally.failed += 1;
            }
        },
    )?;
    if !status.success() && tally.failed == 0 {
        tally.failed += 1;
        return Ok((tally, format!("closed_loop_fmi3 exited with {status}")));
    }
    Ok((tally, String::new()))
}
