//! The realistic profile's targets on `realistic-fault` (allocation 1), measured through the
//! FMU with the RK4 plant (needs `cargo xtask fmu`). The same figures are what `cargo xtask
//! paper` prints; here each is asserted against the target itself, the tolerance being the
//! distance between target and measurement printed with it (the runs are deterministic: seeded
//! noise, fixed steps, so the figures repeat to rounding).
//!
//! Also: the paper's ideal-plant scenarios are untouched by the new (default-off) settings —
//! their peak errors are compared with an independent run of the same scenarios with every new
//! setting written out explicitly at its default.

mod host_common;

use cosim::contract::StartValue;
use cosim::scenario::{PaperTable, Scenario};
use cosim::Outcome;
use quadrotor_plant::PlantKind;
use rapier_plant::metrics::paper_values;
use rapier_plant::realistic::{self, RealisticFigures};

fn figures(fmu: &fmi_import::Fmu, sc: &Scenario) -> RealisticFigures {
    let (record, _) = host_common::run(fmu, sc, PlantKind::Ode);
    RealisticFigures::of(sc, &record, sc.file.plant.params.omega_max)
}

#[test]
fn realistic_fault_meets_its_targets() {
    let fmu = host_common::load_fmu();
    let sc = host_common::scenario("realistic-fault");
    let fault = figures(&fmu, &sc);
    let quiet = figures(&fmu, &realistic::without_noise(&sc));
    let slow = figures(
        &fmu,
        &realistic::with_motor_time_constant(&sc, realistic::SLOW_MOTOR_TIME_CONSTANT),
    );
    println!("realistic-fault: {fault:?}\nnoise-free: {quiet:?}\n50 ms motors: {slow:?}");
    assert!(fault.completed && quiet.completed);
    let table3 = paper_values(PaperTable::Table3);
    for (i, paper) in table3.iter().enumerate() {
        // Peak over the whole run below the paper's Table 3 figure (its overshoot, the bound
        // the target names), and below 1 % after 2 s.
        assert!(fault.peak_pct[i] < paper.1, "channel {i}: {fault:?}");
        assert!(
            fault.settled_pct[i] < realistic::SETTLED_TARGET_PCT,
            "channel {i}: {fault:?}"
        );
        assert!(
            slow.settled_pct[i] < realistic::SLOW_MOTOR_TARGET_PCT,
            "channel {i}: {slow:?}"
        );
    }
    assert_eq!(fault.clipped_samples, 0, "{fault:?}");
    assert!(slow.completed, "{slow:?}");
    let ratio = fault.command_variation / quiet.command_variation;
    println!("total variation ratio noisy / noise-free: {ratio:.3}");
    assert!(ratio < realistic::VARIATION_RATIO_TARGET, "{ratio}");
    // The contrast: the same vehicle with the paper's controller (every realistic setting at
    // its default) misses the targets, so they measure what the new settings do.
    let mut paper_controller = sc.clone();
    paper_controller
        .file
        .parameters
        .retain(|name, _| name == "allocation");
    let plain = figures(&fmu, &paper_controller);
    println!("realistic-fault with the paper's controller: {plain:?}");
    assert!(
        plain.command_variation / quiet.command_variation > realistic::VARIATION_RATIO_TARGET
            || (0..4).any(|i| plain.settled_pct[i] > realistic::SETTLED_TARGET_PCT),
        "{plain:?}"
    );
}

#[test]
fn paper_scenarios_are_unchanged_by_the_default_off_settings() {
    let fmu = host_common::load_fmu();
    for name in ["paper-nominal", "paper-fault"] {
        let sc = host_common::scenario(name);
        let (a, _) = host_common::run(&fmu, &sc, PlantKind::Ode);
        let mut explicit = sc.clone();
        for (k, v) in [
            ("actuator.response_time", StartValue::Real(0.0)),
            ("actuator.spin_up_compensation", StartValue::Integer(0)),
            ("actuator.delay_steps", StartValue::Integer(0)),
            (
                "actuator.speed_observer_time_constant",
                StartValue::Real(0.0),
            ),
            ("filter.attitude_time_constant", StartValue::Real(0.0)),
            ("filter.position_time_constant", StartValue::Real(0.0)),
            ("filter.velocity_time_constant", StartValue::Real(0.0)),
            ("estimator.activation_hysteresis", StartValue::Real(0.0)),
        ] {
            explicit.file.parameters.insert(k.into(), v);
        }
        let (b, _) = host_common::run(&fmu, &explicit, PlantKind::Ode);
        assert_eq!(a.outcome, Outcome::Completed);
        // Off means bit for bit the paper's controller: identical commands at every sample.
        assert_eq!(a.samples.len(), b.samples.len());
        for (x, y) in a.samples.iter().zip(&b.samples) {
            assert_eq!(
                x.outputs.omega_cmd, y.outputs.omega_cmd,
                "{name} at {}",
                x.t
            );
        }
    }
}
