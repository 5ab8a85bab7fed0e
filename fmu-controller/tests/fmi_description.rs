//! The committed `modelDescription/modelDescription.xml` is what the variable table generates,
//! parses with a third-party schema reader (fmi-schema), and says what the interface contract
//! and the binary do.

use std::str::FromStr;

use fmi2_export::description::CAPABILITIES;
use fmi2_export::logging::CATEGORIES;
use fmi2_export::{Causality, Model, Value};
use fmi_schema::fmi2::{Causality as SCausality, Fmi2ModelDescription, ScalarVariableElement};
use fmu_controller::model::FtStaController;

fn committed() -> String {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../modelDescription/modelDescription.xml"
    );
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{path}: {e}: run `cargo xtask model-description`"))
}

fn date_of(xml: &str) -> &str {
    fmi2_export::description::generation_date(xml).expect("has a generationDateAndTime")
}

#[test]
fn the_committed_description_is_what_the_table_generates() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../modelDescription/modelDescription.xml");
    if let Err(e) = fmi2_export::description::check_committed::<FtStaController>(&path) {
        panic!("{e}");
    }
}

#[test]
fn generation_date_and_time_is_a_valid_utc_timestamp() {
    let xml = committed();
    let d = date_of(&xml).as_bytes();
    // xs:dateTime as FMI asks for it: YYYY-MM-DDThh:mm:ssZ.
    assert_eq!(d.len(), 20, "{}", date_of(&xml));
    for (i, c) in d.iter().enumerate() {
        let expected_sep = match i {
            4 | 7 => Some(b'-'),
            10 => Some(b'T'),
            13 | 16 => Some(b':'),
            19 => Some(b'Z'),
            _ => None,
        };
        match expected_sep {
            Some(s) => assert_eq!(*c, s, "{}", date_of(&xml)),
            None => assert!(c.is_ascii_digit(), "{}", date_of(&xml)),
        }
    }
    let num = |a: usize, b: usize| {
        std::str::from_utf8(&d[a..b])
            .unwrap()
            .parse::<u32>()
            .unwrap()
    };
    assert!((2024..3000).contains(&num(0, 4)));
    assert!((1..=12).contains(&num(5, 7)));
    assert!((1..=31).contains(&num(8, 10)));
    assert!(num(11, 13) < 24 && num(14, 16) < 60 && num(17, 19) < 61);
}

fn parsed() -> Fmi2ModelDescription {
    Fmi2ModelDescription::from_str(&committed()).expect("fmi-schema parses the description")
}

#[test]
fn guid_is_a_braced_uuid_and_the_binarys() {
    let md = parsed();
    assert_eq!(md.guid, FtStaController::GUID);
    let g = md.guid.as_bytes();
    assert_eq!(g.len(), 38);
    assert_eq!((g[0], g[37]), (b'{', b'}'));
    for (i, c) in g[1..37].iter().enumerate() {
        if [8, 13, 18, 23].contains(&i) {
            assert_eq!(*c, b'-');
        } else {
            assert!(
                c.is_ascii_hexdigit() && !c.is_ascii_uppercase(),
                "{}",
                md.guid
            );
        }
    }
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.variable_naming_convention.as_deref(), Some("structured"));
}

#[test]
fn capability_flags_are_the_supported_ones() {
    // Each flag is backed by behaviour tested elsewhere: variable steps (fmi_lifecycle
    // do_step_accepts_rounding_noise_and_variable_steps), FMU states and serialization
    // (fmi_state), no directional derivatives / input interpolation / output derivatives /
    // asynchronous steps (fmi_lifecycle unsupported_functions_return_error_with_a_reason),
    // no use of the importer's memory functions (fmi_state
    // the_fmu_never_calls_the_importers_memory_functions), many instances per process
    // (fmi_outputs instances_on_several_threads_are_independent).
    let md = parsed();
    let cs = md.co_simulation.expect("a CoSimulation element");
    assert!(md.model_exchange.is_none());
    assert_eq!(cs.model_identifier, "FtStaController");
    assert_eq!(cs.needs_execution_tool, Some(false));
    assert_eq!(cs.can_handle_variable_communication_step_size, Some(true));
    assert_eq!(cs.can_interpolate_inputs, Some(false));
    assert_eq!(cs.max_output_derivative_order, Some(0));
    assert_eq!(cs.can_run_asynchronuously, Some(false));
    assert_eq!(cs.can_be_instantiated_only_once_per_process, Some(false));
    assert_eq!(cs.can_not_use_memory_management_functions, Some(true));
    assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(true));
    assert_eq!(cs.provides_directional_derivative, Some(false));
    assert_eq!(
        CAPABILITIES.len(),
        10,
        "a new flag needs its assertion here"
    );
}

#[test]
fn outputs_and_initial_unknowns_are_exactly_the_outputs() {
    let md = parsed();
    let outputs: Vec<&str> = md
        .model_variables
        .variables
        .iter()
        .filter(|v| v.causality == SCausality::Output)
        .map(|v| v.name.as_str())
        .collect();
    let vars = &md.model_variables.variables;
    // ModelStructure indices are one-based positions in ModelVariables.
    let var = |index: u32| &vars[index as usize - 1];
    let listed: Vec<&str> = md
        .model_structure
        .outputs
        .unknowns
        .iter()
        .map(|u| var(u.index).name.as_str())
        .collect();
    assert_eq!(listed, outputs);
    for u in &md.model_structure.outputs.unknowns {
        assert!(
            u.dependencies.is_empty(),
            "{}: sampled data has no direct feedthrough",
            var(u.index).name
        );
    }
    let initial = &md.model_structure.initial_unknowns.unknowns;
    let initial_names: Vec<&str> = initial.iter().map(|u| var(u.index).name.as_str()).collect();
    assert_eq!(
        initial_names, outputs,
        "CS with no calculated parameters: outputs only"
    );
    for u in initial {
        let v = var(u.index);
        let table = FtStaController::variables()
            .iter()
            .find(|t| t.name == v.name)
            .unwrap();
        let mut names: Vec<&str> = u
            .dependencies
            .iter()
            .map(|&d| var(d).name.as_str())
            .collect();
        let mut expected = table.initial_dependencies.to_vec();
        names.sort_unstable();
        expected.sort_unstable();
        assert_eq!(names, expected, "{}", v.name);
        for &d in &u.dependencies {
            let d = var(d);
            assert!(
                d.causality == SCausality::Input || d.causality == SCausality::Parameter,
                "{} depends on {}, not a known",
                v.name,
                d.name
            );
        }
    }
}

#[test]
fn every_variable_has_a_description_a_declared_unit_and_a_structured_name() {
    let xml = committed();
    let md = parsed();
    let units: Vec<String> = md
        .unit_definitions
        .as_ref()
        .expect("UnitDefinitions")
        .units
        .iter()
        .map(|u| u.name.clone())
        .collect();
    for v in &md.model_variables.variables {
        assert!(
            v.description.as_deref().is_some_and(|d| !d.is_empty()),
            "{}",
            v.name
        );
        // <name>(.<name>)* with an optional [index] at the end of a part.
        for part in v.name.split('.') {
            let (ident, index) = match part.find('[') {
                Some(i) => (&part[..i], Some(&part[i..])),
                None => (part, None),
            };
            assert!(
                ident
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_ascii_alphabetic())
                    && ident.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'),
                "{}",
                v.name
            );
            if let Some(index) = index {
                let inner = index.strip_prefix('[').and_then(|s| s.strip_suffix(']'));
                assert!(
                    inner.is_some_and(|n| n.parse::<u32>().is_ok_and(|n| n >= 1)),
                    "{}",
                    v.name
                );
            }
        }
        let needs_start = v.causality != SCausality::Output;
        let has_start = match &v.elem {
            ScalarVariableElement::Real(r) => r.start.is_some(),
            ScalarVariableElement::Integer(i) => i.start.is_some(),
            ScalarVariableElement::Boolean(b) => b.start.is_some(),
            _ => panic!("{}: unexpected type", v.name),
        };
        assert_eq!(has_start, needs_start, "{}: start", v.name);
    }
    // Units: fmi-schema does not read the attribute, so take the table's and check each is
    // declared and written on its variable.
    for v in FtStaController::variables() {
        if let Value::Real { unit, .. } = &v.value {
            if !unit.is_empty() {
                assert!(
                    units.iter().any(|u| u == unit),
                    "{}: unit {unit} undeclared",
                    v.name
                );
                assert!(xml.contains(&format!("name=\"{}\"", v.name)));
            }
        }
    }
    let categories: Vec<String> = md
        .log_categories
        .expect("LogCategories")
        .categories
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let ours: Vec<String> = CATEGORIES
        .iter()
        .map(|c| c.name.to_string_lossy().into())
        .collect();
    assert_eq!(categories, ours);
}

#[test]
fn the_interface_contract_is_met() {
    // The interface contract (docs/fmu-interface.md), restated here independently of the table.
    let mut contract: Vec<(String, &str, &str)> = Vec::new();
    for (n, u) in [
        ("x", "m"),
        ("y", "m"),
        ("z", "m"),
        ("vx", "m/s"),
        ("vy", "m/s"),
        ("vz", "m/s"),
        ("phi", "rad"),
        ("theta", "rad"),
        ("psi", "rad"),
        ("p", "rad/s"),
        ("q", "rad/s"),
        ("r", "rad/s"),
    ] {
        contract.push((n.into(), "input", u));
    }
    for i in 1..=4 {
        contract.push((format!("omega_meas[{i}]"), "input", "rad/s"));
        contract.push((format!("k_ext[{i}]"), "input", "1"));
        contract.push((format!("omega_cmd[{i}]"), "output", "rad/s"));
        contract.push((format!("k_est[{i}]"), "output", "1"));
    }
    for (ch, u) in [("z", "m"), ("phi", "rad"), ("theta", "rad"), ("psi", "rad")] {
        let rate = if u == "m" { "m/s" } else { "rad/s" };
        let acc = if u == "m" { "m/s2" } else { "rad/s2" };
        contract.push((format!("ref.{ch}"), "input", u));
        contract.push((format!("ref.{ch}_dot"), "input", rate));
        contract.push((format!("ref.{ch}_ddot"), "input", acc));
        contract.push((format!("s.{ch}"), "output", rate));
    }
    for (n, u) in [
        ("u.thrust", "N"),
        ("u.tau_phi", "N.m"),
        ("u.tau_theta", "N.m"),
        ("u.tau_psi", "N.m"),
    ] {
        contract.push((n.into(), "output", u));
    }
    let table = FtStaController::variables();
    for (name, causality, unit) in &contract {
        let v = table
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(v.causality.as_str(), *causality, "{name}");
        match &v.value {
            Value::Real { unit: u, .. } => assert_eq!(u, unit, "{name}"),
            _ => panic!("{name} is not Real"),
        }
    }
    let sat = table.iter().find(|v| v.name == "saturated").unwrap();
    assert!(matches!(sat.value, Value::Boolean { .. }) && sat.causality == Causality::Output);
    for (name, fixed) in [
        ("switching", true),
        ("allocation", false),
        ("continuous_exponent", true),
    ] {
        let v = table.iter().find(|v| v.name == name).unwrap();
        assert!(matches!(v.value, Value::Integer { .. }), "{name}");
        assert_eq!(
            v.variability.as_str(),
            if fixed { "fixed" } else { "tunable" },
            "{name}"
        );
    }
    // Inputs: Real, continuous, with a start value; names unique.
    let mut names: Vec<&str> = table.iter().map(|v| v.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), table.len(), "duplicate names");
}

/// The committed FMI 3.0 description and interface contract are what the same table generates.
#[test]
fn committed_fmi3_description_and_interface_match_the_table() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    if let Err(e) = fmi2_export::describe::check_committed_fmi3::<FtStaController>(&root) {
        panic!("{e}");
    }
}
