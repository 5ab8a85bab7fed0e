//! Scenario files: the shipped ones load; bad ones give one clear error each (field path, line,
//! allowed range), never a panic.

mod host_common;

use std::path::Path;

use cosim::scenario::{Reference, Scenario};

const GOOD: &str = r#"
duration = 2.0
step = 0.001

[initial_state]
position = [0.0, 0.0, 2.0]

[reference.z]
kind = "sine"
amplitude = 1.0
angular_frequency = 0.5
offset = 2.0

[parameters]
allocation = 1

[plant]
ground = true

[[plant.faults]]
time = 0.0
rotor = 4
kind = "speed"
level = 0.4
"#;

fn parse(text: &str) -> Result<Scenario, String> {
    Scenario::parse(text, Path::new("test.toml")).map_err(|e| e.to_string())
}

/// Replaces one line of GOOD (which must occur exactly once).
fn with(old: &str, new: &str) -> String {
    assert_eq!(GOOD.matches(old).count(), 1, "{old}");
    GOOD.replace(old, new)
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

/// Parses GOOD with `old` replaced by `new` and asserts that the error holds each of `words`
/// and names the line of test.toml that holds `at`.
fn refused_at_line(old: &str, new: &str, words: &[&str], at: &str) {
    let text = with(old, new);
    let e = parse(&text).unwrap_err();
    for w in words {
        assert!(e.contains(w), "{w}: {e}");
    }
    let line = format!("test.toml:{}", line_of(&text, at));
    assert!(e.contains(&line), "{line}: {e}");
}

#[test]
fn the_good_scenario_parses_with_missing_channels_holding_the_initial_state() {
    let s = parse(GOOD).unwrap();
    assert_eq!(s.steps, 2000);
    assert_eq!(s.references[1], Reference::Constant(0.0));
    // sin(0) = 0: the altitude reference starts at the start point, exactly.
    assert_eq!(s.references_at(0.0)[0].value, 2.0);
}

#[test]
fn every_shipped_scenario_loads() {
    let dir = host_common::root().join("scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 9, "only {n} scenarios in {}", dir.display());
}

#[test]
fn the_paper_scenarios_are_as_issue_4_states() {
    let f = host_common::scenario("paper-fault");
    assert_eq!(f.file.duration, 10.0);
    let fault = &f.file.plant.faults[0];
    assert_eq!((fault.rotor, fault.time, fault.level), (4, 0.0, Some(0.4)));
    assert_eq!(f.allocation_override(), Some(1));
    for (i, amplitude) in [(0, 1.0), (1, 0.5), (2, 0.5), (3, 0.5)] {
        match &f.references[i] {
            Reference::Sine {
                amplitude: a,
                omega,
                ..
            } => {
                assert_eq!((*a, *omega), (amplitude, 0.5));
            }
            other => panic!("channel {i}: {other:?}"),
        }
    }
    let n = host_common::scenario("paper-nominal");
    assert!(n.file.plant.faults.is_empty());
    assert_eq!(
        host_common::scenario("paper-fault-unaware").allocation_override(),
        Some(0)
    );
}

#[test]
fn unknown_field_is_named_with_its_line() {
    refused_at_line(
        "ground = true",
        "ground = true\ngrund = false",
        &["grund"],
        "grund",
    );
}

#[test]
fn wrong_type_names_the_field_path_and_line() {
    let words = ["reference.z.amplitude"];
    refused_at_line("amplitude = 1.0", "amplitude = \"big\"", &words, "\"big\"");
}

#[test]
fn negative_duration_is_refused_with_the_allowed_range() {
    let words = ["`duration`", "allowed (0, 1e5]"];
    // GOOD opens with an empty line: `duration` stands on line 2.
    assert_eq!(line_of(GOOD, "duration = 2.0"), 2);
    refused_at_line("duration = 2.0", "duration = -1.0", &words, "duration");
}

#[test]
fn rotor_5_is_refused() {
    let words = ["plant.faults[0].rotor", "1, 2, 3 or 4"];
    refused_at_line("rotor = 4", "rotor = 5", &words, "rotor = 5");
}

#[test]
fn level_1_5_is_refused() {
    let words = ["plant.faults[0].level", "[0, 1]"];
    refused_at_line("level = 0.4", "level = 1.5", &words, "level = 1.5");
}

#[test]
fn a_sine_needs_exactly_one_frequency() {
    let text = with(
        "angular_frequency = 0.5",
        "angular_frequency = 0.5\nfrequency_hz = 1.0",
    );
    let e = parse(&text).unwrap_err();
    assert!(
        e.contains("reference.z") && e.contains("exactly one"),
        "{e}"
    );
    let text = with("angular_frequency = 0.5", "frequency_hz = -1.0");
    let e = parse(&text).unwrap_err();
    assert!(e.contains("reference.z.frequency_hz"), "{e}");
}

#[test]
fn frequency_in_hz_is_converted_to_rad_per_s() {
    let s = parse(&with("angular_frequency = 0.5", "frequency_hz = 0.25")).unwrap();
    match s.references[0] {
        // 2π·0.25 computed two ways; equal to rounding (1 ulp ≈ 2e-16).
        Reference::Sine { omega, .. } => {
            assert!((omega - std::f64::consts::FRAC_PI_2).abs() < 1e-15)
        }
        ref other => panic!("{other:?}"),
    }
}

#[test]
fn duration_not_a_multiple_of_step_is_refused() {
    let e = parse(&with("step = 0.001", "step = 0.0007")).unwrap_err();
    assert!(e.contains("`step`") && e.contains("whole number"), "{e}");
}

#[test]
fn a_fault_after_the_end_is_refused() {
    let e = parse(&with("time = 0.0\nrotor", "time = 3.0\nrotor")).unwrap_err();
    assert!(e.contains("plant.faults[0].time"), "{e}");
}

#[test]
fn not_toml_at_all_gives_the_line() {
    let e = parse("duration = 1.0\nstep = = 2\n").unwrap_err();
    assert!(e.contains("test.toml:2"), "{e}");
}

#[test]
fn table_references_are_read_relative_to_the_scenario_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("z.csv"), "t,value\n0,2\n1,3\n2,3\n").unwrap();
    let text = "duration = 2.0\n[reference.z]\nkind = \"table\"\nfile = \"z.csv\"\n";
    let p = dir.path().join("s.toml");
    std::fs::write(&p, text).unwrap();
    let s = Scenario::load(&p).unwrap();
    let r = s.references_at(0.5)[0];
    // Linear interpolation of exact binary values: exact.
    assert_eq!((r.value, r.rate), (2.5, 1.0));

    std::fs::write(dir.path().join("z.csv"), "t,value\n0,2\n0,3\n").unwrap();
    let e = Scenario::load(&p).unwrap_err().to_string();
    assert!(
        e.contains("reference.z.file") && e.contains("increase strictly"),
        "{e}"
    );
}

/// GOOD with a `vehicle` key (top level, before the first table) and `extra` appended; parsed as
/// a file in the repository's `scenarios/` folder, so `vehicles/…` resolves from its parent.
fn with_vehicle(vehicle: &str, extra: &str) -> Result<Scenario, String> {
    let text = format!("vehicle = \"{vehicle}\"\n{GOOD}{extra}");
    let path = host_common::root().join("scenarios").join("test.toml");
    Scenario::parse(&text, &path).map_err(|e| e.to_string())
}

#[test]
fn a_vehicle_file_sets_the_model_and_the_true_vehicle_from_factors() {
    use cosim::contract::StartValue;
    use quadrotor_plant::MotorModel;
    let s = with_vehicle(
        "vehicles/f450.toml",
        "\n[true_vehicle]\nmass = 1.1\ninertia = 1.1\n",
    )
    .unwrap();
    let real = |name: &str| match s.file.parameters.get(name) {
        Some(StartValue::Real(x)) => *x,
        other => panic!("{name}: {other:?}"),
    };
    // The controller's model: the file's figures as typed in vehicles/f450.toml.
    assert_eq!(real("mass"), 1.2);
    assert_eq!(real("inertia_z"), 0.0224);
    assert_eq!(real("omega_max"), 1200.0);
    assert_eq!(real("estimator.motor_time_constant"), 0.04);
    // The plant: 1.1 × 1.2 = 1.32 and 1.1 × 0.0122 = 0.01342 by hand, compared bit for bit with
    // the typed decimals (a mismatch written as a factor flies as the typed figure);
    // every figure without a factor as the file's.
    let p = &s.file.plant.params;
    assert_eq!(p.mass.to_bits(), 1.32f64.to_bits());
    assert_eq!(p.inertia_x.to_bits(), 0.01342f64.to_bits());
    assert_eq!(p.inertia_z.to_bits(), 0.02464f64.to_bits());
    assert_eq!(p.thrust_coefficient, 8.2e-6);
    assert_eq!(p.arm_length, 0.225);
    assert_eq!(s.file.plant.motor, MotorModel::first_order(0.04));
    // Explicit parameters win; an explicit [plant.motor] keeps the plant's motors and leaves the
    // controller's motor model to the parameters.
    let s = with_vehicle("vehicles/f450.toml", "\n[plant.motor]\nkind = \"ideal\"\n").unwrap();
    assert_eq!(s.file.plant.motor, MotorModel::Ideal);
    assert!(!s
        .file
        .parameters
        .contains_key("estimator.motor_time_constant"));
    assert_eq!(s.file.plant.params.mass, 1.2);
}

#[test]
fn vehicle_errors_name_the_field() {
    // (vehicle file, text appended to GOOD, what the error names); no vehicle: a true vehicle
    // without one.
    let cases: [(Option<&str>, &str, &[&str]); 5] = [
        (
            Some("no-such.toml"),
            "",
            &["field `vehicle`", "no-such.toml"],
        ),
        (
            Some("f450.toml"),
            "\n[plant.params]\nmass = 1.3\n",
            &["field `plant.params`"],
        ),
        (
            Some("f450.toml"),
            "\n[true_vehicle]\nmass = -1.0\n",
            &["true_vehicle.mass", "allowed"],
        ),
        (Some("f450.toml"), "\n[true_vehicle]\nmas = 1.1\n", &["mas"]),
        (
            None,
            "\n[true_vehicle]\nmass = 1.1\n",
            &["field `true_vehicle`"],
        ),
    ];
    for (vehicle, extra, words) in cases {
        let e = match vehicle {
            Some(v) => with_vehicle(&format!("vehicles/{v}"), extra),
            None => parse(&format!("{GOOD}{extra}")),
        }
        .unwrap_err();
        for w in words {
            assert!(e.contains(w), "{vehicle:?} {extra:?}: {w}: {e}");
        }
    }
}
