//! Scenario files under abuse: malformed TOML and out-of-range values fed to
//! `Scenario::parse`. Always an `Err` whose text names the offending field (or, for a syntax
//! error, the file, line and column), never a panic; a mutation that happens to stay valid may
//! parse, and then the scenario it gives must be usable (positive step count).
//!
//! Case counts: `PROPTEST_CASES` (proptest's own variable; default 256 per property here).

use std::path::Path;

use cosim::scenario::Scenario;
use proptest::prelude::*;

const FILE: &str = "fuzz.toml";

/// A valid scenario touching every section; each `@key@` is replaced by a value.
const TEMPLATE: &str = r#"name = "fuzz"
duration = @duration@
step = @step@
seed = 7

[initial_state]
position = [0.0, 0.0, 2.0]
euler = [0.0, @euler1@, 0.0]

[reference.z]
kind = "sine"
amplitude = @amplitude@
angular_frequency = @angular_frequency@
offset = 2.0

[reference.phi]
kind = "@phi_kind@"
to = 0.1
time = @step_time@

[parameters]
allocation = 1
mass = @fmu_mass@

[plant]
ground = true
substeps = @substeps@
yaw_damping = @yaw_damping@

[plant.params]
mass = @plant_mass@

[plant.motor]
kind = "first_order"
time_constant = @time_constant@

[plant.sensor_noise]
position = @noise@

[[plant.faults]]
time = @fault_time@
rotor = @rotor@
kind = "speed"
level = @level@
"#;

/// The valid value of each placeholder.
const VALID: &[(&str, &str)] = &[
    ("duration", "1.0"),
    ("step", "0.01"),
    ("euler1", "0.1"),
    ("amplitude", "1.0"),
    ("angular_frequency", "0.5"),
    ("phi_kind", "step"),
    ("step_time", "0.5"),
    ("fmu_mass", "0.429"),
    ("substeps", "2"),
    ("yaw_damping", "0.0"),
    ("plant_mass", "0.429"),
    ("time_constant", "0.02"),
    ("noise", "0.0"),
    ("fault_time", "0.5"),
    ("rotor", "4"),
    ("level", "0.5"),
];

/// Per placeholder: the field name its error must mention, and values out of its range.
const INVALID: &[(&str, &str, &[&str])] = &[
    (
        "duration",
        "duration",
        &["0.0", "-1.0", "1e6", "nan", "inf", "\"ten\""],
    ),
    (
        "step",
        "step",
        &["0.0", "-0.01", "2.0", "nan", "0.003", "-inf"],
    ),
    (
        "euler1",
        "euler",
        &["1.5707963267948966", "-2.0", "nan", "inf"],
    ),
    ("amplitude", "amplitude", &["nan", "inf", "\"big\""]),
    (
        "angular_frequency",
        "angular_frequency",
        &["0.0", "-0.5", "nan", "inf"],
    ),
    ("phi_kind", "kind", &["ramp", "", "STEP"]),
    ("step_time", "time", &["-1.0", "nan", "inf"]),
    ("fmu_mass", "mass", &["nan", "inf", "-inf"]),
    (
        "substeps",
        "substeps",
        &["0", "-1", "100000", "1.5", "true"],
    ),
    ("yaw_damping", "yaw_damping", &["-1.0", "nan", "inf"]),
    ("plant_mass", "mass", &["0.0", "-1.0", "nan", "inf"]),
    (
        "time_constant",
        "time_constant",
        &["0.0", "-0.02", "nan", "inf"],
    ),
    ("noise", "position", &["-0.1", "nan", "inf"]),
    ("fault_time", "time", &["-0.5", "5.0", "nan", "inf"]),
    (
        "rotor",
        "rotor",
        &["0", "5", "-1", "4.5", "18446744073709551616"],
    ),
    ("level", "level", &["-0.1", "1.5", "nan", "inf"]),
];

fn render(overrides: &[(&str, &str)]) -> String {
    let mut text = TEMPLATE.to_string();
    for (key, valid) in VALID {
        let value = overrides
            .iter()
            .find(|(k, _)| k == key)
            .map_or(*valid, |(_, v)| *v);
        text = text.replace(&format!("@{key}@"), value);
    }
    text
}

fn parse(text: &str) -> Result<Scenario, cosim::scenario::ScenarioError> {
    Scenario::parse(text, Path::new(FILE))
}

#[test]
fn the_template_itself_is_valid() {
    let s = parse(&render(&[])).unwrap_or_else(|e| panic!("{e}"));
    // 1.0 s at 0.01 s: exactly 100 steps (the parser rounds the ratio).
    assert_eq!(s.steps, 100);
}

/// One invalid value for one field, the rest valid.
fn one_bad_field() -> impl Strategy<Value = (usize, usize)> {
    (0..INVALID.len()).prop_flat_map(|f| (Just(f), 0..INVALID[f].2.len()))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn out_of_range_values_are_refused_naming_the_field((f, v) in one_bad_field()) {
        let (key, field, values) = INVALID[f];
        let text = render(&[(key, values[v])]);
        let result = std::panic::catch_unwind(|| parse(&text));
        let Ok(result) = result else {
            return Err(TestCaseError::fail(format!("panicked on {key} = {}", values[v])));
        };
        let Err(e) = result else {
            return Err(TestCaseError::fail(format!("{key} = {} was accepted", values[v])));
        };
        let shown = e.to_string();
        prop_assert!(shown.starts_with(FILE), "no file in `{shown}`");
        prop_assert!(
            shown.contains(field) || e.field.as_deref().is_some_and(|p| p.contains(field)),
            "{key} = {}: the error `{shown}` does not name `{field}`", values[v]
        );
    }

    #[test]
    fn several_bad_fields_still_give_one_clear_error(
        picks in proptest::collection::vec(one_bad_field(), 2..5)
    ) {
        let overrides: Vec<(&str, &str)> =
            picks.iter().map(|&(f, v)| (INVALID[f].0, INVALID[f].2[v])).collect();
        let text = render(&overrides);
        let result = std::panic::catch_unwind(|| parse(&text));
        prop_assert!(result.is_ok(), "panicked on {overrides:?}");
        let Err(e) = result.unwrap() else {
            return Err(TestCaseError::fail(format!("{overrides:?} accepted")));
        };
        let shown = e.to_string();
        // Whichever it reports first, it names one of the broken fields.
        let named = picks.iter().any(|&(f, _)| shown.contains(INVALID[f].1));
        prop_assert!(named, "`{shown}` names none of {overrides:?}");
    }

    #[test]
    fn malformed_toml_never_panics_and_locates_the_error(
        edits in proptest::collection::vec(
            (any::<prop::sample::Index>(), prop_oneof![
                Just(""), Just("["), Just("]"), Just("\""), Just("="), Just("\n"), Just("[["),
                Just("#"), Just("\u{0}"), Just("é"), Just("nan"), Just(",")
            ], 0usize..4),
            1..4),
        truncate in proptest::option::of(any::<prop::sample::Index>())
    ) {
        let mut text = render(&[]);
        for (at, insert, delete) in &edits {
            let mut i = at.index(text.len() + 1);
            while !text.is_char_boundary(i) {
                i -= 1;
            }
            let mut end = (i + delete).min(text.len());
            while !text.is_char_boundary(end) {
                end += 1;
            }
            text.replace_range(i..end, insert);
        }
        if let Some(t) = truncate {
            let mut i = t.index(text.len() + 1);
            while !text.is_char_boundary(i) {
                i -= 1;
            }
            text.truncate(i);
        }
        let result = std::panic::catch_unwind(|| parse(&text));
        prop_assert!(result.is_ok(), "panicked on:\n{text}");
        match result.unwrap() {
            Ok(s) => prop_assert!(s.steps > 0),
            Err(e) => {
                let shown = e.to_string();
                prop_assert!(shown.starts_with(FILE), "no file in `{shown}`");
                // Either a syntax error with line and column, or a field named by its path.
                let has_line_col = e.location.split(':').count() >= 3;
                prop_assert!(
                    e.field.is_some() || has_line_col,
                    "neither a field nor a line:column in `{shown}`"
                );
                prop_assert!(!e.message.trim().is_empty());
            }
        }
    }
}
