//! Reference runner for the cross-tool tests: drives the controller library directly (no FMI)
//! through an input table and prints its outputs, so that the FMU can be compared with the code
//! it wraps.
//!
//! Usage (any profile; the tests use dev): `cargo run -p fmu-controller --example open_loop --
//! INPUTS.csv [--allocation 0|1|2] [--switching 0|1|2 [--continuous-exponent N]
//! [--boundary-layer W]]`
//!
//! `INPUTS.csv`: a header `time,<input name>,...` with every input of the FMU's variable table
//! (`x`, `vx`, `phi`, `p`, `omega_meas[1]`, `ref.z`, `ref.z_dot`, `ref.z_ddot`, `k_ext[1]`, ...),
//! then one row per communication point t_0 < t_1 < ... (s, SI units, frames as in the table).
//!
//! Output (stdout, CSV, every number in shortest round-trip form so nothing is lost in print):
//! `time,omega_cmd[1],...,k_est[4],saturated`. The row at t_0 holds `evaluate` of the inputs at
//! t_0 (what an FMU reports after initialization); the row at t_{i+1} holds the outputs of
//! `step(inputs(t_i), t_{i+1} − t_i)` (what an FMU reports after `fmi2DoStep(t_i, h)`), the
//! sampled-data protocol of the FMU.

use std::process::ExitCode;

#[path = "../tests/fmi_common/input_slot.rs"]
mod input_slot;

use fmi2_export::{variables, Causality, Model, VarType};
use fmu_controller::model::FtStaController;
use ftsta_control::{ControllerConfig, ControllerInputs, ControllerOutputs, FlightController};
use input_slot::input_slot;

/// Output columns, in the order printed: the FMU's Real and Boolean outputs, in table order.
fn output_names() -> Vec<&'static str> {
    variables::names(
        FtStaController::variables(),
        Causality::Output,
        &[VarType::Real, VarType::Boolean],
    )
}

/// Every FMU input name, to check that the table leaves none to a start value.
fn all_input_names() -> Vec<String> {
    let mut names: Vec<String> = [
        "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for i in 1..=4 {
        names.push(format!("omega_meas[{i}]"));
    }
    for suffix in ["", "_dot", "_ddot"] {
        for c in ["z", "phi", "theta", "psi"] {
            names.push(format!("ref.{c}{suffix}"));
        }
    }
    for i in 1..=4 {
        names.push(format!("k_ext[{i}]"));
    }
    names
}

struct Table {
    times: Vec<f64>,
    rows: Vec<ControllerInputs>,
}

fn read_table(path: &str) -> Result<Table, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {path}: {e}"))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| format!("{path}: empty file, expected a header line"))?
        .split(',')
        .map(str::trim)
        .collect();
    if header.first() != Some(&"time") {
        return Err(format!("{path}: the first column must be `time`"));
    }
    let mut probe = ControllerInputs::default();
    for name in &header[1..] {
        if input_slot(&mut probe, name).is_none() {
            return Err(format!("{path}: column `{name}` is not an FMU input"));
        }
    }
    if let Some(missing) = all_input_names()
        .iter()
        .find(|n| !header.contains(&n.as_str()))
    {
        return Err(format!("{path}: input `{missing}` has no column"));
    }
    let mut table = Table {
        times: Vec::new(),
        rows: Vec::new(),
    };
    for (row_index, line) in lines.enumerate() {
        let line_no = row_index + 2;
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != header.len() {
            return Err(format!(
                "{path}:{line_no}: {} cells, the header has {}",
                cells.len(),
                header.len()
            ));
        }
        let mut inputs = ControllerInputs::default();
        let mut time = 0.0;
        for (name, cell) in header.iter().zip(&cells) {
            let value: f64 = cell
                .parse()
                .map_err(|_| format!("{path}:{line_no}: `{name}` = `{cell}` is not a number"))?;
            match input_slot(&mut inputs, name) {
                Some(slot) => *slot = value,
                None => time = value,
            }
        }
        if let Some(&last) = table.times.last() {
            // NaN compares false both ways: refuse it with the non-increasing times.
            if time.partial_cmp(&last) != Some(std::cmp::Ordering::Greater) {
                return Err(format!(
                    "{path}:{line_no}: time {time} does not increase (previous {last})"
                ));
            }
        }
        table.times.push(time);
        table.rows.push(inputs);
    }
    if table.times.is_empty() {
        return Err(format!("{path}: no data rows"));
    }
    Ok(table)
}

fn format_row(time: f64, out: &ControllerOutputs) -> String {
    let mut cells = vec![format!("{time:e}")];
    cells.extend(
        out.omega_cmd
            .iter()
            .chain(&out.u)
            .chain(&out.s)
            .chain(&out.k_est)
            .map(|v| format!("{v:e}")),
    );
    cells.push(if out.saturated { "1" } else { "0" }.to_string());
    cells.join(",")
}

fn parse_code(flag: &str, value: Option<&String>) -> Result<i32, String> {
    value
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| format!("{flag} needs an integer in {{0, 1, 2}}"))
}

fn run(args: &[String]) -> Result<(), String> {
    let mut config = ControllerConfig::default();
    let mut path = None;
    let mut switching = None;
    let mut exponent = 2;
    let mut boundary_layer = None;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--allocation" => {
                let code = parse_code("--allocation", args.get(i + 1))?;
                config.allocation = fmu_controller::codes::allocation_mode(code)?;
                i += 1;
            }
            "--switching" => {
                switching = Some(parse_code("--switching", args.get(i + 1))?);
                i += 1;
            }
            "--continuous-exponent" => {
                exponent = args
                    .get(i + 1)
                    .and_then(|v| v.parse().ok())
                    .ok_or("--continuous-exponent needs an even integer 2..=64")?;
                i += 1;
            }
            "--boundary-layer" => {
                boundary_layer = Some(
                    args.get(i + 1)
                        .and_then(|v| v.parse().ok())
                        .ok_or("--boundary-layer needs a number in (0, 1e6)")?,
                );
                i += 1;
            }
            other if path.is_none() && !other.starts_with("--") => path = Some(other.to_string()),
            other => return Err(format!("unexpected argument `{other}`")),
        }
        i += 1;
    }
    if let Some(code) = switching {
        // The continuous law's width has no library default: it must come with the request.
        let width = match (code, boundary_layer) {
            (1, None) => return Err("--switching 1 needs --boundary-layer W".into()),
            (_, w) => w.unwrap_or(1.0),
        };
        config.switching = fmu_controller::codes::switching_law(code, exponent, width)?;
    }
    let path = path.ok_or(
        "usage: open_loop INPUTS.csv [--allocation N] [--switching N \
         [--continuous-exponent N] [--boundary-layer W]]",
    )?;
    let table = read_table(&path)?;
    let mut controller = FlightController::new(config).map_err(|e| e.to_string())?;

    let mut out = String::from("time,");
    out.push_str(&output_names().join(","));
    out.push('\n');
    let initial = controller
        .evaluate(&table.rows[0])
        .map_err(|e| format!("row at t = {}: {e}", table.times[0]))?;
    out.push_str(&format_row(table.times[0], &initial));
    out.push('\n');
    for i in 0..table.times.len() - 1 {
        let h = table.times[i + 1] - table.times[i];
        let outputs = controller
            .step(&table.rows[i], h)
            .map_err(|e| format!("row at t = {}: {e}", table.times[i]))?;
        out.push_str(&format_row(table.times[i + 1], &outputs));
        out.push('\n');
    }
    print!("{out}");
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("open_loop: {e}");
            ExitCode::FAILURE
        }
    }
}
