//! A run's results folder (needs `cargo xtask fmu`): the CSV has the conventions' columns, one
//! row per communication step with the state at t_i and the command computed from it; the JSON
//! reads back; the plots are PNG files; no temporary file is left behind.

mod host_common;

use cosim::scenario::Scenario;
use quadrotor_plant::PlantKind;
use rapier_plant::output::{csv_header, write_results};

const SHORT: &str = r#"
name = "short"
duration = 0.5
step = 0.002
[initial_state]
position = [0.0, 0.0, 2.0]
[reference.phi]
kind = "sine"
amplitude = 0.5
angular_frequency = 0.5
[parameters]
allocation = 1
[plant]
ground = true
[[plant.faults]]
time = 0.1
rotor = 4
kind = "speed"
level = 0.4
"#;

#[test]
fn the_results_folder_holds_csv_json_markdown_and_plots() {
    let s = Scenario::parse(SHORT, std::path::Path::new("short.toml")).unwrap();
    let fmu = host_common::load_fmu();
    let (record, metrics) = host_common::run(&fmu, &s, PlantKind::Ode);
    let dir = tempfile::tempdir().unwrap();
    write_results(dir.path(), &s, &record, &metrics).unwrap();

    let mut reader = csv::Reader::from_path(dir.path().join("timeseries.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, csv_header());
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), s.steps, "one row per communication step");
    for (i, row) in rows.iter().enumerate() {
        let v = |name: &str| row[col(name)].parse::<f64>().unwrap();
        // t is i·h computed once; the CSV prints the shortest round-trip text: exact.
        assert_eq!(v("t"), i as f64 * 0.002);
        // The reference column is the scenario's reference at t_i, exactly (same formula).
        assert_eq!(v("ref.phi"), s.references_at(v("t"))[1].value);
        // The logged command is the FMU's output, within [0, Ω_max].
        for r in 1..=4 {
            let w = v(&format!("omega_cmd[{r}]"));
            assert!((0.0..=1047.2).contains(&w), "row {i}: omega_cmd[{r}] = {w}");
        }
        let k4 = v("k_est[4]");
        assert!((0.0..=1.0).contains(&k4));
    }
    // The rotor-4 speed fault shows in the actual speed column: after 0.1 s the rotor spins at
    // √0.4 of the previous command (ideal motor), exactly up to rounding.
    let last = rows.last().unwrap();
    let prev = &rows[rows.len() - 2];
    let ratio = last[col("omega[4]")].parse::<f64>().unwrap()
        / prev[col("omega_cmd[4]")].parse::<f64>().unwrap();
    assert!((ratio - 0.4f64.sqrt()).abs() < 1e-9, "ω4/ω4_cmd = {ratio}");

    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("metrics.json")).unwrap()).unwrap();
    assert_eq!(json["scenario"], "short");
    assert_eq!(json["channels"].as_array().unwrap().len(), 4);
    let md = std::fs::read_to_string(dir.path().join("metrics.md")).unwrap();
    assert!(md.contains("`speed` fault"), "{md}");

    for png in ["z", "phi", "theta", "psi", "rotor_speeds", "k_est"] {
        let bytes = std::fs::read(dir.path().join(format!("{png}.png"))).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{png}.png is not a PNG");
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}
