//! `ssp-write` carries a whole scenario or refuses it (needs `cargo xtask fmu` for the FMUs):
//! for every scenario in scenarios/, the archive written from it is either refused with an
//! error naming a field the scenario file has (its first back-quoted dotted path, looked up in
//! the file's own TOML), or its Gauss–Seidel run equals `rapier-plant run` of the scenario to
//! 1e-12 at every step on the rotor commands, the true thrust effectiveness and (without sensor
//! noise, where the plant FMU's outputs are the true state) the state.
//!
//! Why 1e-12: both runs execute the same controller and plant code in the same order; what
//! differs is the wiring (SSD connections vs the host's contract), the reference generator
//! (Reference.fmu vs the scenario's, evaluated at t + h vs (i + 1)·h, a few ulp apart), and
//! the computation delay (held in the plant FMU vs by the host). A dropped option, a missing
//! parameter or a one-step shift moves the commands by far more than 1e-12 at the first
//! affected step; rounding differences stay at a few ulp of values of order 1 to 1e3
//! (commands are compared relative to max(1, |ω|)).
//!
//! The comparison can fail: realistic-fault's archive run with the plant's
//! `computation_delay_steps` set back to 0 (what the writer dropped before) differs by far more.
//!
//! Test time: each run is cut to the first `HORIZON` s after the scenario's last event (fault,
//! reference step or table sample; the events must fall inside the compared window for the
//! comparison to test them), at most the scenario's duration.

use std::path::{Path, PathBuf};

use quadrotor_plant::{build_plant, PlantKind};

use cosim::scenario::{Reference, Scenario};
use cosim::ssp::{self, Master};
use fmi_import::Fmu;

/// Seconds compared after the scenario's last event.
const HORIZON: f64 = 0.3;
/// Largest allowed difference (see the module documentation).
const TOLERANCE: f64 = 1e-12;

pub mod ssp_common;
use ssp_common::{need, options, root, state_columns};

/// The first back-quoted token of `message` that is a dotted path, looked up in `file`.
fn names_a_field_of(message: &str, file: &toml::Value) -> Option<String> {
    message
        .split('`')
        .skip(1)
        .step_by(2)
        .find(|token| {
            let mut v = file;
            for key in token.split('.') {
                match v.get(key) {
                    Some(next) => v = next,
                    None => return false,
                }
            }
            true
        })
        .map(str::to_string)
}

/// The time of the scenario's last event: fault, reference step, a table's second sample.
fn last_event(scenario: &Scenario) -> f64 {
    let mut t: f64 = 0.0;
    for f in &scenario.file.plant.faults {
        t = t.max(f.time);
    }
    for r in scenario.references.iter().chain(&scenario.horizontal) {
        match r {
            Reference::Step { time, .. } => t = t.max(*time),
            // Through the second sample: one segment and one corner of the interpolation.
            Reference::Table { t: ts, .. } => t = t.max(ts.get(1).copied().unwrap_or(0.0)),
            _ => {}
        }
    }
    t
}

/// The Gauss–Seidel run of the archive against the built-in run of `scenario` cut to
/// `steps`: the largest difference and where.
fn compare(
    scenario: &Scenario,
    archive: &Path,
    fmu: &Fmu,
    steps: usize,
    overrides: &[ssp::Parameter],
) -> (f64, String) {
    let mut cut = scenario.clone();
    cut.steps = steps;
    let mut plant = build_plant(PlantKind::Rapier, &cut.file.plant, &cut.file.initial_state)
        .unwrap_or_else(|e| panic!("{}: {e}", scenario.name));
    let record = cosim::run(fmu, plant.as_mut(), &cut, cosim::Watch::default())
        .unwrap_or_else(|e| panic!("{}: {e}", scenario.name));
    assert_eq!(
        record.outcome,
        cosim::Outcome::Completed,
        "{}",
        scenario.name
    );
    let run = ssp::run_with(
        archive,
        &options(
            Master::GaussSeidel,
            steps as f64 * scenario.file.step,
            scenario.file.step,
        ),
        overrides,
    )
    .unwrap_or_else(|e| panic!("{}: {e}", scenario.name));
    assert_eq!(run.time.len(), steps, "{}", scenario.name);
    assert_eq!(record.samples.len(), steps, "{}", scenario.name);
    let col = |n: &str| run.column(n).unwrap_or_else(|| panic!("no column {n}"));
    let mut worst = (0.0_f64, String::from("nothing"));
    let mut note = |d: f64, what: String| {
        if d > worst.0 || d.is_nan() {
            worst = (if d.is_nan() { f64::INFINITY } else { d }, what);
        }
    };
    for r in 0..4 {
        let name = format!("controller.omega_cmd[{}]", r + 1);
        for (i, (v, s)) in col(&name).iter().zip(&record.samples).enumerate() {
            let w = s.outputs.omega_cmd[r];
            note(
                (v - w).abs() / w.abs().max(1.0),
                format!("{name} at step {i}"),
            );
        }
        // Row i: the plant's outputs after step i, the state at t_(i+1) = sample i + 1.
        let name = format!("plant.k_true[{}]", r + 1);
        for (i, (v, s)) in col(&name).iter().zip(&record.samples[1..]).enumerate() {
            note(
                (v - s.state.rotor_effectiveness[r]).abs(),
                format!("{name} at step {i}"),
            );
        }
    }
    let noise = &scenario.file.plant.sensor_noise;
    let noiseless = [
        noise.position,
        noise.velocity,
        noise.euler,
        noise.body_rates,
        noise.rotor_speeds,
    ]
    .iter()
    .all(|s| *s == 0.0);
    if noiseless {
        let fields = state_columns("x y z vz phi theta psi p r");
        for (name, of) in fields {
            for (i, (v, s)) in col(&name).iter().zip(&record.samples[1..]).enumerate() {
                note((v - of(&s.state)).abs(), format!("{name} at step {i}"));
            }
        }
    }
    worst
}

#[test]
fn every_scenario_is_refused_naming_a_field_or_reproduced_by_its_ssp() {
    let fmu_dir = root().join("target/fmu");
    let fmu = Fmu::load(&need(fmu_dir.join("FtStaController.fmu"))).unwrap();
    need(fmu_dir.join("QuadrotorPlant.fmu"));
    need(fmu_dir.join("Reference.fmu"));
    let dir = tempfile::tempdir().unwrap();
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "{files:?}");
    let (mut refused, mut reproduced) = (Vec::new(), Vec::new());
    for file in &files {
        let scenario = Scenario::load(file).unwrap_or_else(|e| panic!("{e}"));
        let archive = dir
            .path()
            .join(format!("{}.ssp", ssp::archive_name(&scenario)));
        match ssp::write_scenario_archive(&scenario, &fmu_dir, &archive) {
            Err(e) => {
                let message = e.to_string();
                let toml: toml::Value =
                    toml::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
                let field = names_a_field_of(&message, &toml).unwrap_or_else(|| {
                    panic!(
                        "{}: refused without naming a field of the file: {message}",
                        file.display()
                    )
                });
                println!("{:<36} refused ({field}): {message}", scenario.name);
                refused.push(scenario.name.clone());
            }
            Ok(()) => {
                let h = scenario.file.step;
                let stop = (last_event(&scenario) + HORIZON).min(scenario.file.duration);
                let steps = ((stop / h).round() as usize).min(scenario.steps);
                let (d, at) = compare(&scenario, &archive, &fmu, steps, &[]);
                println!(
                    "{:<36} reproduced over {steps} steps: largest difference {d:.3e} ({at})",
                    scenario.name
                );
                assert!(d <= TOLERANCE, "{}: {d:e} at {at}", scenario.name);
                reproduced.push(scenario.name.clone());
            }
        }
    }
    // Dropping the computation delay shows: more than 1e-6 apart within the compared window.
    let realistic = Scenario::load(&root().join("scenarios/realistic-fault.toml")).unwrap();
    assert_eq!(realistic.file.plant.computation_delay_steps, 1);
    let archive = dir.path().join("RealisticFault.ssp");
    let no_delay: ssp::Parameter = "plant.computation_delay_steps=0".parse().unwrap();
    let (d, at) = compare(&realistic, &archive, &fmu, 300, &[no_delay]);
    println!("realistic-fault without its delay: largest difference {d:.3e} ({at})");
    assert!(d > 1e-6, "{d:e} at {at}");
    // The paper's scenarios and the realistic ones with the computation delay are carried.
    for name in ["paper-fault", "paper-nominal", "realistic-fault"] {
        assert!(reproduced.iter().any(|n| n == name), "{name}: {refused:?}");
    }
}
