//! `rapier-plant`: runs scenarios with `FtStaController.fmu` in the loop around the rapier3d (or
//! RK4) quadrotor and writes metrics and plots.
//!
//! ```text
//! rapier-plant run SCENARIO.toml [--plant rapier|ode] [--out DIR] [--fmu PATH]
//! rapier-plant paper [--plant rapier|ode] [--out DIR] [--fmu PATH]
//! ```

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use cosim::files::write_atomic;
use cosim::paths;
use cosim::scenario::Scenario;
use cosim::Outcome;
use fmi_import::{ffi, Fmu};
use quadrotor_plant::{build_plant, PlantKind};
use rapier_plant::campaign::{Campaign, KindName};
use rapier_plant::metrics::{self, RunMetrics};
use rapier_plant::output;
use rapier_plant::realistic;

#[derive(Parser)]
#[command(
    name = "rapier-plant",
    version,
    about = "Quadrotor plant and FMI 2.0 co-simulation host for FtStaController.fmu"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args, Clone)]
struct Common {
    /// Plant integrator: rapier (rapier3d rigid body) or ode (Newton–Euler, RK4).
    #[arg(long, default_value = "rapier", value_parser = parse_plant)]
    plant: PlantKind,
    /// The controller FMU [default: $FTSTA_FMU, else target/fmu/FtStaController.fmu].
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// Echo FMU log messages of this status or worse (ok, warning, error); default error.
    #[arg(long, default_value = "error", value_parser = parse_status)]
    fmu_log: EchoLevel,
}

#[derive(Subcommand)]
enum Command {
    /// Runs a total-loss campaign (one rotor lost completely: rotor × fault time × detection ×
    /// motor lag × yaw damping × outer loop × plant) and writes runs.csv and envelope.md: `sweep`
    /// for a file of kind total-loss (the kind this command assumes when the file names none).
    TotalLoss {
        /// Campaign file (TOML), e.g. campaigns/total-loss.toml.
        campaign: PathBuf,
        /// Output folder [default: results/total-loss].
        #[arg(long)]
        out: Option<PathBuf>,
        /// The controller FMU [default: $FTSTA_FMU, else target/fmu/FtStaController.fmu].
        #[arg(long)]
        fmu: Option<PathBuf>,
    },
    /// Runs a thrust-fault detection campaign (rotor × loss level × motor lag × mass/inertia
    /// mismatch, plus long fault-free runs) and writes runs.csv and detection.md: `sweep` for a
    /// file of kind detection (the kind this command assumes when the file names none).
    Detection {
        /// Campaign file (TOML), e.g. campaigns/thrust-detection.toml.
        campaign: PathBuf,
        /// Output folder [default: results/thrust-detection].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Plant integrator, overriding the campaign's: ode (RK4, the default) or rapier.
        #[arg(long, value_parser = parse_plant)]
        plant: Option<PlantKind>,
        /// The controller FMU [default: $FTSTA_FMU, else target/fmu/FtStaController.fmu].
        #[arg(long)]
        fmu: Option<PathBuf>,
    },
    /// Runs one scenario and writes its results folder.
    Run {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Results folder [default: results/<scenario name>-<plant>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Also write flight.gif, an animation of the path (6 s, 640 × 320).
        #[arg(long)]
        gif: bool,
        #[command(flatten)]
        common: Common,
    },
    /// Runs paper-nominal, paper-fault and the fault-unaware contrast, then the realistic
    /// profile (realistic-nominal, -fault, -fault-unaware); prints and writes a summary table
    /// (results/paper/summary.md) and the realistic targets (results/paper/realistic.md).
    Paper {
        /// Results folder [default: results/paper].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Folder holding the scenario files [default: ./scenarios, else the repository's].
        #[arg(long)]
        scenarios: Option<PathBuf>,
        #[command(flatten)]
        common: Common,
    },
    /// Measures per-step costs and closed-loop throughput (host with each plant, fmpy) and
    /// prints them with their ratios (rapier_plant::bench).
    Bench(BenchArgs),
    /// Runs a campaign of any kind (sweep, total-loss, detection), or one shard of it, in
    /// parallel (rapier_plant::campaign).
    Sweep(SweepArgs),
    /// Joins shard folders of one campaign into the files a single sweep writes.
    Merge(MergeArgs),
    /// Runs a campaign on a Slurm cluster as a job array of shards and a merge job
    /// (rapier_plant::slurm), and reports on it.
    Slurm {
        #[command(subcommand)]
        command: rapier_plant::slurm::SlurmCommand,
    },
    /// Runs an SSP archive (controller, plant and reference FMUs) with a Jacobi (fmpy's or
    /// libcosim's) or a Gauss–Seidel master; prints steps, real-time factor and peak tracking errors.
    Ssp {
        /// The .ssp archive.
        ssp: PathBuf,
        /// jacobi (fmpy's algorithm), initialized-jacobi (libcosim's) or gauss-seidel (the
        /// built-in run's sequence).
        #[arg(long, default_value = "gauss-seidel")]
        master: cosim::ssp::Master,
        /// Stop time, s [default: the SSD's DefaultExperiment stopTime].
        #[arg(long)]
        stop_time: Option<f64>,
        /// Communication step, s [default: the smallest stepSize the FMUs declare].
        #[arg(long)]
        step: Option<f64>,
        /// Write every connector per step to this CSV (time at the start of each step).
        #[arg(long)]
        out: Option<PathBuf>,
        /// `component.variable=value`, set after the archive's parameter set (repeatable), e.g.
        /// `plant.plant=1` for the RK4 plant.
        #[arg(long = "set")]
        set: Vec<cosim::ssp::Parameter>,
    },
    /// Writes the SSP archive of a scenario from the FMUs in a folder (used by `cargo xtask fmu`);
    /// refuses, naming the field, what the three FMUs cannot carry (a disturbance, a delayed
    /// k_ext, the quaternion attitude input, a step other than the FMUs').
    SspWrite {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Folder with FtStaController.fmu, QuadrotorPlant.fmu and Reference.fmu [default: target/fmu].
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
        /// The archive to write [default: target/ssp/<ScenarioName>.ssp].
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(clap::Args)]
struct BenchArgs {
    /// Also print the figures as one JSON object on the last line.
    #[arg(long)]
    json: bool,
    /// Scenario [default: scenarios/paper-fault.toml]; its [parameters] may set only
    /// `allocation`, since the library replays run the library's default configuration.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// The controller FMU [default: $FTSTA_FMU, else target/fmu/FtStaController.fmu].
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// Python with fmpy for the fmpy-driven loop [default: .venv/bin/python of the repository].
    #[arg(long)]
    python: Option<PathBuf>,
}

#[derive(clap::Args)]
struct SweepArgs {
    /// Campaign file (TOML), e.g. campaigns/single-rotor.toml.
    campaign: PathBuf,
    /// Output folder [default: results/campaign-<name>, with -shard-K-of-N for a shard].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
    /// Run only runs i with i mod N = K - 1 (for job arrays), e.g. 3/8.
    #[arg(long)]
    shard: Option<rapier_plant::campaign::Shard>,
    /// Plant, overriding the campaign's (rapier or ode).
    #[arg(long, value_parser = parse_plant)]
    plant: Option<PlantKind>,
    /// The controller FMU [default: $FTSTA_FMU, else target/fmu/FtStaController.fmu].
    #[arg(long)]
    fmu: Option<PathBuf>,
}

#[derive(clap::Args)]
struct MergeArgs {
    /// Shard folders (outputs of `sweep --shard K/N`).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

fn parse_plant(s: &str) -> Result<PlantKind, String> {
    s.parse::<PlantKind>().map_err(|e| e.to_string())
}

/// FMU messages echoed to stderr: this status or worse, or none.
#[derive(Debug, Clone, Copy)]
struct EchoLevel(Option<ffi::Fmi2Status>);

fn parse_status(s: &str) -> Result<EchoLevel, String> {
    Ok(EchoLevel(match s {
        "none" | "off" => None,
        "ok" | "all" => Some(ffi::status::OK),
        "warning" => Some(ffi::status::WARNING),
        "error" => Some(ffi::status::ERROR),
        _ => return Err(format!("`{s}`: allowed none, ok, warning, error")),
    }))
}

fn load_fmu(given: Option<&Path>) -> Result<Fmu, String> {
    let path = paths::controller_fmu(given);
    if !path.is_file() {
        return Err(format!(
            "no FMU at `{}`: run `cargo xtask fmu` to build it (or pass --fmu PATH / set FTSTA_FMU)",
            path.display()
        ));
    }
    Fmu::load(&path).map_err(|e| e.to_string())
}

fn progress_bar(steps: usize, label: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(steps as u64), ProgressDrawTarget::stderr());
    // indicatif draws nothing when stderr is not a terminal, so CI logs stay clean.
    bar.set_style(
        ProgressStyle::with_template("{prefix:>28} [{bar:40}] {percent:>3}% {elapsed_precise}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(label.to_string());
    bar
}

/// Runs one scenario and writes its folder; returns its metrics.
fn run_one(
    fmu: &Fmu,
    scenario: &Scenario,
    common: &Common,
    out: &Path,
) -> Result<RunMetrics, String> {
    run_one_with_record(fmu, scenario, common, out).map(|(m, _)| m)
}

/// [`run_one`], also returning the run's record.
fn run_one_with_record(
    fmu: &Fmu,
    scenario: &Scenario,
    common: &Common,
    out: &Path,
) -> Result<(RunMetrics, cosim::RunRecord), String> {
    let mut plant = build_plant(
        common.plant,
        &scenario.file.plant,
        &scenario.file.initial_state,
    )
    .map_err(|e| format!("scenario `{}`: {e}", scenario.name))?;
    let bar = progress_bar(
        scenario.steps,
        &format!("{} ({})", scenario.name, common.plant),
    );
    let tick = |done: usize| {
        if done.is_multiple_of(100) {
            bar.set_position(done as u64);
        }
    };
    let watch = cosim::Watch {
        echo_from: common.fmu_log.0,
        progress: Some(&tick),
    };
    let record = cosim::run(fmu, plant.as_mut(), scenario, watch)
        .map_err(|e| format!("scenario `{}`: {e}", scenario.name))?;
    bar.finish_and_clear();
    let m = metrics::measure(scenario, common.plant.name(), &record);
    output::write_results(out, scenario, &record, &m).map_err(|e| e.to_string())?;
    if let Outcome::Crashed { time, reason } = &m.outcome {
        eprintln!("{}: crashed at {time:.3} s: {reason}", scenario.name);
    }
    Ok((m, record))
}

/// The realistic profile: realistic-nominal, -fault and -fault-unaware into the summary, and
/// the targets on realistic-fault (with its noise-free and 50 ms-motor variants) as Markdown.
fn realistic_runs(
    fmu: &Fmu,
    dir: &Path,
    common: &Common,
    out: &Path,
    runs: &mut Vec<RunMetrics>,
) -> Result<String, String> {
    let load =
        |name: &str| Scenario::load(&dir.join(format!("{name}.toml"))).map_err(|e| e.to_string());
    let figures = |sc: &Scenario, runs: &mut Vec<RunMetrics>, keep: bool| {
        let (m, record) = run_one_with_record(fmu, sc, common, &out.join(&sc.name))?;
        let f = realistic::RealisticFigures::of(sc, &record, sc.file.plant.params.omega_max);
        if keep {
            runs.push(m);
        }
        Ok::<_, String>(f)
    };
    figures(&load("realistic-nominal")?, runs, true)?;
    let fault_scenario = load("realistic-fault")?;
    let fault = figures(&fault_scenario, runs, true)?;
    figures(&load("realistic-fault-unaware")?, runs, true)?;
    let noise_free = figures(&realistic::without_noise(&fault_scenario), runs, false)?;
    let slow_motors = figures(
        &realistic::with_motor_time_constant(&fault_scenario, realistic::SLOW_MOTOR_TIME_CONSTANT),
        runs,
        false,
    )?;
    let report = realistic::RealisticReport {
        fault,
        noise_free,
        slow_motors,
    };
    Ok(report.to_markdown())
}

fn scenarios_dir(given: Option<&Path>) -> PathBuf {
    if let Some(p) = given {
        return p.to_path_buf();
    }
    let local = PathBuf::from("scenarios");
    if local.join("paper-nominal.toml").is_file() {
        local
    } else {
        paths::workspace_root().join("scenarios")
    }
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |x| format!("{x:.digits$}"))
}

/// The paper summary: one row per run and channel, with the fraction of steps in which the FMU
/// reported saturation (a run that saturates most of the time must not look fine). The stepinfo
/// overshoot column is left out when no channel of any run has a step reference (on a sine it
/// measures where the sinusoid ends, not the tracking) or when it is the same number on every
/// row; each run's metrics.md keeps it.
fn summary(runs: &[RunMetrics]) -> String {
    let overshoot = |c: &metrics::ChannelMetrics| {
        c.stepinfo
            .map_or("—".into(), |s| format!("{:.2}", s.overshoot))
    };
    let rows = || runs.iter().flat_map(|r| r.channels.iter());
    let first_overshoot = rows().map(overshoot).next();
    let uniform = first_overshoot
        .as_ref()
        .is_some_and(|first| rows().all(|c| overshoot(c) == *first));
    let any_step = rows().any(|c| c.step_reference);
    let drop_overshoot = uniform || !any_step;
    let mut md = String::from(
        "# Paper scenarios: summary\n\n\
         Tracking measures of this implementation (peak |error| as % of the reference amplitude, \
         RMS error, last time |error| > 2 % of the amplitude) and the fraction of steps in which \
         the controller reported saturation (a rotor limit or an axis given up), next to the \
         overshoot the paper reports in Tables 2–3 (labelled as the paper's). See each run's \
         metrics.md for the paper's step-response definitions applied to these sinusoids.",
    );
    if drop_overshoot {
        md.push_str(if any_step {
            " The stepinfo overshoot of the responses is the same on every row and is left to \
             metrics.md."
        } else {
            " The stepinfo overshoot of the responses is left to metrics.md: every reference \
             here is a sine, on which it measures where the sinusoid ends, not the tracking \
             (about the same number on every channel)."
        });
    }
    md.push_str("\n\n");
    let overshoot_head = if drop_overshoot {
        ""
    } else {
        " stepinfo overshoot (%) |"
    };
    md.push_str(&format!(
        "| run | plant | allocation | outcome | steps saturated (%) | channel | peak \\|e\\| (% of ampl.) | RMS error | last \\|e\\| > 2 % (s) |{overshoot_head} paper: overshoot (%) |\n"
    ));
    md.push_str(&format!(
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |{} --- |\n",
        if drop_overshoot { "" } else { " --- |" }
    ));
    for r in runs {
        let outcome = match &r.outcome {
            Outcome::Completed => "completed".to_string(),
            Outcome::Crashed { time, .. } => format!("crashed at {time:.2} s"),
        };
        for c in &r.channels {
            let overshoot_cell = if drop_overshoot {
                String::new()
            } else {
                format!(" {} |", overshoot(c))
            };
            md.push_str(&format!(
                "| {} | {} | {} | {} | {:.1} | {} | {} | {:.3e} {} | {} |{} {} |\n",
                r.scenario,
                r.plant,
                r.allocation.map_or("default".into(), |a| a.to_string()),
                outcome,
                100.0 * r.saturated_fraction,
                c.channel,
                fmt_opt(c.tracking.peak_error_pct, 2),
                c.tracking.rms_error,
                c.unit,
                match (c.tracking.scale, c.tracking.last_outside_2pct) {
                    (None, _) => "—".into(),
                    (Some(_), None) => "never".into(),
                    (Some(_), Some(t)) => format!("{t:.3}"),
                },
                overshoot_cell,
                c.paper.map_or("—".into(), |p| format!("{}", p.1)),
            ));
        }
    }
    md
}

fn main_inner() -> Result<(), String> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scenario,
            out,
            gif,
            common,
        } => {
            let sc = Scenario::load(&scenario).map_err(|e| e.to_string())?;
            let fmu = load_fmu(common.fmu.as_deref())?;
            let out = out.unwrap_or_else(|| {
                PathBuf::from("results").join(format!("{}-{}", sc.name, common.plant))
            });
            let (m, record) = run_one_with_record(&fmu, &sc, &common, &out)?;
            if gif {
                rapier_plant::plot::write_flight_gif(&out.join("flight.gif"), &sc, &record)
                    .map_err(|e| e.to_string())?;
            }
            println!("{}", m.to_markdown());
            println!("results written to {}", out.display());
            Ok(())
        }
        Command::Paper {
            out,
            scenarios,
            common,
        } => {
            let dir = scenarios_dir(scenarios.as_deref());
            let out = out.unwrap_or_else(|| PathBuf::from("results/paper"));
            let fmu = load_fmu(common.fmu.as_deref())?;
            let mut runs = Vec::new();
            for name in ["paper-nominal", "paper-fault", "paper-fault-unaware"] {
                let sc =
                    Scenario::load(&dir.join(format!("{name}.toml"))).map_err(|e| e.to_string())?;
                let m = run_one(&fmu, &sc, &common, &out.join(name))?;
                runs.push(m);
            }
            let targets = realistic_runs(&fmu, &dir, &common, &out, &mut runs)?;
            let md = summary(&runs);
            std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
            write_atomic(&out.join("summary.md"), md.as_bytes()).map_err(|e| e.to_string())?;
            println!("{md}");
            write_atomic(&out.join("realistic.md"), targets.as_bytes())
                .map_err(|e| e.to_string())?;
            println!("{targets}");
            println!("results written to {}", out.display());
            Ok(())
        }
        Command::Bench(a) => {
            let sc = a
                .scenario
                .unwrap_or_else(|| scenarios_dir(None).join("paper-fault.toml"));
            let sc = Scenario::load(&sc).map_err(|e| e.to_string())?;
            let fmu = load_fmu(a.fmu.as_deref())?;
            let opts = rapier_plant::bench::BenchOptions {
                fmu_path: paths::controller_fmu(a.fmu.as_deref()),
                repo: paths::workspace_root(),
                python: a.python,
                loop_runs: 5,
                passes: 7,
                ssp: paths::workspace_root()
                    .join("target")
                    .join("ssp")
                    .join("PaperFault.ssp"),
            };
            let report = rapier_plant::bench::measure(&fmu, &sc, &opts)?;
            println!("{}", report.to_text());
            if a.json {
                println!("{}", report.to_json());
            }
            Ok(())
        }
        Command::TotalLoss { campaign, out, fmu } => {
            let kind = KindName::TotalLoss;
            run_kind(&campaign, kind, None, out, "total-loss", fmu.as_deref())
        }
        Command::Detection {
            campaign,
            out,
            plant,
            fmu,
        } => {
            let kind = KindName::Detection;
            run_kind(
                &campaign,
                kind,
                plant,
                out,
                "thrust-detection",
                fmu.as_deref(),
            )
        }
        Command::Sweep(a) => {
            let c = Campaign::load(&a.campaign, a.plant).map_err(|e| e.to_string())?;
            let out = a.out.unwrap_or_else(|| {
                let shard = a.shard.map_or(String::new(), |s| {
                    format!("-shard-{}-of-{}", s.index, s.count)
                });
                PathBuf::from("results").join(format!("campaign-{}{shard}", c.name))
            });
            run_campaign(&c, a.fmu.as_deref(), &out, a.threads, a.shard)
        }
        Command::Ssp {
            ssp,
            master,
            stop_time,
            step,
            out,
            set,
        } => {
            use cosim::ssp;
            let opts = ssp::RunOptions {
                master,
                stop_time,
                step,
            };
            let run = ssp::run_with(&ssp, &opts, &set).map_err(|e| e.to_string())?;
            println!(
                "{}: {} steps of {} s with the {master:?} master in {:.3} s: {:.0}x real time",
                ssp.display(),
                run.time.len(),
                run.step,
                run.wall_seconds,
                run.real_time_factor()
            );
            for (c, peak) in run.peak_errors_pct() {
                println!("  {c:>5}: peak |reference - measured| = {peak:.3} % of the reference's half range");
            }
            if let Some(out) = out {
                write_atomic(&out, run.to_csv().as_bytes()).map_err(|e| e.to_string())?;
                println!("wrote {}", out.display());
            }
            Ok(())
        }
        Command::SspWrite {
            scenario,
            fmu_dir,
            out,
        } => {
            use cosim::ssp;
            let sc = Scenario::load(&scenario).map_err(|e| e.to_string())?;
            let root = paths::workspace_root();
            let fmu_dir = fmu_dir.unwrap_or_else(|| root.join("target").join("fmu"));
            let out = out.unwrap_or_else(|| {
                root.join("target")
                    .join("ssp")
                    .join(format!("{}.ssp", ssp::archive_name(&sc)))
            });
            ssp::write_scenario_archive(&sc, &fmu_dir, &out)
                .map_err(|e| format!("{}: not written as an SSP: {e}", scenario.display()))?;
            println!("wrote {}", out.display());
            Ok(())
        }
        Command::Slurm { command } => {
            let program = std::env::current_exe()
                .map_err(|e| format!("cannot find this program's path: {e}"))?;
            rapier_plant::slurm::run_command(&command, &program).map_err(|e| e.to_string())
        }
        Command::Merge(a) => {
            let n = rapier_plant::campaign::merge(&a.dirs, &a.out).map_err(|e| e.to_string())?;
            println!("{n} runs merged into {}", a.out.display());
            Ok(())
        }
    }
}

/// `sweep` (and its aliases `total-loss`, `detection`): the campaign, or one shard of it, into
/// `out`, with a summary line.
/// `total-loss` and `detection`: a campaign file of `kind` (of that kind when it names none;
/// another kind refused) run into `out` [default: results/<default_out>].
fn run_kind(
    campaign: &Path,
    kind: KindName,
    plant: Option<PlantKind>,
    out: Option<PathBuf>,
    default_out: &str,
    fmu: Option<&Path>,
) -> Result<(), String> {
    let c = Campaign::load_as(campaign, kind, Some(kind), plant).map_err(|e| e.to_string())?;
    let out = out.unwrap_or_else(|| PathBuf::from("results").join(default_out));
    run_campaign(&c, fmu, &out, None, None)
}

fn run_campaign(
    c: &Campaign,
    fmu: Option<&Path>,
    out: &Path,
    threads: Option<usize>,
    shard: Option<rapier_plant::campaign::Shard>,
) -> Result<(), String> {
    use std::io::IsTerminal;
    let fmu = load_fmu(fmu)?;
    let t0 = std::time::Instant::now();
    let progress = std::io::stderr().is_terminal();
    let s = rapier_plant::campaign::sweep(c, &fmu, out, threads, shard, progress)
        .map_err(|e| e.to_string())?;
    println!(
        "{} ({} campaign): {} runs on the {} plant in {:.1} s ({} threads): {} survived, {} {}; peak resident memory {}",
        c.name,
        c.kind_name(),
        s.runs,
        c.plants(),
        t0.elapsed().as_secs_f64(),
        threads.unwrap_or_else(rayon::current_num_threads),
        s.survived,
        s.passed,
        c.passed_means(),
        rapier_plant::campaign::peak_resident_kib()
            .map_or("unknown".to_string(), |k| format!("{:.1} MiB", k as f64 / 1024.0))
    );
    if !s.complete {
        println!("shard written; join the shards with `rapier-plant merge DIR... --out OUT`");
    }
    println!("results written to {}", out.display());
    Ok(())
}

fn main() -> ExitCode {
    match main_inner() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rapier-plant: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    #[test]
    fn the_command_line_definition_is_consistent() {
        super::Cli::command().debug_assert();
    }
}
