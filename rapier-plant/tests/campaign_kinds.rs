//! The total-loss and detection kinds on the one campaign engine: sharded in 3 and merged, the
//! runs.csv and report are byte-identical to the plain run's; the rows are the ones each run
//! gives on its own; a missing shard and a shard of another kind are refused by name.

use std::path::{Path, PathBuf};

use rapier_plant::campaign::{merge, sweep, Campaign, KindName, Shard};

mod host_common;
use host_common::{assert_shards_merge_to_plain, load_fmu as fmu, root as repo};

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Rotor 2 lost at 0.5 s in position hold, detected from the speeds or by k_ext 0 / 50 ms late,
/// two yaw dampings, 1.5 s on the RK4 plant: 6 runs.
fn total_loss(dir: &Path) -> PathBuf {
    let text = format!(
        r#"
kind = "total-loss"
name = "tiny-loss"
base = "{}"
duration = 1.5
[sweep]
rotors = [2]
fault_times = [0.5]
speed_detection = true
detection_delay = [0.0, 0.05]
motor_time_constant = [0.0]
yaw_damping = [0.0, 5e-3]
outer_loop = [1]
plants = ["ode"]
"#,
        repo().join("scenarios/total-loss-hover.toml").display()
    );
    let path = dir.join("tiny-loss.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Thrust faults of 50 and 100 % on rotors 1 and 3 at 0.3 s, 0.8 s runs, plus one fault-free run:
/// 5 runs. Written without `kind`, as today's detection files are, for the `detection` command.
fn detection(dir: &Path) -> PathBuf {
    let text = format!(
        r#"
name = "tiny-detection"
base = "{}"
fault_time = 0.3
duration = 0.8
nominal_duration = 0.8
[sweep]
rotors = [1, 3]
loss_percent = [50, 100]
motor_time_constant = [0.0]
mismatch = [1.0]
nominal_seeds = [5]
"#,
        repo()
            .join("scenarios/realistic-thrust-detected.toml")
            .display()
    );
    let path = dir.join("tiny-detection.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The plain run and three shards merged: every file of the plain run's report equal.
fn shards_and_merge_equal_the_plain_run(c: &Campaign, report: &str, tmp: &Path) {
    let fmu = fmu();
    let plain = tmp.join("plain");
    let s = sweep(c, &fmu, &plain, Some(2), None, false).unwrap();
    assert_eq!(s.runs, c.len());
    assert!(s.complete);
    let (runs, dirs) = assert_shards_merge_to_plain(c, &fmu, &plain, tmp, 3, report);
    assert_eq!(runs, c.len());
    // One row per run and a header: the CSV reader (a second parser) agrees.
    let mut r = csv::Reader::from_path(plain.join("runs.csv")).unwrap();
    let header = r.headers().unwrap().clone();
    let col = header
        .iter()
        .position(|h| h == "saturated_fraction")
        .expect("a saturated_fraction column");
    let records: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert_eq!(records.len(), c.len());
    for rec in &records {
        let f: f64 = rec[col].parse().unwrap();
        assert!((0.0..=1.0).contains(&f), "{f}");
    }
    let md = String::from_utf8(read(&plain.join(report))).unwrap();
    assert!(md.contains("saturated, % of steps (mean / max)"), "{md}");

    let e = merge(&dirs[..2], &tmp.join("two")).unwrap_err().to_string();
    assert!(e.contains("shard 3/3 is missing"), "{e}");
}

#[test]
fn a_total_loss_campaign_sharded_in_3_and_merged_equals_the_plain_run() {
    let tmp = tempfile::tempdir().unwrap();
    let path = total_loss(tmp.path());
    let c = Campaign::load(&path, None).expect("valid campaign");
    assert_eq!(c.kind_name(), KindName::TotalLoss);
    assert_eq!(c.len(), 6);
    shards_and_merge_equal_the_plain_run(&c, "envelope.md", tmp.path());
    let md = String::from_utf8(read(&tmp.path().join("plain/envelope.md"))).unwrap();
    assert!(md.contains("6 runs:"), "{md}");
}

/// Rotor 2 lost at 0.5 s in position hold, k_ext handed over 50 ms late, 25 ms motors, yaw
/// damping 0 and 2.75e-3 N·m·s, RK4 plant, 4 s: cells of the total-loss campaign. Before the
/// relaxed-hover rate loop accounted for the motor lag (crate docs of ftsta-control, (R1)–(R4))
/// the run without damping reached the ground 1.2 s after the loss; before the tilt schedule was
/// bounded by the gyroscopic coefficient ((R5)–(R6)) the damped one did, 1.65 s after it.
#[test]
fn rotor_2_lost_and_reported_50_ms_late_with_25_ms_motors_is_survived() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("late-loss.toml");
    let text = format!(
        r#"
kind = "total-loss"
name = "late-loss"
base = "{}"
duration = 4.0
[sweep]
rotors = [2]
fault_times = [0.5]
speed_detection = false
detection_delay = [0.05]
motor_time_constant = [0.025]
yaw_damping = [0.0, 2.75e-3]
outer_loop = [1]
plants = ["ode"]
"#,
        repo().join("scenarios/total-loss-hover.toml").display()
    );
    std::fs::write(&path, text).unwrap();
    let c = Campaign::load(&path, None).expect("valid campaign");
    assert_eq!(c.len(), 2);
    let out = tmp.path().join("out");
    sweep(&c, &fmu(), &out, Some(1), None, false).unwrap();
    let mut r = csv::Reader::from_path(out.join("runs.csv")).unwrap();
    let header = r.headers().unwrap().clone();
    let mut runs = 0;
    for rec in r.records() {
        let rec = rec.unwrap();
        runs += 1;
        let get = |name: &str| &rec[header.iter().position(|h| h == name).unwrap()];
        // The campaign's own targets within this run: no crash; altitude within 0.3 m from 3 s
        // after the loss; horizontal excursion ≤ 2 m; commands within [0, Ω_max].
        assert_eq!(get("outcome"), "completed", "{rec:?}");
        let altitude: f64 = get("altitude_error").parse().unwrap();
        let excursion: f64 = get("max_excursion").parse().unwrap();
        assert!(altitude <= 0.3, "altitude error {altitude} m: {rec:?}");
        assert!(excursion <= 2.0, "excursion {excursion} m: {rec:?}");
        assert_eq!(get("commands_in_range"), "true");
    }
    assert_eq!(runs, 2);
}

#[test]
fn a_detection_campaign_sharded_in_3_and_merged_equals_the_plain_run() {
    let tmp = tempfile::tempdir().unwrap();
    let path = detection(tmp.path());
    // Without `kind` the file is a sweep for `sweep` (and refused), a detection campaign for
    // the `detection` command.
    let e = Campaign::load(&path, None).unwrap_err().to_string();
    assert!(e.contains("field `"), "{e}");
    let c = Campaign::load_as(&path, KindName::Detection, Some(KindName::Detection), None)
        .expect("valid campaign");
    assert_eq!(c.len(), 5);
    shards_and_merge_equal_the_plain_run(&c, "detection.md", tmp.path());
    let rows = csv::Reader::from_path(tmp.path().join("plain/runs.csv"))
        .unwrap()
        .records()
        .map(|r| r.unwrap())
        .collect::<Vec<_>>();
    // Sweep order: rotor 1 at 50 and 100 %, rotor 3 likewise, then the fault-free run.
    let rotor_loss: Vec<(usize, f64)> = rows
        .iter()
        .map(|r| (r[0].parse().unwrap(), r[1].parse().unwrap()))
        .collect();
    assert_eq!(
        rotor_loss,
        [(1, 50.0), (1, 100.0), (3, 50.0), (3, 100.0), (0, 0.0)]
    );
}

#[test]
fn shards_of_two_kinds_do_not_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = fmu();
    let a = Campaign::load(&total_loss(tmp.path()), None).unwrap();
    let b = Campaign::load_as(&detection(tmp.path()), KindName::Detection, None, None).unwrap();
    let (da, db) = (tmp.path().join("a"), tmp.path().join("b"));
    sweep(
        &a,
        &fmu,
        &da,
        Some(1),
        Some(Shard { index: 1, count: 3 }),
        false,
    )
    .unwrap();
    sweep(
        &b,
        &fmu,
        &db,
        Some(1),
        Some(Shard { index: 2, count: 3 }),
        false,
    )
    .unwrap();
    let e = merge(&[da, db.clone()], &tmp.path().join("m"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("another campaign") && e.contains(&db.display().to_string()),
        "{e}"
    );
    // The `total-loss` command refuses a detection file instead of misreading it.
    let e = Campaign::load_as(
        &tmp.path().join("tiny-detection.toml"),
        KindName::TotalLoss,
        Some(KindName::TotalLoss),
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("field `"), "{e}");
}
