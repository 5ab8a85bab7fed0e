//! Monte Carlo campaigns: draws multiply the grid, mass and inertia are drawn inside their
//! ranges from each run's seed, shards merge to the same bytes, and the streamed report counts
//! what runs.csv holds.

use std::path::Path;

use rapier_plant::campaign::{for_each_row, sweep, Campaign};

mod host_common;
use host_common::{assert_shards_merge_to_plain, load_fmu as fmu};

fn campaign(dir: &Path, draws: usize) -> Campaign {
    let base = cosim::paths::workspace_root().join("scenarios/paper-fault.toml");
    let text = format!(
        r#"
name = "mc"
base = "{}"
plant = "ode"
duration = 2.0
transient = 1.0
seed = 11
[sweep]
rotors = [4]
loss_percent = [0, 60]
kinds = ["speed"]
allocation = [1]
sensor_noise = [{{ euler = 1e-3, body_rates = 1e-2 }}]
monte_carlo = {{ draws = {draws}, mass_scale = [0.9, 1.1], inertia_scale = [0.95, 1.05] }}
"#,
        base.display()
    );
    let path = dir.join("mc.toml");
    std::fs::write(&path, text).unwrap();
    Campaign::load(&path, None).expect("valid campaign")
}

#[test]
fn draws_stay_in_their_ranges_and_shards_merge_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = fmu();
    let c = campaign(tmp.path(), 5);
    assert_eq!(c.len(), 2 * 5);
    let whole = tmp.path().join("whole");
    let summary = sweep(&c, &fmu, &whole, Some(2), None, false).unwrap();
    assert_eq!(summary.runs, 10);
    let mut masses = Vec::new();
    let n = for_each_row(&whole.join("runs.csv"), |r| {
        assert!((0.9..=1.1).contains(&r.mass_scale), "{}", r.mass_scale);
        assert!(
            (0.95..=1.05).contains(&r.inertia_scale),
            "{}",
            r.inertia_scale
        );
        masses.push(r.mass_scale);
    })
    .unwrap();
    assert_eq!(n, 10);
    // Ten uniform draws from a continuous range: equal values would mean a repeated seed.
    masses.sort_by(f64::total_cmp);
    masses.dedup();
    assert_eq!(masses.len(), 10, "draws repeat: {masses:?}");

    let md = std::fs::read_to_string(whole.join("envelope.md")).unwrap();
    assert!(md.contains("# Monte Carlo: mc"), "{md}");
    assert!(md.contains("10 runs"), "{md}");
    // One table row per grid point, each with its 5 draws.
    assert_eq!(
        md.lines()
            .filter(|l| l.starts_with("| speed | 1 | 4 |"))
            .count(),
        2,
        "{md}"
    );

    assert_eq!(
        assert_shards_merge_to_plain(&c, &fmu, &whole, tmp.path(), 2, "envelope.md").0,
        10
    );
}

#[test]
fn bad_monte_carlo_settings_name_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let base = cosim::paths::workspace_root().join("scenarios/paper-fault.toml");
    for (bad, field) in [
        ("{ draws = 0 }", "sweep.monte_carlo.draws"),
        (
            "{ draws = 2, mass_scale = [1.2, 1.1] }",
            "sweep.monte_carlo.mass_scale",
        ),
        (
            "{ draws = 2, inertia_scale = [0.0, 1.1] }",
            "sweep.monte_carlo.inertia_scale",
        ),
    ] {
        let text = format!(
            "name = \"x\"\nbase = \"{}\"\n[sweep]\nrotors = [1]\nloss_percent = [0]\nkinds = [\"speed\"]\nallocation = [1]\nmonte_carlo = {bad}\n",
            base.display()
        );
        let path = tmp.path().join("x.toml");
        std::fs::write(&path, text).unwrap();
        let e = Campaign::load(&path, None).unwrap_err().to_string();
        assert!(e.contains(field), "{bad}: {e}");
    }
}

#[test]
fn the_motor_time_constant_axis_sets_the_plant_and_tells_the_controller() {
    use cosim::contract::StartValue;
    use quadrotor_plant::MotorModel;
    let whole = Campaign::load(
        &cosim::paths::workspace_root().join("campaigns/realistic.toml"),
        None,
    )
    .expect("valid campaign");
    let c = whole.as_sweep().expect("a sweep");
    let mut seen = Vec::new();
    for i in 0..c.len() {
        let p = c.params(i);
        let tau = p.motor_time_constant.expect("swept");
        let sc = c.scenario(&p);
        match sc.file.plant.motor {
            MotorModel::Ideal => assert_eq!(tau, 0.0, "run {i}"),
            MotorModel::FirstOrder {
                time_constant,
                time_constant_down,
                ..
            } => {
                assert_eq!(time_constant, tau, "run {i}");
                assert_eq!(time_constant_down, None, "run {i}");
            }
        }
        assert_eq!(
            sc.file.parameters.get("estimator.motor_time_constant"),
            Some(&StartValue::Real(tau)),
            "run {i}: the controller is told the plant's value"
        );
        if !seen.contains(&tau) {
            seen.push(tau);
        }
    }
    assert_eq!(seen, [0.0, 0.0125, 0.025, 0.05]);
}
