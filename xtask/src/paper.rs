//! `cargo xtask paper`: builds the FMU (the `fmu` task, as a subprocess so both entry points do
//! exactly the same thing) and runs `rapier-plant paper` in release mode from the workspace
//! root: the paper's ideal-plant scenarios, then the realistic profile (`realistic-*.toml`) with
//! its targets (results/paper/realistic.md). Extra arguments are passed on, e.g.
//! `cargo xtask paper --plant ode`.

use std::process::Command;

use crate::{cargo, root};

fn run(what: &str, cmd: &mut Command) -> Result<(), String> {
    let status = cmd
        .status()
        .map_err(|e| format!("{what}: cannot start {cmd:?}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

/// Builds the release host and `target/fmu/FtStaController.fmu`, then runs the paper's scenarios
/// and the realistic profile.
pub fn run_paper(args: &[String]) -> Result<(), String> {
    let root = root();
    // The release host first, so `cargo xtask fmu` writes the SSPs with it instead of building
    // a dev host only for that.
    run(
        "building the host (cargo build --release -p rapier-plant)",
        Command::new(cargo()).current_dir(&root).args([
            "build",
            "--release",
            "--package",
            "rapier-plant",
        ]),
    )?;
    let bin_dir = crate::target_dir().join("release");
    run(
        "building the FMU (cargo xtask fmu)",
        Command::new(cargo())
            .current_dir(&root)
            // This machine's binaries only: the paper run loads nothing else, and the
            // distribution build of the other platforms (`cargo xtask fmu`) compiles rapier
            // and nalgebra once per target.
            .args([
                "run",
                "--quiet",
                "--package",
                "xtask",
                "--",
                "fmu",
                "--host-only",
            ])
            .env(crate::fmu::BIN_DIR_VAR, &bin_dir),
    )?;
    // Where `cargo xtask fmu` writes it: the cargo target dir, which CARGO_TARGET_DIR moves.
    let fmu = crate::target_dir().join("fmu/FtStaController.fmu");
    if !fmu.is_file() {
        return Err(format!(
            "`cargo xtask fmu` succeeded but {} does not exist",
            fmu.display()
        ));
    }
    run(
        "the paper run (rapier-plant paper)",
        Command::new(bin_dir.join("rapier-plant"))
            .current_dir(&root)
            .arg("paper")
            .arg("--fmu")
            .arg(&fmu)
            .args(args),
    )
}
