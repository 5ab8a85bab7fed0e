//! `cargo xtask paper`: one release build of the FMUs and the host (the `fmu` task's build, so
//! the two share every artifact), the FMUs and SSPs packaged from it, then `rapier-plant paper`
//! from the workspace root: the paper's ideal-plant scenarios, then the realistic profile
//! (`realistic-*.toml`) with its targets (results/paper/realistic.md). Extra arguments are
//! passed on, e.g. `cargo xtask paper --plant ode`. Each stage prints its time
//! ([`crate::report_stage`]).

use std::process::Command;
use std::time::Instant;

use crate::fmu::{self, Build, HOST_PACKAGE};
use crate::{report_stage, root};

/// Builds the release host and the FMUs in one build, packages `target/fmu/*.fmu`, then runs
/// the paper's scenarios and the realistic profile.
pub fn run_paper(args: &[String]) -> Result<(), String> {
    let root = root();
    let started = Instant::now();
    fmu::build_release()?;
    report_stage("paper", "build", started.elapsed());

    let started = Instant::now();
    // This machine's binaries only: the paper run loads nothing else, and the distribution
    // build of the other platforms (`cargo xtask fmu`) compiles rapier and nalgebra once per
    // target.
    crate::package::package_all(Build::Release, &[])?;
    // Where the packaging writes it: the cargo target dir, which CARGO_TARGET_DIR moves.
    let fmu = crate::target_dir().join("fmu/FtStaController.fmu");
    if !fmu.is_file() {
        return Err(format!(
            "packaging succeeded but {} does not exist",
            fmu.display()
        ));
    }
    report_stage("paper", "package", started.elapsed());

    let started = Instant::now();
    let host = Build::Release.bin_dir().join(HOST_PACKAGE);
    let status = Command::new(&host)
        .current_dir(&root)
        .arg("paper")
        .arg("--fmu")
        .arg(&fmu)
        .args(args)
        .status()
        .map_err(|e| format!("cannot start {}: {e}", host.display()))?;
    if !status.success() {
        return Err(format!(
            "the paper run (rapier-plant paper) failed ({status})"
        ));
    }
    report_stage("paper", "runs", started.elapsed());
    Ok(())
}
