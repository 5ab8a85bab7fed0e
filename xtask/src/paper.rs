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
        .map_err(|e| format!("{what}: cannot start `{}`: {e}", cargo()))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

/// Builds `target/fmu/FtStaController.fmu`, then runs the paper's scenarios and the realistic
/// profile.
pub fn run_paper(args: &[String]) -> Result<(), String> {
    let root = root();
    run(
        "building the FMU (cargo xtask fmu)",
        Command::new(cargo()).current_dir(&root).args([
            "run",
            "--quiet",
            "--package",
            "xtask",
            "--",
            "fmu",
        ]),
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
        Command::new(cargo())
            .current_dir(&root)
            .args([
                "run",
                "--release",
                "--package",
                "rapier-plant",
                "--",
                "paper",
            ])
            .arg("--fmu")
            .arg(&fmu)
            .args(args),
    )
}
