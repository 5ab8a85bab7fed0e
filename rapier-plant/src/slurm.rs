//! `rapier-plant slurm`: a campaign run as a Slurm job array, resumable after a lost task.
//!
//! `submit` writes two batch scripts into `OUT/slurm/` and hands them to `sbatch`: a job array
//! with one task per shard (task K runs `rapier-plant sweep CAMPAIGN --shard K/N --threads
//! $SLURM_CPUS_PER_TASK --out OUT/shards/K-of-N`) and a merge job that depends on it
//! (`--dependency=afterok`, `--kill-on-invalid-dep=yes`, so a failed task cancels the merge
//! instead of leaving it pending for ever) and writes the merged `runs.csv`, `campaign.json` and
//! report into `OUT`. Slurm does all the scheduling; this module only writes scripts, calls
//! `sbatch` / `squeue` / `scancel` and reads the files the tasks leave.
//!
//! Every shard's `campaign.json` records its row count and a checksum of its `runs.csv`
//! ([`crate::campaign::manifest::verify_folder`]), so a shard is "done" only when its rows are
//! all there and unchanged. `submit --resume` submits just the shards that are neither done
//! nor still queued, and a new merge job after them and any still queued.
//!
//! The tasks need the same paths on every node (a shared file system): the program, the
//! campaign file, the FMU and `OUT` are given to them as absolute paths.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};

use crate::campaign::manifest::verify_folder;
use crate::campaign::Campaign;
use quadrotor_plant::PlantKind;

/// A submission or status that cannot go on; the message says why and what to do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct SlurmError(pub String);

fn fail<T>(msg: impl Into<String>) -> Result<T, SlurmError> {
    Err(SlurmError(msg.into()))
}

/// The `slurm` subcommands.
#[derive(clap::Subcommand, Debug)]
pub enum SlurmCommand {
    /// Submits a campaign as an sbatch job array of N shards and a merge job after them.
    Submit(SubmitArgs),
    /// Shards done / running / pending / failed / missing of a submitted folder, and runs per
    /// second since the latest submission.
    Status {
        /// The folder given to `submit --out`.
        dir: PathBuf,
    },
}

/// `rapier-plant slurm submit`.
#[derive(clap::Args, Debug)]
pub struct SubmitArgs {
    /// Campaign file (TOML), e.g. campaigns/monte-carlo.toml.
    pub campaign: PathBuf,
    /// Number of shards N (array tasks 1..N; Slurm's default MaxArraySize allows up to 1000).
    #[arg(long)]
    pub shards: usize,
    /// Output folder on a file system every node sees: shards in OUT/shards, scripts and logs
    /// in OUT/slurm, the merged results in OUT.
    #[arg(long)]
    pub out: PathBuf,
    /// Block until the merge job has left the queue; exit non-zero if a task failed.
    #[arg(long)]
    pub wait: bool,
    /// Submit only the shards of OUT that are neither done nor still queued, and a new merge.
    #[arg(long)]
    pub resume: bool,
    /// Plant, overriding the campaign's (rapier or ode).
    #[arg(long, value_parser = |s: &str| s.parse::<PlantKind>().map_err(|e| e.to_string()))]
    pub plant: Option<PlantKind>,
    /// The controller FMU [default: $FTSTA_FMU, else target/fmu/FtStaController.fmu].
    #[arg(long)]
    pub fmu: Option<PathBuf>,
    /// Extra sbatch options for both jobs, after `--` (partition, time, account,
    /// --cpus-per-task, …).
    #[arg(last = true)]
    pub sbatch: Vec<String>,
}

/// What `OUT/slurm/submissions.json` records: the campaign and every submission to the folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The campaign file, absolute.
    pub campaign: PathBuf,
    /// Campaign name.
    pub name: String,
    /// Fingerprint of the campaign definition (see [`Campaign::hash`]).
    pub definition_hash: String,
    /// Runs in the whole campaign.
    pub total_runs: usize,
    /// Number of shards N.
    pub shards: usize,
    /// Plant override given to `submit`, if any.
    pub plant: Option<String>,
    /// The controller FMU the tasks load, absolute.
    pub fmu: PathBuf,
    /// The submissions, oldest first.
    pub submissions: Vec<Submission>,
}

/// One `submit`: its jobs and shards.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Submission {
    /// Job id of the array (`None` when only a merge was submitted).
    pub array_job: Option<String>,
    /// Job id of the merge job.
    pub merge_job: String,
    /// The shards K submitted as array tasks.
    pub shards: Vec<usize>,
    /// When it was submitted, s since the Unix epoch.
    pub submitted_unix: f64,
}

/// Where one shard stands.
#[derive(Debug, Clone, PartialEq)]
pub enum ShardState {
    /// Its rows are all there and match its campaign.json.
    Done {
        /// Rows written.
        runs: usize,
    },
    /// Running as array task `job`; `rows` written so far.
    Running {
        /// `ARRAY_TASK` job id.
        job: String,
        /// Rows in its partial runs.csv.
        rows: usize,
    },
    /// Queued as array task `job`, not started.
    Pending {
        /// `ARRAY_TASK` job id.
        job: String,
    },
    /// Submitted, no longer queued, not done.
    Failed {
        /// `ARRAY_TASK` job id of its latest submission.
        job: String,
        /// What its folder lacks.
        reason: String,
    },
    /// Never submitted to this folder.
    Missing,
}

/// `slurm status`: every shard of a folder and the merge.
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    /// The folder.
    pub dir: PathBuf,
    /// What the folder holds.
    pub record: Record,
    /// Shard K at index K − 1.
    pub shards: Vec<ShardState>,
    /// The merged results are in the folder.
    pub merged: bool,
    /// Merge jobs still queued (id, state).
    pub merge_queued: Vec<(String, String)>,
    /// Runs finished since the latest submission and the seconds they took (to now while
    /// anything is queued, else to the last shard's end).
    pub throughput: Option<(usize, f64)>,
}

impl Status {
    /// Counts of (done, running, pending, failed, missing) shards.
    pub fn counts(&self) -> [usize; 5] {
        let mut c = [0; 5];
        for s in &self.shards {
            c[match s {
                ShardState::Done { .. } => 0,
                ShardState::Running { .. } => 1,
                ShardState::Pending { .. } => 2,
                ShardState::Failed { .. } => 3,
                ShardState::Missing => 4,
            }] += 1;
        }
        c
    }

    /// The shards that are failed or missing.
    pub fn to_resubmit(&self) -> Vec<usize> {
        (1..=self.shards.len())
            .filter(|k| {
                matches!(
                    self.shards[k - 1],
                    ShardState::Failed { .. } | ShardState::Missing
                )
            })
            .collect()
    }

    /// Everything queued: array tasks and merge jobs.
    fn queued_jobs(&self) -> Vec<String> {
        let mut jobs: Vec<String> = self
            .shards
            .iter()
            .filter_map(|s| match s {
                ShardState::Running { job, .. } | ShardState::Pending { job } => Some(job.clone()),
                _ => None,
            })
            .collect();
        jobs.extend(self.merge_queued.iter().map(|(j, _)| j.clone()));
        jobs
    }

    /// The report `slurm status` prints.
    pub fn to_text(&self) -> String {
        let r = &self.record;
        let [done, running, pending, failed, missing] = self.counts();
        let mut t = format!(
            "{}: campaign {} ({} runs, definition {}) in {} shards\n\
             shards: {done} done, {running} running, {pending} pending, {failed} failed, {missing} missing\n",
            self.dir.display(),
            r.name,
            r.total_runs,
            r.definition_hash,
            r.shards
        );
        for (i, s) in self.shards.iter().enumerate() {
            let k = i + 1;
            match s {
                ShardState::Done { .. } | ShardState::Missing => {}
                ShardState::Running { job, rows } => t.push_str(&format!(
                    "  shard {k}/{}: running as {job}, {rows} rows so far\n",
                    r.shards
                )),
                ShardState::Pending { job } => {
                    t.push_str(&format!("  shard {k}/{}: pending as {job}\n", r.shards))
                }
                ShardState::Failed { job, reason } => t.push_str(&format!(
                    "  shard {k}/{}: failed as {job}: {reason} (log: {})\n",
                    r.shards,
                    log_path(&self.dir, job).display()
                )),
            }
        }
        if missing > 0 {
            let ks: Vec<String> = (1..=self.shards.len())
                .filter(|k| self.shards[k - 1] == ShardState::Missing)
                .map(|k| k.to_string())
                .collect();
            t.push_str(&format!("  never submitted: shards {}\n", ks.join(", ")));
        }
        for (job, state) in &self.merge_queued {
            t.push_str(&format!("merge: job {job} {}\n", state.to_lowercase()));
        }
        t.push_str(if self.merged {
            "merged: yes (runs.csv, campaign.json and the report are in the folder)\n"
        } else if self.merge_queued.is_empty() {
            "merged: no\n"
        } else {
            "merged: not yet\n"
        });
        if let Some((runs, secs)) = self.throughput {
            t.push_str(&format!(
                "throughput: {runs} runs in {secs:.1} s since the latest submission (queueing and start-up included): {:.1} runs per second\n",
                if secs > 0.0 { runs as f64 / secs } else { 0.0 }
            ));
        }
        if failed + missing > 0 && self.merge_queued.is_empty() && running + pending == 0 {
            t.push_str(&format!(
                "resubmit the failed and missing shards: rapier-plant slurm submit {} --shards {} --out {} --resume\n",
                r.campaign.display(),
                r.shards,
                self.dir.display()
            ));
        }
        t
    }
}

/// The shard folder of shard `k` of `n`.
pub fn shard_dir(out: &Path, k: usize, n: usize) -> PathBuf {
    out.join("shards").join(format!("{k}-of-{n}"))
}

fn record_path(out: &Path) -> PathBuf {
    out.join("slurm").join("submissions.json")
}

/// The log Slurm writes for an array task `JOB_K` or a merge job `JOB`.
fn log_path(out: &Path, job: &str) -> PathBuf {
    let logs = out.join("slurm").join("logs");
    match job.split_once('_') {
        Some((array, k)) => logs.join(format!("shard-{k}-job{array}.out")),
        None => logs.join(format!("merge-job{job}.out")),
    }
}

/// Reads `OUT/slurm/submissions.json`.
pub fn read_record(out: &Path) -> Result<Record, SlurmError> {
    let path = record_path(out);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        SlurmError(format!(
            "{}: {e} (is `{}` a folder given to `rapier-plant slurm submit --out`?)",
            path.display(),
            out.display()
        ))
    })?;
    serde_json::from_str(&text).map_err(|e| SlurmError(format!("{}: {e}", path.display())))
}

fn write_record(out: &Path, r: &Record) -> Result<(), SlurmError> {
    let mut text = serde_json::to_string_pretty(r)
        .map_err(|e| SlurmError(format!("submissions.json: {e}")))?;
    text.push('\n');
    cosim::files::write_atomic(&record_path(out), text.as_bytes())
        .map_err(|e| SlurmError(e.to_string()))
}

/// `s` quoted for a POSIX shell.
fn sh_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn path_text(p: &Path) -> Result<String, SlurmError> {
    p.to_str()
        .map(sh_quote)
        .ok_or_else(|| SlurmError(format!("`{}`: not valid UTF-8", p.display())))
}

/// The array task script: shard `$SLURM_ARRAY_TASK_ID` of `record.shards`.
pub fn shard_script(program: &Path, out: &Path, r: &Record) -> Result<String, SlurmError> {
    let plant = r
        .plant
        .as_deref()
        .map_or(String::new(), |p| format!(" --plant {}", sh_quote(p)));
    Ok(format!(
        "#!/bin/sh\n\
         # Written by `rapier-plant slurm submit`: shard K of {n} of campaign `{name}`, K = the\n\
         # array task id; threads = the task's CPUs.\n\
         set -eu\n\
         K=\"$SLURM_ARRAY_TASK_ID\"\n\
         exec {program} sweep {campaign} --shard \"$K/{n}\" --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" \\\n  \
         --out {shards}/\"$K-of-{n}\" --fmu {fmu}{plant}\n",
        n = r.shards,
        name = r.name,
        program = path_text(program)?,
        campaign = path_text(&r.campaign)?,
        shards = path_text(&out.join("shards"))?,
        fmu = path_text(&r.fmu)?,
    ))
}

/// The merge job script: every shard folder joined into `out`.
pub fn merge_script(program: &Path, out: &Path, r: &Record) -> Result<String, SlurmError> {
    let mut dirs = String::new();
    for k in 1..=r.shards {
        dirs.push_str(&format!(
            " \\\n  {}",
            path_text(&shard_dir(out, k, r.shards))?
        ));
    }
    Ok(format!(
        "#!/bin/sh\n\
         # Written by `rapier-plant slurm submit`: the {n} shards of campaign `{name}` merged.\n\
         set -eu\n\
         exec {program} merge{dirs} \\\n  --out {out}\n",
        n = r.shards,
        name = r.name,
        program = path_text(program)?,
        out = path_text(out)?,
    ))
}

/// Array indices as sbatch's `--array` wants them: runs of consecutive shards as ranges.
pub fn array_spec(shards: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < shards.len() {
        let mut j = i;
        while j + 1 < shards.len() && shards[j + 1] == shards[j] + 1 {
            j += 1;
        }
        parts.push(if j > i {
            format!("{}-{}", shards[i], shards[j])
        } else {
            shards[i].to_string()
        });
        i = j + 1;
    }
    parts.join(",")
}

fn run_tool(cmd: &mut Command) -> Result<String, SlurmError> {
    let shown = format!("{cmd:?}");
    let out = cmd.output().map_err(|e| {
        SlurmError(format!(
            "cannot run {shown}: {e} (is Slurm installed, on PATH, and SLURM_CONF set where needed?)"
        ))
    })?;
    if !out.status.success() {
        return fail(format!(
            "{shown} failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// `sbatch --parsable …`: the job id.
fn sbatch(args: &[String], script: &Path) -> Result<String, SlurmError> {
    let text = run_tool(
        Command::new("sbatch")
            .arg("--parsable")
            .args(args)
            .arg(script),
    )?;
    // --parsable prints `id` or `id;cluster`.
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.bytes().all(|b| b.is_ascii_digit()) {
        return fail(format!("sbatch printed `{}`, not a job id", text.trim()));
    }
    Ok(id)
}

/// Every job in the queue: `ID` or `ARRAY_TASK` → state (PENDING, RUNNING, …).
fn queue() -> Result<BTreeMap<String, String>, SlurmError> {
    let text = run_tool(Command::new("squeue").args(["-h", "-r", "-o", "%i|%T"]))?;
    Ok(text
        .lines()
        .filter_map(|l| l.split_once('|'))
        .map(|(id, state)| (id.trim().to_string(), state.trim().to_string()))
        .collect())
}

fn now_unix() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

fn mtime_unix(p: &Path) -> Option<f64> {
    let t = std::fs::metadata(p).ok()?.modified().ok()?;
    Some(t.duration_since(UNIX_EPOCH).ok()?.as_secs_f64())
}

/// Rows in the partial runs.csv a running sweep streams (its temporary sibling), header not
/// counted.
fn partial_rows(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    entries
        .flatten()
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with(".runs.csv.tmp-")
        })
        .filter_map(|e| std::fs::read(e.path()).ok())
        .map(|b| b.iter().filter(|&&c| c == b'\n').count().saturating_sub(1))
        .sum()
}

/// The shard folder's state from its files alone: `Ok(runs)` when done, else why not.
fn shard_done(out: &Path, r: &Record, k: usize) -> Result<usize, String> {
    let dir = shard_dir(out, k, r.shards);
    if !dir.join("campaign.json").is_file() {
        return Err("no campaign.json (the task did not finish)".into());
    }
    let m = verify_folder(&dir).map_err(|e| e.to_string())?;
    let label = format!("{k}/{}", r.shards);
    if m.definition_hash != r.definition_hash || m.shard.as_deref() != Some(label.as_str()) {
        return Err(format!(
            "holds shard {} of definition {}, not {label} of {}",
            m.shard.as_deref().unwrap_or("(whole campaign)"),
            m.definition_hash,
            r.definition_hash
        ));
    }
    Ok(m.shard_runs.unwrap_or(0))
}

/// Where every shard of `out` stands, from its files and the queue.
pub fn status(out: &Path) -> Result<Status, SlurmError> {
    let record = read_record(out)?;
    let queue = queue()?;
    status_with(out, record, &queue)
}

fn status_with(
    out: &Path,
    record: Record,
    queue: &BTreeMap<String, String>,
) -> Result<Status, SlurmError> {
    let n = record.shards;
    let mut shards = Vec::with_capacity(n);
    for k in 1..=n {
        // The latest submission of shard k, and whether it is still queued.
        let latest = record
            .submissions
            .iter()
            .rev()
            .find_map(|s| match &s.array_job {
                Some(job) if s.shards.contains(&k) => Some(format!("{job}_{k}")),
                _ => None,
            });
        let queued = record.submissions.iter().rev().find_map(|s| {
            let job = format!("{}_{k}", s.array_job.as_ref()?);
            queue.get(&job).map(|state| (job, state.clone()))
        });
        let state = match (shard_done(out, &record, k), queued, latest) {
            (Ok(runs), None, _) => ShardState::Done { runs },
            (_, Some((job, state)), _) if state == "PENDING" => ShardState::Pending { job },
            (_, Some((job, _)), _) => ShardState::Running {
                rows: partial_rows(&shard_dir(out, k, n)),
                job,
            },
            (Err(reason), None, Some(job)) => ShardState::Failed { job, reason },
            (Err(_), None, None) => ShardState::Missing,
        };
        shards.push(state);
    }
    let merge_queued: Vec<(String, String)> = record
        .submissions
        .iter()
        .filter_map(|s| {
            queue
                .get(&s.merge_job)
                .map(|st| (s.merge_job.clone(), st.clone()))
        })
        .collect();
    let merged = verify_folder(out)
        .is_ok_and(|m| m.shard.is_none() && m.definition_hash == record.definition_hash)
        && out.join("runs.csv").is_file();
    let throughput = record.submissions.last().map(|sub| {
        let mut runs = 0;
        let mut last_end = sub.submitted_unix;
        for &k in &sub.shards {
            let dir = shard_dir(out, k, n);
            match &shards[k - 1] {
                ShardState::Done { runs: r } => {
                    let end = mtime_unix(&dir.join("campaign.json")).unwrap_or(0.0);
                    if end >= sub.submitted_unix {
                        runs += r;
                        last_end = last_end.max(end);
                    }
                }
                ShardState::Running { rows, .. } => runs += rows,
                _ => {}
            }
        }
        let anything_queued = shards
            .iter()
            .any(|s| matches!(s, ShardState::Running { .. } | ShardState::Pending { .. }));
        let end = if anything_queued {
            now_unix()
        } else {
            last_end
        };
        (runs, (end - sub.submitted_unix).max(0.0))
    });
    Ok(Status {
        dir: out.to_path_buf(),
        record,
        shards,
        merged,
        merge_queued,
        throughput,
    })
}

fn absolute(p: &Path, what: &str) -> Result<PathBuf, SlurmError> {
    std::fs::canonicalize(p).map_err(|e| SlurmError(format!("{what} `{}`: {e}", p.display())))
}

/// What `submit` did.
#[derive(Debug, Clone, PartialEq)]
pub struct Submitted {
    /// The folder, absolute.
    pub out: PathBuf,
    /// The new submission.
    pub submission: Submission,
    /// Shards already done (not resubmitted).
    pub already_done: usize,
    /// Shards still queued from earlier submissions (waited for, not resubmitted).
    pub still_queued: Vec<String>,
}

/// `rapier-plant slurm submit`: writes the scripts, submits the array of the shards to run and
/// the merge job after them, and records the submission. `program` is the `rapier-plant` the
/// tasks run.
pub fn submit(a: &SubmitArgs, program: &Path) -> Result<Option<Submitted>, SlurmError> {
    if a.shards == 0 {
        return fail("--shards 0: allowed 1 or more (one array task per shard)");
    }
    for opt in &a.sbatch {
        if [
            "--array",
            "-a",
            "--dependency",
            "-d",
            "--parsable",
            "--output",
            "-o",
        ]
        .iter()
        .any(|o| opt == o || opt.starts_with(&format!("{o}=")))
        {
            return fail(format!(
                "sbatch option `{opt}`: set by `slurm submit` itself (allowed: partition, time, account, --cpus-per-task and the like)"
            ));
        }
    }
    let campaign_path = absolute(&a.campaign, "campaign")?;
    let campaign =
        Campaign::load(&campaign_path, a.plant).map_err(|e| SlurmError(e.to_string()))?;
    if a.shards > campaign.len() {
        return fail(format!(
            "--shards {}: allowed 1 to {} (the runs of campaign `{}`)",
            a.shards,
            campaign.len(),
            campaign.name
        ));
    }
    let fmu = cosim::paths::controller_fmu(a.fmu.as_deref());
    if !fmu.is_file() {
        return fail(format!(
            "no FMU at `{}`: run `cargo xtask fmu` to build it (or pass --fmu PATH / set FTSTA_FMU)",
            fmu.display()
        ));
    }
    let fmu = absolute(&fmu, "FMU")?;
    std::fs::create_dir_all(a.out.join("slurm").join("logs"))
        .map_err(|e| SlurmError(format!("cannot create `{}`: {e}", a.out.display())))?;
    let out = absolute(&a.out, "--out")?;
    let program = absolute(program, "program")?;

    let fresh = Record {
        campaign: campaign_path,
        name: campaign.name.clone(),
        definition_hash: campaign.hash().to_string(),
        total_runs: campaign.len(),
        shards: a.shards,
        plant: a.plant.map(|p| p.name().to_string()),
        fmu,
        submissions: Vec::new(),
    };
    let (mut record, st) = if record_path(&out).is_file() {
        let old = read_record(&out)?;
        if !a.resume {
            return fail(format!(
                "`{}` already holds a submission of campaign `{}` (merge job {}): add --resume to submit what is missing, or give another --out",
                out.display(),
                old.name,
                old.submissions.last().map_or("none", |s| s.merge_job.as_str())
            ));
        }
        if old.definition_hash != fresh.definition_hash || old.shards != fresh.shards {
            return fail(format!(
                "--resume: `{}` holds campaign definition {} in {} shards, the command gives {} in {} shards (the campaign file, --plant or --shards changed): submit to another --out",
                out.display(),
                old.definition_hash,
                old.shards,
                fresh.definition_hash,
                fresh.shards
            ));
        }
        let st = status_with(&out, old.clone(), &queue()?)?;
        (old, Some(st))
    } else {
        (fresh, None)
    };

    let (to_run, already_done, still_queued) = match &st {
        None => ((1..=a.shards).collect::<Vec<_>>(), 0, Vec::new()),
        Some(st) => {
            if st.merged && st.counts()[0] == a.shards {
                return Ok(None);
            }
            let queued: Vec<String> = st
                .shards
                .iter()
                .filter_map(|s| match s {
                    ShardState::Running { job, .. } | ShardState::Pending { job } => {
                        Some(job.clone())
                    }
                    _ => None,
                })
                .collect();
            (st.to_resubmit(), st.counts()[0], queued)
        }
    };
    // A merge job still waiting on tasks of an earlier submission is replaced by the new one.
    if let Some(st) = &st {
        let pending: Vec<String> = st
            .merge_queued
            .iter()
            .filter(|(_, state)| state == "PENDING")
            .map(|(j, _)| j.clone())
            .collect();
        if !pending.is_empty() {
            run_tool(Command::new("scancel").args(&pending))?;
        }
    }
    // Leftovers of the runs being redone: partial rows of a killed task, an old merged result.
    for &k in &to_run {
        let dir = shard_dir(&out, k, a.shards);
        if let Ok(entries) = std::fs::read_dir(&dir) {
            for e in entries.flatten() {
                if e.file_name()
                    .to_string_lossy()
                    .starts_with(".runs.csv.tmp-")
                {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
    }
    for f in ["campaign.json", "runs.csv"] {
        let p = out.join(f);
        if p.exists() {
            std::fs::remove_file(&p)
                .map_err(|e| SlurmError(format!("cannot remove `{}`: {e}", p.display())))?;
        }
    }

    let slurm_dir = out.join("slurm");
    let write = |name: &str, text: String| -> Result<PathBuf, SlurmError> {
        let p = slurm_dir.join(name);
        cosim::files::write_atomic(&p, text.as_bytes()).map_err(|e| SlurmError(e.to_string()))?;
        Ok(p)
    };
    let shard_sh = write("shard.sh", shard_script(&program, &out, &record)?)?;
    let merge_sh = write("merge.sh", merge_script(&program, &out, &record)?)?;
    let logs = slurm_dir.join("logs");
    let submitted_unix = now_unix();
    let array_job = if to_run.is_empty() {
        None
    } else {
        let mut args = vec![
            format!("--array={}", array_spec(&to_run)),
            format!("--job-name={}-shards", record.name),
            format!("--output={}", logs.join("shard-%a-job%A.out").display()),
            format!("--chdir={}", out.display()),
        ];
        args.extend(a.sbatch.iter().cloned());
        Some(sbatch(&args, &shard_sh)?)
    };
    let mut after: Vec<String> = array_job.iter().cloned().collect();
    after.extend(still_queued.iter().cloned());
    let mut args = vec![
        format!("--job-name={}-merge", record.name),
        format!("--output={}", logs.join("merge-job%j.out").display()),
        format!("--chdir={}", out.display()),
        // A task that fails makes afterok impossible: cancel the merge rather than leave it
        // pending for ever.
        "--kill-on-invalid-dep=yes".to_string(),
    ];
    if !after.is_empty() {
        args.push(format!("--dependency=afterok:{}", after.join(":")));
    }
    args.extend(a.sbatch.iter().cloned());
    let merge_job = sbatch(&args, &merge_sh)?;
    let submission = Submission {
        array_job,
        merge_job,
        shards: to_run,
        submitted_unix,
    };
    record.submissions.push(submission.clone());
    write_record(&out, &record)?;
    Ok(Some(Submitted {
        out,
        submission,
        already_done,
        still_queued,
    }))
}

/// Blocks until nothing of `out` is queued any more (polling `squeue`), then returns the
/// status; an error names the shards that failed and how to resubmit them.
pub fn wait(out: &Path) -> Result<Status, SlurmError> {
    let mut interval = Duration::from_millis(250);
    loop {
        let record = read_record(out)?;
        let st = status_with(out, record, &queue()?)?;
        if st.queued_jobs().is_empty() {
            if st.merged {
                return Ok(st);
            }
            return fail(format!(
                "the campaign did not finish:\n{}",
                st.to_text().trim_end()
            ));
        }
        std::thread::sleep(interval);
        // Short polls for short campaigns, no more than one squeue a second for long ones.
        interval = (interval * 2).min(Duration::from_secs(1));
    }
}

/// Runs a `slurm` subcommand; `program` is the `rapier-plant` the tasks run.
pub fn run_command(cmd: &SlurmCommand, program: &Path) -> Result<(), SlurmError> {
    match cmd {
        SlurmCommand::Submit(a) => {
            match submit(a, program)? {
                None => {
                    println!(
                        "{}: every shard is done and merged; nothing to submit",
                        a.out.display()
                    );
                    return Ok(());
                }
                Some(s) => {
                    let sub = &s.submission;
                    match &sub.array_job {
                        Some(job) => println!(
                            "submitted array job {job} ({} of {} shards: {}) and merge job {}",
                            sub.shards.len(),
                            a.shards,
                            array_spec(&sub.shards),
                            sub.merge_job
                        ),
                        None => println!("submitted merge job {}", sub.merge_job),
                    }
                    if s.already_done > 0 {
                        println!("{} shards already done, not resubmitted", s.already_done);
                    }
                    if !s.still_queued.is_empty() {
                        println!(
                            "still queued from an earlier submission, merged after: {}",
                            s.still_queued.join(", ")
                        );
                    }
                    println!(
                        "shards in {}, logs in {}; `rapier-plant slurm status {}` shows progress",
                        s.out.join("shards").display(),
                        s.out.join("slurm").join("logs").display(),
                        s.out.display()
                    );
                }
            }
            if a.wait {
                let t0 = std::time::Instant::now();
                let st = wait(&a.out)?;
                print!("{}", st.to_text());
                println!(
                    "done in {:.1} s after the submission; results in {}",
                    t0.elapsed().as_secs_f64(),
                    a.out.display()
                );
            }
            Ok(())
        }
        SlurmCommand::Status { dir } => {
            print!("{}", status(dir)?.to_text());
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_spec_joins_consecutive_shards() {
        assert_eq!(array_spec(&[1, 2, 3, 4]), "1-4");
        assert_eq!(array_spec(&[3]), "3");
        assert_eq!(array_spec(&[1, 3, 4, 5, 8]), "1,3-5,8");
        assert_eq!(array_spec(&[]), "");
    }

    #[test]
    fn paths_are_quoted_for_the_shell() {
        assert_eq!(sh_quote("/a b/c"), "'/a b/c'");
        assert_eq!(sh_quote("it's"), r"'it'\''s'");
    }

    #[test]
    fn logs_are_found_for_tasks_and_merges() {
        let out = Path::new("/o");
        assert_eq!(
            log_path(out, "12_3"),
            Path::new("/o/slurm/logs/shard-3-job12.out")
        );
        assert_eq!(
            log_path(out, "13"),
            Path::new("/o/slurm/logs/merge-job13.out")
        );
    }
}
