//! The SSP masters against the built-in run (needs `cargo xtask fmu`, which writes the FMUs and
//! target/ssp/*.ssp).
//!
//! - Gauss–Seidel: PaperFault.ssp (controller, plant and reference FMUs through the C ABI)
//!   equals the built-in `run` of scenarios/paper-fault.toml (controller FMU around the plant
//!   library) to 1e-12 on the state and the rotor commands at every step: the two runs share
//!   the plant and controller code but not the wiring (SSD connections vs the host's contract),
//!   the reference generator (Reference.fmu vs the scenario's) nor the sequencing, so a swapped
//!   connection, a unit, a sign or a one-step shift shows at once. 1e-12: the references are
//!   evaluated at t + h by the FMU and at (i + 1)·h by the host, a few ulp apart; everything
//!   else is the same arithmetic.
//! - Jacobi: the same archive lags by one step (the command of step i acts at step i + 1) and
//!   its first controller step sees zeros; it still flies the scenario (peak errors within a few
//!   percent of the built-in run's) and reaches no NaN.
//! - Initialized Jacobi (libcosim's algorithm): its first step equals Gauss–Seidel's to the bit,
//!   then the plant holds the command of the step before.
//! - The archive's wiring: every controller input is fed.

use std::path::PathBuf;

use quadrotor_plant::{build_plant, PlantKind};

use cosim::scenario::Scenario;
use cosim::ssp::{self, Master, SystemStructure};
use fmi_import::Fmu;

pub mod ssp_common;
use ssp_common::{need, options, root, state_columns};

fn paper_fault_ssp() -> PathBuf {
    need(root().join("target/ssp/PaperFault.ssp"))
}

#[test]
fn gauss_seidel_ssp_equals_the_built_in_run() {
    let scenario = Scenario::load(&root().join("scenarios/paper-fault.toml")).unwrap();
    let fmu = Fmu::load(&need(root().join("target/fmu/FtStaController.fmu"))).unwrap();
    let mut plant = build_plant(
        PlantKind::Rapier,
        &scenario.file.plant,
        &scenario.file.initial_state,
    )
    .unwrap();
    let record = cosim::run(&fmu, plant.as_mut(), &scenario, cosim::Watch::default()).unwrap();
    assert_eq!(record.outcome, cosim::Outcome::Completed);

    let (stop, step) = (scenario.file.duration, scenario.file.step);
    let run = ssp::run(
        &paper_fault_ssp(),
        &options(Master::GaussSeidel, stop, step),
    )
    .unwrap();
    assert_eq!(run.time.len(), record.samples.len());

    let col = |n: &str| run.column(n).unwrap_or_else(|| panic!("no column {n}"));
    let state_columns = state_columns("z vz phi theta psi p q r");
    let mut worst = (0.0_f64, String::new());
    for (name, of) in state_columns {
        let c = col(&name);
        // Row i holds the plant's outputs after step i: the state at t_{i+1} = sample i + 1.
        for (i, (v, next)) in c.iter().zip(&record.samples[1..]).enumerate() {
            let d = (v - of(&next.state)).abs();
            if d > worst.0 {
                worst = (d, format!("{name} at step {i}"));
            }
        }
    }
    for r in 1..=4 {
        let name = format!("controller.omega_cmd[{r}]");
        let c = col(&name);
        for (i, s) in record.samples.iter().enumerate() {
            let d = (c[i] - s.outputs.omega_cmd[r - 1]).abs()
                / s.outputs.omega_cmd[r - 1].abs().max(1.0);
            if d > worst.0 {
                worst = (d, format!("{name} at step {i}"));
            }
        }
    }
    println!(
        "Gauss–Seidel SSP vs built-in run: largest difference {:.3e} ({})",
        worst.0, worst.1
    );
    assert!(worst.0 <= 1e-12, "{worst:?}");
}

#[test]
fn jacobi_ssp_flies_paper_fault_one_step_behind() {
    let opts = |master| options(master, 10.0, 1e-3);
    let jacobi = ssp::run(&paper_fault_ssp(), &opts(Master::Jacobi)).unwrap();
    let gs = ssp::run(&paper_fault_ssp(), &opts(Master::GaussSeidel)).unwrap();
    for row in &jacobi.values {
        assert!(row.iter().all(|v| v.is_finite()));
    }
    // fmpy's first step: all connectors 0, so the plant holds 0 rad/s for one step (ideal
    // motors: the rotors read 0 after it) and then the controller's first command.
    let meas = jacobi.column("plant.omega_meas[1]").unwrap();
    assert_eq!(meas[0], 0.0);
    assert!(meas[1] > 100.0, "{}", meas[1]);
    for c in ["z", "phi", "theta", "psi"] {
        // Outputs after step i on both sides: reference and state at t_{i+1}.
        let peak = |run: &ssp::SspRun| {
            let r = run.column(&format!("reference.ref.{c}")).unwrap();
            let m = run.column(&format!("plant.{c}")).unwrap();
            let hi = r.iter().cloned().fold(f64::MIN, f64::max);
            let lo = r.iter().cloned().fold(f64::MAX, f64::min);
            r.iter()
                .zip(&m)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / ((hi - lo) / 2.0)
                * 100.0
        };
        let (pj, pg) = (peak(&jacobi), peak(&gs));
        println!("{c:>5}: peak error Jacobi {pj:.3} %, Gauss–Seidel {pg:.3} %");
        // One step of delay at 1 kHz is small against the channels' bandwidth: the peaks stay
        // within 2 percentage points of each other (a miswired or unstable loop is off by far more).
        assert!((pj - pg).abs() < 2.0, "{c}: {pj} vs {pg}");
    }
}

#[test]
fn archive_feeds_every_controller_input() {
    let s = SystemStructure::read(&paper_fault_ssp()).unwrap();
    let names: Vec<&str> = s.components.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["controller", "plant", "reference"]);
    let controller = &s.components[0];
    let inputs: Vec<&str> = controller
        .connectors
        .iter()
        .filter(|c| c.kind == ssp::ConnectorKind::Input)
        .map(|c| c.name.as_str())
        .collect();
    let optional = cosim::contract::HORIZONTAL_INPUT_NAMES;
    let fed: Vec<&&str> = inputs
        .iter()
        .filter(|n| {
            s.connections
                .iter()
                .any(|k| k.to == ("controller".into(), n.to_string()))
        })
        .collect();
    // x, y, z, vx, vy, vz, phi, theta, psi, p, q, r, 4 omega_meas, 12 attitude-loop references,
    // 4 k_ext and the 6 position references (ref.x, ref.y and derivatives), each fed.
    assert_eq!(fed.len(), 38, "{fed:?}");
    assert_eq!(fed.len(), inputs.len(), "{inputs:?}");
    for n in optional {
        assert!(
            s.connections
                .iter()
                .any(|k| k.from == ("reference".into(), n.to_string())
                    && k.to == ("controller".into(), n.to_string())),
            "{n} is not connected from the reference"
        );
    }
    assert!(s
        .connections
        .iter()
        .any(|k| k.from == ("plant".into(), "k_true[4]".into())
            && k.to == ("controller".into(), "k_ext[4]".into())));
    assert!(s
        .parameters
        .iter()
        .any(|p| p.name == "plant.fault[1].rotor"));
    assert!(s
        .parameters
        .iter()
        .any(|p| p.name == "controller.allocation"));
}

#[test]
fn initialized_jacobi_steps_first_as_gauss_seidel_then_one_step_behind() {
    let opts = |master| options(master, 0.005, 1e-3);
    let ij = ssp::run(&paper_fault_ssp(), &opts(Master::InitializedJacobi)).unwrap();
    let gs = ssp::run(&paper_fault_ssp(), &opts(Master::GaussSeidel)).unwrap();
    assert_eq!(ij.time, gs.time);
    // The exchange in initialization mode gives the plant's first step the command for the
    // initial state, as Gauss–Seidel does: the same outputs to the bit after step 0.
    for c in [
        "plant.z",
        "plant.phi",
        "plant.omega_meas[4]",
        "controller.omega_cmd[1]",
    ] {
        let (a, b) = (ij.column(c).unwrap(), gs.column(c).unwrap());
        assert_eq!(a[0], b[0], "{c}");
    }
    // From step 1 on the plant holds the command of the step before (lag): its rotor speeds
    // lag Gauss–Seidel's (rotor 4 spins up under the fault; ideal motors follow the command).
    let (a, b) = (
        ij.column("plant.omega_meas[4]").unwrap(),
        gs.column("plant.omega_meas[4]").unwrap(),
    );
    assert_eq!(a[1], a[0], "{a:?}");
    assert_eq!(a[2], b[1], "{a:?} {b:?}");
}
