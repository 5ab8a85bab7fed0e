//! Project tasks: `cargo xtask <task>`. The one entry point for tests, packaging and the paper run.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

mod cross;
mod fmu;
mod fmu3;
mod layout;
mod package;
mod paper;
mod slurm_cluster;
mod stage;
mod test;
mod test_cross;
mod test_fmi3;
mod time_fresh;

/// The workspace root (xtask lives one level below it).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

/// Cargo's target folder: `CARGO_TARGET_DIR` when set, else `target/` of the workspace.
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"))
}

/// The cargo that runs xtask (set by cargo for the processes it runs: the same toolchain).
pub fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

/// Prints how long one stage of a task took, in the one line format `cargo xtask time-fresh`
/// reads back: `xtask <task>: stage <stage> took <seconds> s`.
pub fn report_stage(task: &str, stage: &str, elapsed: Duration) {
    println!("{}", stage_line(task, stage, elapsed));
}

/// The line [`report_stage`] prints.
pub fn stage_line(task: &str, stage: &str, elapsed: Duration) -> String {
    format!(
        "xtask {task}: stage {stage} took {:.1} s",
        elapsed.as_secs_f64()
    )
}

fn usage() -> ExitCode {
    eprintln!(
        "usage: cargo xtask <task>\n\n\
         tasks:\n  \
         test               run every test of the project (Rust, Python, C)\n  \
         fmu                build the three FMUs (Linux x86-64 + Windows x86-64 binaries) and the SSPs\n  \
         model-description  regenerate modelDescription/modelDescription.xml\n  \
         paper              build the FMU and run the paper's scenarios (metrics and plots)\n  \
         test-cross         the Windows (wine) and aarch64 (qemu) stage of `test` alone, on the\n                            \
         archives `cargo xtask fmu --test-build` left\n  \
         time-fresh         clone, run `paper` and `test` there as a new user would, print the times per stage\n  \
         layout             check the workspace's layout rules (file size, dependency direction, import circles)\n  \
         slurm-cluster      start|stop [DIR]: a one-node Slurm cluster (Debian's slurm-wlm, root);\n                     test: the Slurm stage of `test` alone"
    );
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(task) = args.first() else {
        return usage();
    };
    let result: Result<(), String> = match task.as_str() {
        "test" => test::run(&args[1..]),
        "fmu" => package::run_fmu(&args[1..]),
        "model-description" => fmu::run_model_description(&args[1..])
            .and_then(|()| fmu3::run_model_description(&args[1..])),
        "paper" => paper::run_paper(&args[1..]),
        "test-cross" => test_cross::run_alone(&args[1..]),
        "time-fresh" => time_fresh::run(&args[1..]),
        "layout" => layout::run_layout(&args[1..]),
        "slurm-cluster" => slurm_cluster::run(&args[1..]),
        _ => return usage(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask {task}: {e}");
            ExitCode::FAILURE
        }
    }
}
