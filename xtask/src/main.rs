//! Project tasks: `cargo xtask <task>`. The one entry point for tests, packaging and the paper run.

use std::process::ExitCode;

mod fmu;
mod paper;
mod test;

fn usage() -> ExitCode {
    eprintln!(
        "usage: cargo xtask <task>\n\n\
         tasks:\n  \
         test               run every test of the project (Rust, Python, C)\n  \
         fmu                build target/fmu/FtStaController.fmu\n  \
         model-description  regenerate modelDescription/modelDescription.xml\n  \
         paper              build the FMU and run the paper's scenarios (metrics and plots)"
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
        "fmu" => fmu::run_fmu(&args[1..]),
        "model-description" => fmu::run_model_description(&args[1..]),
        "paper" => paper::run_paper(&args[1..]),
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
