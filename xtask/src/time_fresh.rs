//! `cargo xtask time-fresh`: what a new user waits for. Clones the repository's committed
//! `HEAD` into a scratch folder, then runs there, as a user would from the README:
//!
//! 1. `cargo xtask paper` (fresh clone: nothing built; crates already in cargo's download
//!    cache are used, so no download is timed),
//! 2. `cargo xtask paper` again after touching one file of the control library
//!    (`ftsta-control/src/lib.rs`: its mtime, which is what cargo's fingerprint sees),
//! 3. `cargo xtask test`,
//!
//! and prints each command's wall time, the CPU time of everything it started (user + system,
//! from `/proc/self/stat`: on a shared machine wall time depends on the load, CPU time much
//! less), the load average before and after, and the time of every stage the tasks report
//! ([`crate::report_stage`] lines). Whatever a command spends outside its stages (building and
//! starting xtask itself, cargo's dependency resolution) is the row `(outside the stages)`.
//!
//! `--keep` keeps the clone; `--skip-test` stops after step 2. The report is printed as
//! Markdown and written to `target/time-fresh/report.md`.

use std::fs;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use crate::{cargo, root, target_dir};

/// One timed command.
struct Timed {
    /// How the README spells it, plus the situation.
    label: String,
    wall_s: f64,
    cpu_s: f64,
    load_before: String,
    load_after: String,
    /// (stage, seconds) in the order the task printed them.
    stages: Vec<(String, f64)>,
    ok: bool,
}

/// CPU seconds (user + system) of this process's waited-for children so far.
fn children_cpu_s() -> Result<f64, String> {
    let stat = fs::read_to_string("/proc/self/stat")
        .map_err(|e| format!("cannot read /proc/self/stat (Linux only): {e}"))?;
    // Fields after the command name, which is in parentheses and may hold spaces.
    let rest = stat
        .rsplit_once(')')
        .map(|(_, r)| r)
        .ok_or("unexpected /proc/self/stat")?;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // man 5 proc: cutime and cstime are fields 16 and 17; `rest` starts at field 3.
    let ticks = |i: usize| -> Result<f64, String> {
        fields
            .get(i - 3)
            .and_then(|v| v.parse::<f64>().ok())
            .ok_or_else(|| format!("no field {i} in /proc/self/stat"))
    };
    Ok((ticks(16)? + ticks(17)?) / clock_ticks_per_s())
}

/// `getconf CLK_TCK` (100 on every Linux this runs on; asked, not assumed).
fn clock_ticks_per_s() -> f64 {
    Command::new("getconf")
        .arg("CLK_TCK")
        .output()
        .ok()
        .and_then(|o| {
            String::from_utf8_lossy(&o.stdout)
                .trim()
                .parse::<f64>()
                .ok()
        })
        .filter(|t| *t > 0.0)
        .unwrap_or(100.0)
}

fn load_average() -> String {
    fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// Reads `xtask <task>: stage <stage> took <seconds> s`.
fn parse_stage(line: &str) -> Option<(String, f64)> {
    let rest = line.strip_prefix("xtask ")?;
    let (_, rest) = rest.split_once(": stage ")?;
    let (stage, secs) = rest.rsplit_once(" took ")?;
    let secs = secs.strip_suffix(" s")?.parse().ok()?;
    Some((stage.to_string(), secs))
}

/// Runs `cargo xtask <task>` in `clone`, passing its output through, and times it.
fn time_task(label: &str, clone: &Path, task: &str) -> Result<Timed, String> {
    println!("\n==== xtask time-fresh: {label} ====");
    let load_before = load_average();
    let cpu_before = children_cpu_s()?;
    let started = Instant::now();
    let mut child = Command::new(cargo())
        .current_dir(clone)
        .args(["xtask", task])
        // The clone's own target folder, not the one of the checkout running this.
        .env_remove("CARGO_TARGET_DIR")
        .env_remove(crate::fmu::BIN_DIR_VAR)
        .env_remove("FTSTA_FMU")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start cargo xtask {task}: {e}"))?;
    let mut stages = Vec::new();
    let reader = BufReader::new(child.stdout.take().expect("stdout is piped"));
    for line in reader.lines() {
        let line = line.map_err(|e| format!("reading cargo xtask {task}: {e}"))?;
        println!("{line}");
        if let Some(stage) = parse_stage(&line) {
            stages.push(stage);
        }
    }
    let status = child
        .wait()
        .map_err(|e| format!("waiting for cargo xtask {task}: {e}"))?;
    Ok(Timed {
        label: label.to_string(),
        wall_s: started.elapsed().as_secs_f64(),
        cpu_s: children_cpu_s()? - cpu_before,
        load_before,
        load_after: load_average(),
        stages,
        ok: status.success(),
    })
}

fn report(runs: &[Timed], commit: &str, machine: &str) -> String {
    let mut s = format!(
        "# `cargo xtask time-fresh`\n\nclone of {commit}; {machine}\n\n\
         | command | stage | wall s | CPU s (all processes) | load average before → after |\n\
         | --- | --- | ---: | ---: | --- |\n"
    );
    for r in runs {
        let status = if r.ok { "" } else { " (FAILED)" };
        s += &format!(
            "| {}{status} | **total** | **{:.1}** | {:.1} | {} → {} |\n",
            r.label, r.wall_s, r.cpu_s, r.load_before, r.load_after
        );
        let mut inside = 0.0;
        for (stage, secs) in &r.stages {
            s += &format!("| | {stage} | {secs:.1} | | |\n");
            inside += secs;
        }
        s += &format!(
            "| | (outside the stages) | {:.1} | | |\n",
            (r.wall_s - inside).max(0.0)
        );
    }
    s
}

/// Runs the task; `args` are the arguments after `time-fresh`.
pub fn run(args: &[String]) -> Result<(), String> {
    let mut keep = false;
    let mut skip_test = false;
    for arg in args {
        match arg.as_str() {
            "--keep" => keep = true,
            "--skip-test" => skip_test = true,
            other => {
                return Err(format!(
                    "unexpected argument `{other}` (usage: cargo xtask time-fresh [--keep] [--skip-test])"
                ))
            }
        }
    }
    let root = root();
    let commit = Command::new("git")
        .current_dir(&root)
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .ok_or("`git rev-parse HEAD` failed: time-fresh clones the repository with git")?;
    let scratch = std::env::temp_dir().join(format!("ftsta-time-fresh-{}", std::process::id()));
    let clone: PathBuf = scratch.join("repo");
    fs::create_dir_all(&scratch)
        .map_err(|e| format!("cannot create {}: {e}", scratch.display()))?;
    println!(
        "cloning {} (HEAD {commit}; uncommitted changes are not in the clone) into {}",
        root.display(),
        clone.display()
    );
    let status = Command::new("git")
        .args(["clone", "--quiet", "--no-hardlinks"])
        .arg(&root)
        .arg(&clone)
        .status()
        .map_err(|e| format!("cannot run git clone: {e}"))?;
    if !status.success() {
        return Err(format!("git clone failed ({status})"));
    }

    let mut runs = vec![time_task(
        "`cargo xtask paper`, fresh clone",
        &clone,
        "paper",
    )?];
    // Touch, as an edit would: cargo sees the file's mtime.
    let touched = clone.join("ftsta-control/src/lib.rs");
    let text = fs::read(&touched).map_err(|e| format!("cannot read {}: {e}", touched.display()))?;
    fs::write(&touched, text).map_err(|e| format!("cannot write {}: {e}", touched.display()))?;
    runs.push(time_task(
        "`cargo xtask paper`, ftsta-control/src/lib.rs touched",
        &clone,
        "paper",
    )?);
    if !skip_test {
        runs.push(time_task(
            "`cargo xtask test`, after the two",
            &clone,
            "test",
        )?);
    }

    let machine = format!(
        "{} logical CPUs, {}",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split_once(':'))
                    .map(|(_, v)| v.trim().to_string())
            })
            .unwrap_or_else(|| "unknown CPU".into())
    );
    let text = report(&runs, &commit, &machine);
    println!("\n{text}");
    let out_dir = target_dir().join("time-fresh");
    fs::create_dir_all(&out_dir)
        .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let out = out_dir.join("report.md");
    fs::write(&out, &text).map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    println!("wrote {}", out.display());
    if keep {
        println!("kept the clone at {}", clone.display());
    } else if let Err(e) = fs::remove_dir_all(&scratch) {
        eprintln!("cannot remove {}: {e}", scratch.display());
    }
    match runs.iter().find(|r| !r.ok) {
        Some(r) => Err(format!("{} failed", r.label)),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::parse_stage;
    use std::time::Duration;

    #[test]
    fn stage_lines_are_read_back_as_written() {
        // What the tasks print, rounded to 0.1 s as printed.
        let line = crate::stage_line("paper", "build", Duration::from_millis(123_460));
        assert_eq!(parse_stage(&line), Some(("build".to_string(), 123.5)));
        assert_eq!(
            parse_stage("xtask test: stage cargo test took 31.0 s"),
            Some(("cargo test".to_string(), 31.0))
        );
        assert_eq!(parse_stage("   Compiling xtask v0.1.0"), None);
        assert_eq!(parse_stage("xtask paper: stage build took soon s"), None);
    }
}
