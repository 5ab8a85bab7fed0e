//! The fault campaign: results identical whatever the thread count, `--shard K/N` + `merge`
//! byte-identical to a single run, refusals of incomplete or mixed merges, a crash recorded in
//! its row while the campaign goes on, and the streamed per-run measures against the host's
//! own metrics on the kept time series (a second implementation).

use std::path::{Path, PathBuf};

use cosim::contract::Allocation;
use quadrotor_plant::{build_plant, FaultKind, PlantKind};
use rapier_plant::campaign::RunOutcome;
use rapier_plant::campaign::{merge, read_rows, run_one, sweep, Campaign, Kind, Shard};
use rapier_plant::metrics;

mod host_common;
use host_common::{load_fmu as fmu, root as repo};

/// A tiny campaign: rotor 2, losses 0 / 60 / 100 %, speed and thrust faults, allocation 0 and
/// 1, two sensor-noise settings (so per-run seeds matter), 6 s on the RK4 plant: 24 runs.
fn tiny(dir: &Path) -> Campaign {
    let base = repo().join("scenarios/paper-fault.toml");
    let text = format!(
        r#"
name = "tiny"
base = "{}"
plant = "ode"
duration = 6.0
transient = 1.0
seed = 7
[sweep]
rotors = [2]
loss_percent = [0, 60, 100]
kinds = ["speed", "thrust"]
allocation = [0, 1]
sensor_noise = [{{}}, {{ euler = 1e-3, body_rates = 1e-2 }}]
"#,
        base.display()
    );
    let path = dir.join("tiny.toml");
    std::fs::write(&path, &text).unwrap();
    Campaign::load(&path, None).expect("valid campaign")
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn threads_and_shards_give_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = fmu();
    let c = tiny(tmp.path());
    assert_eq!(c.len(), 24);
    let one = tmp.path().join("one");
    let two = tmp.path().join("two");
    let s1 = sweep(&c, &fmu, &one, Some(1), None, false).unwrap();
    sweep(&c, &fmu, &two, Some(2), None, false).unwrap();
    assert_eq!(s1.runs, 24);
    assert!(s1.complete);
    for f in ["runs.csv", "envelope.md", "campaign.json"] {
        assert!(
            read(&one.join(f)) == read(&two.join(f)),
            "{f} differs with 1 and 2 threads"
        );
    }
    let md = String::from_utf8(read(&one.join("envelope.md"))).unwrap();
    assert!(
        md.contains("| saturated, % of steps (mean / max) |"),
        "{md}"
    );

    let a = tmp.path().join("shard1");
    let b = tmp.path().join("shard2");
    // Shard `index` of 2 into `dir` on `threads` threads.
    let half = |dir: &Path, threads: usize, index: usize| {
        let shard = Shard { index, count: 2 };
        sweep(&c, &fmu, dir, Some(threads), Some(shard), false).unwrap()
    };
    let sa = half(&a, 2, 1);
    let sb = half(&b, 1, 2);
    assert_eq!(sa.runs + sb.runs, 24);
    assert!(!sa.complete && !a.join("envelope.md").exists());
    let merged = tmp.path().join("merged");
    // Shard order on the command line does not matter.
    assert_eq!(merge(&[b.clone(), a.clone()], &merged).unwrap(), 24);
    for f in ["runs.csv", "envelope.md", "campaign.json"] {
        assert!(
            read(&one.join(f)) == read(&merged.join(f)),
            "{f}: merge differs from a single run"
        );
    }
    // One heat map per noise variant (v1, v2), fault kind and allocation mode; drawn from the
    // same rows, so the same pixels.
    for f in [
        "heatmap-speed-alloc0-v1.png",
        "heatmap-thrust-alloc1-v2.png",
    ] {
        assert!(
            read(&one.join(f)) == read(&merged.join(f)),
            "{f} differs after merge"
        );
    }

    // Noise variants differ (the seeds are used), and rows are in run order.
    let rows = read_rows(&one.join("runs.csv")).unwrap();
    assert!(rows.windows(2).all(|w| w[0].run + 1 == w[1].run));
    let quiet = rows
        .iter()
        .find(|r| r.noise == 0 && r.loss_pct == 0.0)
        .unwrap();
    let noisy = rows
        .iter()
        .find(|r| {
            r.noise == 1
                && r.loss_pct == 0.0
                && r.kind == quiet.kind
                && r.allocation == quiet.allocation
        })
        .unwrap();
    assert_ne!(quiet.peak_phi, noisy.peak_phi);

    // Refusals: a shard missing, a shard given twice, another campaign's folder, a shard whose
    // rows were cut short or changed after it finished.
    let refusal = |shards: &[PathBuf], out: &str| {
        merge(shards, &tmp.path().join(out))
            .unwrap_err()
            .to_string()
    };
    let e = refusal(std::slice::from_ref(&a), "x");
    assert!(e.contains("shard 2/2 is missing"), "{e}");
    let e = refusal(&[a.clone(), a.clone()], "y");
    assert!(e.contains("shard 1/2 is given twice"), "{e}");
    let csv = read(&b.join("runs.csv"));
    let text = String::from_utf8(csv.clone()).unwrap();
    let cut = text.trim_end().rsplit_once('\n').unwrap().0.to_string() + "\n";
    std::fs::write(b.join("runs.csv"), &cut).unwrap();
    let e = refusal(&[a.clone(), b.clone()], "w");
    assert!(
        e.contains("(shard 2/2) is incomplete: runs.csv holds 11 rows, campaign.json records 12"),
        "{e}"
    );
    // Same row count, one digit changed: only the checksum sees it.
    let changed = text.replacen(",0,", ",9,", 1);
    assert_ne!(changed, text);
    std::fs::write(b.join("runs.csv"), &changed).unwrap();
    let e = refusal(&[a.clone(), b.clone()], "v");
    assert!(
        e.contains("(shard 2/2) is incomplete: runs.csv has checksum"),
        "{e}"
    );
    std::fs::write(b.join("runs.csv"), &csv).unwrap();
    let mut other = tiny(tmp.path());
    let Kind::Sweep(sweep_kind) = &mut other.kind else {
        panic!("a sweep")
    };
    sweep_kind.hash = "0000000000000000".into();
    let o = tmp.path().join("other");
    sweep(
        &other,
        &fmu,
        &o,
        Some(1),
        Some(Shard { index: 2, count: 2 }),
        false,
    )
    .unwrap();
    let e = refusal(&[a, o], "z");
    assert!(e.contains("another campaign"), "{e}");
}

#[test]
fn a_crash_is_recorded_and_measures_match_the_hosts_metrics() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = fmu();
    let whole = tiny(tmp.path());
    let c = whole.as_sweep().expect("a sweep");
    let rows: Vec<_> = (0..c.len())
        .map(|i| run_one(c, &fmu, &c.params(i)))
        .collect();

    // Rotor 2 stopped (speed fault, 100 % loss) under the fault-unaware allocation brings the
    // vehicle down within the 6 s (at 4.7 s in the 10 s single-rotor campaign on this plant);
    // the row says so and the other runs went on.
    let lost = rows
        .iter()
        .find(|r| {
            r.loss_pct == 100.0
                && r.allocation == Allocation::Nominal
                && r.noise == 0
                && r.kind == FaultKind::Speed
        })
        .unwrap();
    assert_eq!(lost.outcome, RunOutcome::Crashed, "{lost:?}");
    assert_eq!(lost.reason, "ground contact");
    assert!(lost.crash_time.unwrap() < 6.0 && !lost.tracking_kept);
    assert!(rows.iter().any(|r| r.survived() && r.tracking_kept));

    // The streamed peak/RMS of a survivor against the host's `metrics::tracking` on the kept
    // time series of the same run, restricted to the same window (t ≥ fault + transient).
    // Same errors, different code and summation order: 1e-12 relative is rounding.
    let p = c.params(
        rows.iter()
            .position(|r| {
                r.loss_pct == 60.0
                    && r.kind == FaultKind::Speed
                    && r.allocation == Allocation::Estimated
                    && r.noise == 1
            })
            .unwrap(),
    );
    let row = run_one(c, &fmu, &p);
    let sc = c.scenario(&p);
    let mut plant = build_plant(PlantKind::Ode, &sc.file.plant, &sc.file.initial_state).unwrap();
    let rec = cosim::run(&fmu, plant.as_mut(), &sc, cosim::Watch::default()).unwrap();
    let window: Vec<_> = rec.samples.iter().filter(|s| s.t >= 1.0 - 5e-4).collect();
    let t: Vec<f64> = window.iter().map(|s| s.t).collect();
    let ours_peak = row.peaks().map(Option::unwrap);
    let ours_rms = [row.rms_z, row.rms_phi, row.rms_theta, row.rms_psi].map(Option::unwrap);
    for i in 0..4 {
        let e: Vec<f64> = window
            .iter()
            .map(|s| metrics::response(s, i) - s.reference[i])
            .collect();
        let theirs = metrics::tracking(&t, &e, None);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
        assert!(
            close(ours_peak[i], theirs.peak_error),
            "peak {i}: {} vs {}",
            ours_peak[i],
            theirs.peak_error
        );
        assert!(
            close(ours_rms[i], theirs.rms_error),
            "rms {i}: {} vs {}",
            ours_rms[i],
            theirs.rms_error
        );
    }
    // Largest rotor speed: the estimated allocation spins the weak rotor up (its command goes
    // to ≈ 1/√0.4 of the others'), so it is above hover (361.5 rad/s) and within Ω_max.
    assert!(
        row.max_rotor_speed > 361.6 && row.max_rotor_speed <= 1047.2,
        "{}",
        row.max_rotor_speed
    );

    // The streamed saturated fraction against the recorded samples' `saturated` flags of the
    // same runs (every 100 % loss: rotor 2 stopped or without thrust). Count over count, against
    // time over time: 1e-12 is rounding. A 100 % loss saturates most steps, so the check cannot
    // pass on all zeros.
    let mut most = 0.0f64;
    for (i, r) in rows.iter().enumerate().filter(|(_, r)| r.loss_pct == 100.0) {
        let sc = c.scenario(&c.params(i));
        let mut plant =
            build_plant(PlantKind::Ode, &sc.file.plant, &sc.file.initial_state).unwrap();
        let rec = cosim::run(&fmu, plant.as_mut(), &sc, cosim::Watch::default()).unwrap();
        let flagged = rec.samples.iter().filter(|s| s.outputs.saturated).count();
        let theirs = flagged as f64 / rec.samples.len() as f64;
        assert!(
            (r.saturated_fraction() - theirs).abs() <= 1e-12,
            "run {i}: {} vs {theirs}",
            r.saturated_fraction()
        );
        most = most.max(theirs);
    }
    assert!(most > 0.5, "{most}");
}

#[test]
fn bad_campaigns_name_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let base = repo().join("scenarios/paper-fault.toml");
    for (body, needle) in [
        ("rotors = [5]\nloss_percent = [0]\nkinds = [\"speed\"]\nallocation = [1]", "sweep.rotors[0]"),
        ("rotors = [1]\nloss_percent = [120]\nkinds = [\"speed\"]\nallocation = [1]", "sweep.loss_percent[0]"),
        ("rotors = [1]\nloss_percent = [0]\nkinds = [\"stuck\"]\nallocation = [1]", "sweep.kinds[0]"),
        ("rotors = [1]\nloss_percent = [0]\nkinds = [\"speed\"]\nallocation = [3]", "sweep.allocation[0]"),
        ("rotors = [1]\nloss_percent = [0]\nkinds = [\"speed\"]\nallocation = [1]\nmass_scale = [-1]", "sweep.mass_scale[0]"),
        ("rotors = []\nloss_percent = [0]\nkinds = [\"speed\"]\nallocation = [1]", "sweep.rotors"),
        ("rotors = [1]\nloss_percent = [0]\nkinds = [\"speed\"]\nallocation = [1]\ncolour = 3", "colour"),
    ] {
        let text = format!("base = \"{}\"\n[sweep]\n{body}\n", base.display());
        let e = Campaign::parse(&text, &tmp.path().join("c.toml"), None).unwrap_err().to_string();
        assert!(e.contains(needle), "`{needle}` not named in: {e}");
    }
}
