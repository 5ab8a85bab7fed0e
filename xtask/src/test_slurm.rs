//! The Slurm stage of `cargo xtask test`: a one-node Slurm cluster started from Debian's
//! packages ([`crate::slurm_cluster`]), `tests/slurm/campaign.toml` run through `rapier-plant
//! slurm submit` as a job array of 4 shards and a merge job, its merged runs.csv compared byte
//! for byte with a plain `sweep`; then one array task cancelled mid-run (`scancel JOB_TASK`),
//! `--wait` must fail naming it, `--resume` must rerun only it and give the same bytes again;
//! the cluster stopped (also when a check fails: [`Cluster`] stops on drop).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

use super::{bin_dir, not_run, section, suite, SuiteResult, Tally};
use crate::slurm_cluster::{self, Cluster};

/// Shards of the test campaign, and the one whose task is cancelled (it starts once the first
/// two have finished on a 2-core node, so the others are done by then or nearly).
const SHARDS: usize = 4;
const CANCELLED: usize = 3;

/// Runs the stage into `results` (skipped, with the reason, where the cluster cannot run).
pub(super) fn stage(results: &mut Vec<SuiteResult>, fmu_built: bool, fmu: &Path) {
    section("Slurm: a sharded campaign on a one-node cluster (tests/slurm)");
    if !fmu_built {
        return not_run(results, "slurm", "the FMU did not build");
    }
    if let Err(why) = slurm_cluster::available() {
        println!("SKIP the Slurm stage: {why}");
        results.push(SuiteResult {
            name: "slurm",
            tally: Tally {
                skipped: 1,
                ..Tally::default()
            },
            elapsed: Duration::ZERO,
            note: format!("skipped: {why}"),
        });
        return;
    }
    suite(results, "slurm", || run(fmu));
}

/// Installs the cluster's Debian packages when they are missing and can be installed (the
/// stage itself says why when the cluster cannot run here); the setup calls it while the
/// test build compiles.
pub(super) fn install() {
    let _ = slurm_cluster::available();
}

/// The stage alone (`cargo xtask slurm-cluster test`), on the binaries and FMU of an earlier
/// test build (`cargo xtask test`, or its build step).
pub(crate) fn run_alone() -> Result<(), String> {
    let mut results = Vec::new();
    stage(&mut results, true, &super::fmu_path());
    let r = &results[0];
    println!(
        "slurm: {} passed, {} failed, {} skipped in {:.1} s  {}",
        r.tally.passed,
        r.tally.failed,
        r.tally.skipped,
        r.elapsed.as_secs_f64(),
        r.note
    );
    if r.tally.failed > 0 {
        Err(format!("{} failed", r.tally.failed))
    } else {
        Ok(())
    }
}

fn read(p: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()))
}

fn show(what: &str, o: &Output) {
    println!("-- {what}: {}", o.status);
    print!("{}", String::from_utf8_lossy(&o.stdout));
    eprint!("{}", String::from_utf8_lossy(&o.stderr));
}

fn output(cmd: &mut Command) -> Result<Output, String> {
    cmd.stdin(Stdio::null())
        .output()
        .map_err(|e| format!("cannot start {cmd:?}: {e}"))
}

fn mtime(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).ok()?.modified().ok()
}

/// The array job id of the first submission recorded in `out`.
fn array_job(out: &Path) -> Option<String> {
    let text = std::fs::read_to_string(out.join("slurm/submissions.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["submissions"][0]["array_job"].as_str().map(String::from)
}

fn run(fmu: &Path) -> Result<(Tally, String), String> {
    let started = Instant::now();
    let work = crate::target_dir().join("slurm-test");
    if work.exists() {
        std::fs::remove_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
    }
    std::fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
    let campaign = crate::root().join("tests/slurm/campaign.toml");
    let host = bin_dir().join("rapier-plant");
    let mut tally = Tally::default();
    let mut check = |ok: bool, what: &str| {
        if ok {
            tally.passed += 1;
            println!("PASS {what}");
        } else {
            tally.failed += 1;
            println!("FAIL {what}");
        }
    };

    let mut cluster = Cluster::start(&work.join("cluster"))?;
    println!(
        "one-node cluster up in {:.1} s ({})",
        started.elapsed().as_secs_f64(),
        cluster.conf().display()
    );
    let submit = |out: &Path| {
        let mut c = cluster.command(&host);
        c.args(["slurm", "submit"])
            .arg(&campaign)
            .args(["--shards", &SHARDS.to_string(), "--out"])
            .arg(out)
            .arg("--fmu")
            .arg(fmu);
        c
    };

    // The reference: a plain sweep on the node's cores.
    let plain = work.join("plain");
    let o = output(
        Command::new(&host)
            .arg("sweep")
            .arg(&campaign)
            .args(["--threads", "2", "--out"])
            .arg(&plain)
            .arg("--fmu")
            .arg(fmu),
    )?;
    show("plain sweep", &o);
    if !o.status.success() {
        return Err("the plain sweep failed".into());
    }
    let reference = read(&plain.join("runs.csv"))?;

    // 1. The whole campaign through the cluster.
    let whole = work.join("whole");
    let o = output(submit(&whole).arg("--wait"))?;
    show("slurm submit --wait", &o);
    check(
        o.status.success() && read(&whole.join("runs.csv")).ok() == Some(reference.clone()),
        "slurm submit --shards 4 --wait: exit 0, merged runs.csv byte-identical to a plain sweep",
    );

    // 2. One array task cancelled while it runs.
    let lost = work.join("lost");
    let waiting = submit(&lost)
        .arg("--wait")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start slurm submit: {e}"))?;
    let t0 = Instant::now();
    let mut task = None;
    while t0.elapsed() < Duration::from_secs(120) {
        if let Some(job) = array_job(&lost) {
            let id = format!("{job}_{CANCELLED}");
            let o = output(
                cluster
                    .command("squeue")
                    .args(["-h", "-r", "-j", &id, "-o", "%T"]),
            )?;
            if String::from_utf8_lossy(&o.stdout).trim() == "RUNNING" {
                task = Some(id);
                break;
            }
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let Some(task) = task else {
        return Err(format!("array task {CANCELLED} never ran within 120 s"));
    };
    // Long enough for the task to have started its runs, far shorter than a shard (about
    // 1.5 s on an idle machine, tests/slurm/campaign.toml; longer under load).
    std::thread::sleep(Duration::from_millis(200));
    let o = output(cluster.command("scancel").arg(&task))?;
    show(&format!("scancel {task}"), &o);
    let o = waiting
        .wait_with_output()
        .map_err(|e| format!("waiting for slurm submit: {e}"))?;
    show("slurm submit --wait (task cancelled)", &o);
    let err = String::from_utf8_lossy(&o.stderr);
    check(
        !o.status.success() && err.contains(&format!("shard {CANCELLED}/{SHARDS}: failed")),
        &format!(
            "--wait exits non-zero and names shard {CANCELLED}/{SHARDS} after `scancel {task}`"
        ),
    );
    let o = output(cluster.command(&host).args(["slurm", "status"]).arg(&lost))?;
    show("slurm status", &o);
    let text = String::from_utf8_lossy(&o.stdout);
    check(
        o.status.success()
            && text.contains(&format!(
                "{} done, 0 running, 0 pending, 1 failed, 0 missing",
                SHARDS - 1
            ))
            && text.contains("merged: no"),
        "slurm status: 3 shards done, 1 failed, not merged",
    );
    let finished: Vec<(PathBuf, Option<SystemTime>)> = (1..=SHARDS)
        .filter(|&k| k != CANCELLED)
        .map(|k| {
            let p = lost.join(format!("shards/{k}-of-{SHARDS}/campaign.json"));
            let t = mtime(&p);
            (p, t)
        })
        .collect();

    // 3. Resumed: only the lost shard again, then the merge.
    let o = output(submit(&lost).args(["--resume", "--wait"]))?;
    show("slurm submit --resume --wait", &o);
    let out = String::from_utf8_lossy(&o.stdout);
    check(
        o.status.success()
            && out.contains(&format!("(1 of {SHARDS} shards: {CANCELLED})"))
            && read(&lost.join("runs.csv")).ok() == Some(reference),
        "--resume submits only the lost shard; merged runs.csv byte-identical to a plain sweep again",
    );
    check(
        finished.iter().all(|(p, t)| t.is_some() && mtime(p) == *t),
        "the finished shards were not run again (their campaign.json untouched)",
    );

    let stopped = cluster.stop();
    check(stopped.is_ok(), "the cluster's daemons stopped");
    if let Err(e) = stopped {
        println!("{e}");
    }
    Ok((
        tally,
        format!(
            "{:.0} s, cluster start and stop included",
            started.elapsed().as_secs_f64()
        ),
    ))
}
