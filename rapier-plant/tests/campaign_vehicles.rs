//! A sweep over vehicle files: a tiny campaign (2 vehicles × 1 rotor × 2 loss levels × both
//! profiles, 1.5 s) parses, runs, writes the vehicle columns, and its report's limits are
//! `envelope::limits` computed here directly from the vehicle figures, and two shards merged
//! give the same files; bad vehicle axes are
//! refused by field name and allowed range.

use std::path::{Path, PathBuf};

use rapier_plant::campaign::manifest::Details;
use rapier_plant::campaign::vehicles::Profile;
use rapier_plant::campaign::{read_rows, sweep, Campaign, Manifest, CSV_HEADER_VEHICLES};

use cosim::scenario::Scenario;
use quadrotor_plant::envelope;

mod host_common;
use host_common::{assert_shards_merge_to_plain, load_fmu, root as repo};

const DURATION: f64 = 1.5;

fn campaign_text(extra: &str) -> String {
    let r = repo();
    format!(
        r#"
name = "tiny-vehicles"
base = "{}"
duration = {DURATION}
transient = 0.5   # s: the 2 s default does not fit a 1.5 s run
seed = 7
[sweep]
rotors = [4]
loss_percent = [20, 60]
kinds = ["speed"]
allocation = [1]
vehicles = ["{}", "{}"]
profiles = ["ideal", "realistic"]
realistic_profile = "{}"
{extra}
"#,
        r.join("scenarios/paper-fault.toml").display(),
        r.join("vehicles/ar-drone-2.toml").display(),
        r.join("vehicles/f450.toml").display(),
        r.join("scenarios/realistic-fault.toml").display(),
    )
}

fn write(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("tiny-vehicles.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A vehicle file's figures, read here with the TOML parser alone.
fn figures(file: &str, mass_factor: f64, inertia_factor: f64) -> quadrotor_model::VehicleParams {
    let t: toml::Table = std::fs::read_to_string(repo().join("vehicles").join(file))
        .unwrap()
        .parse()
        .unwrap();
    let p = t["params"].as_table().unwrap();
    let g = |k: &str| p[k].as_float().unwrap();
    quadrotor_model::VehicleParams {
        mass: g("mass") * mass_factor,
        arm_length: g("arm_length"),
        rotor_inertia: g("rotor_inertia"),
        inertia_x: g("inertia_x") * inertia_factor,
        inertia_y: g("inertia_y") * inertia_factor,
        inertia_z: g("inertia_z") * inertia_factor,
        thrust_coefficient: g("thrust_coefficient"),
        drag_coefficient: g("drag_coefficient"),
        omega_max: g("omega_max"),
        gravity: g("gravity"),
    }
}

#[test]
fn a_tiny_vehicle_campaign_runs_and_reports_the_limits_of_each_vehicle() {
    let tmp = tempfile::tempdir().unwrap();
    let c = Campaign::load(&write(tmp.path(), &campaign_text("")), None).expect("valid");
    assert_eq!(c.len(), 8);
    let out = tmp.path().join("out");
    let s = sweep(&c, &load_fmu(), &out, Some(2), None, false).unwrap();
    assert_eq!(s.runs, 8);

    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some(CSV_HEADER_VEHICLES));
    let rows = read_rows(&out.join("runs.csv")).unwrap();
    assert_eq!(rows.len(), 8);
    for r in &rows {
        let v = r.vehicle.as_ref().expect("vehicle columns");
        // Run order: loss fastest, then profile, then vehicle.
        let i = r.run;
        assert_eq!(r.loss_pct, [20.0, 60.0][i % 2]);
        assert_eq!(v.profile, [Profile::Ideal, Profile::Realistic][(i / 2) % 2]);
        assert_eq!(v.vehicle, ["ar-drone-2", "f450"][i / 4]);
        // The whole-run peak includes the transient the settled one leaves out.
        for (all, settled) in v.peaks().into_iter().zip(r.peaks()) {
            if let (Some(a), Some(s)) = (all, settled) {
                assert!(a >= s, "run {i}: {a} < {s}");
            }
        }
    }

    // The limits, computed here from the files' figures: the realistic profile's true vehicle
    // is 10 % heavier with 10 % more inertia (scenarios/realistic-fault.toml's factors).
    let mut base = Scenario::load(&repo().join("scenarios/paper-fault.toml")).unwrap();
    base.steps = (DURATION / base.file.step).round() as usize;
    let m: Manifest =
        serde_json::from_str(&std::fs::read_to_string(out.join("campaign.json")).unwrap()).unwrap();
    let Details::Sweep(d) = &m.details else {
        panic!("a sweep's manifest")
    };
    let variants = &d.vehicles.as_ref().expect("vehicle details").variants;
    assert_eq!(variants.len(), 4);
    let report = std::fs::read_to_string(out.join("envelope.md")).unwrap();

    // Two shards merged give the same bytes (the vehicle columns' header included).
    let fmu = load_fmu();
    assert_eq!(
        assert_shards_merge_to_plain(&c, &fmu, &out, tmp.path(), 2, "envelope.md").0,
        8
    );
    for (i, v) in variants.iter().enumerate() {
        let file = ["ar-drone-2.toml", "f450.toml"][i / 2];
        let f = if v.profile == Profile::Realistic {
            1.1
        } else {
            1.0
        };
        let direct = envelope::limits(&figures(file, f, f), base.reference_trajectory());
        // The campaign rounds the true vehicle's products to 15 digits; 1e-9 relative covers
        // that and is far below the 0.01 % the report prints.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        assert!(
            close(v.limits.hover_max_loss_pct, direct.hover_max_loss_pct),
            "{v:?}"
        );
        for r in 0..4 {
            assert!(
                close(
                    v.limits.trajectory_max_loss_pct[r],
                    direct.trajectory_max_loss_pct[r]
                ),
                "{v:?}"
            );
        }
        // The report's row of this variant states the same limits (rotor 4 is the one swept).
        let row = format!(
            "| {} | {} / {} | {} | {:.2} | {:.2} | {:.2} |",
            v.name,
            v.motor_tau[0] * 1e3,
            v.motor_tau[1] * 1e3,
            v.profile,
            direct.thrust_to_weight,
            direct.trajectory_max_loss_pct[3],
            direct.hover_max_loss_pct
        );
        assert!(report.contains(&row), "{row} not in\n{report}");
    }
}

#[test]
fn bad_vehicle_axes_are_refused_by_field() {
    let tmp = tempfile::tempdir().unwrap();
    for (extra, field, says) in [
        (
            "motor_time_constant_scale = [0.0]",
            "sweep.motor_time_constant_scale[0]",
            "allowed (0, 10)",
        ),
        (
            "sensor_noise = [{ euler = 0.01 }]",
            "sweep.sensor_noise",
            "not with `sweep.vehicles`",
        ),
    ] {
        let e = Campaign::load(&write(tmp.path(), &campaign_text(extra)), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field) && e.contains(says), "{e}");
    }
    let text = campaign_text("").replace(r#""ideal", "realistic""#, r#""ideal", "fast""#);
    let e = Campaign::load(&write(tmp.path(), &text), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sweep.profiles") && e.contains("realistic"),
        "{e}"
    );
    let text = campaign_text("").replace("f450.toml", "no-such-vehicle.toml");
    let e = Campaign::load(&write(tmp.path(), &text), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sweep.vehicles[1]"), "{e}");
}
