//! `rapier-plant bench`: the per-step costs and closed-loop throughput, measured in one
//! process on one machine, with the ratios that stay meaningful on a noisy machine.
//!
//! - `controller_update_ns`: `FlightController::step` alone with the paper's settings (the
//!   library's default configuration, the scenario's allocation), replaying the controller
//!   inputs of the scenario's closed loop (RK4 plant), median over passes of the mean per step.
//! - `controller_update_ns_realistic`: the same replay with the controller settings of
//!   `scenarios/realistic-fault.toml` (motor model, lag compensation, computation delay,
//!   measurement filters, estimator hysteresis): what those features cost per step.
//! - `fmi_step_ns`: the same inputs through the loaded FMU's C ABI: `fmi2SetReal` (32 inputs)
//!   + `fmi2DoStep` + `fmi2GetReal` (16 outputs); `fmi_over_bare` is their ratio.
//! - The library, supervisor and FMI replays run pass by pass, interleaved, and each ratio is
//!   the median of the ratios within a pass, so a drift of the machine's speed between phases
//!   does not enter it.
//! - `supervisor_step_ns`: `Supervisor::step` around a `FlightController`, the library call the
//!   FMU's `fmi2DoStep` makes (input validation, loss detection and mode logic, then the law),
//!   on the same replay; `fmi_over_supervisor` = `fmi_step_ns / supervisor_step_ns` is the cost
//!   of the FMI layer alone for equal work. `controller_update_ns` does less than the FMU's
//!   step (no supervisor), so `fmi_over_bare` charges the supervisor to the FMI layer too.
//! - `rtf_rapier`, `rtf_ode`: the Rust host's closed loop ([`cosim::run`]: sensors, FMU,
//!   plant, samples kept), simulated s per wall s, median of several runs, one thread.
//! - `rtf_fmpy`: the same scenario with fmpy as master around the Python test plant
//!   (tests/python/bench_fmpy.py, run with the project's `.venv`); the `host_over_fmpy_*`
//!   ratios divide the host's real-time factor by it.
//!
//! - `plant_step_ns_rapier`, `plant_step_ns_ode`: the plant alone (`set_rotor_commands`,
//!   `step`, `state`, as the host calls them per step), replaying the commands that acted in
//!   the closed loop, so it flies the same trajectory (checked to the bit).
//! - `rtf_rapier_floor`, `rtf_ode_floor`: the real-time factor of a host and an FMI layer that
//!   cost nothing, `h / (plant_step_ns + supervisor_step_ns)`: the plant and the FMU's library
//!   call alone, measured in this run. No host through the FMU can beat it, so a real-time
//!   factor target above it is out of reach on this machine whatever the FMI layer and the host
//!   do.
//!
//! - `campaign_runs_per_s_per_core`, `campaign_parallel_efficiency`: [`campaign::sweep`] over
//!   a quarter of `campaigns/single-rotor.toml` (shards 1–3 of 12, ≈ 126 runs of 10 s with the
//!   RK4 plant), each shard on one thread and on all cores back to back; the efficiency is the
//!   ratio of the two throughputs per core.
//!
//! Criterion benchmarks of the same paths (with confidence intervals) are in
//! `fmu-controller/benches` and `rapier-plant/benches`.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use ftsta_control::{
    ControllerConfig, ControllerInputs, FlightController, HorizontalReference, Measurements,
    Reference, Supervisor, SupervisorConfig, SupervisorState,
};
use serde::Serialize;

use crate::campaign::{self, Campaign, Shard};
use cosim::contract::Allocation;
use cosim::contract::{
    set_start_value, ControllerInputValues, INPUT_COUNT, INPUT_NAMES, REAL_OUTPUT_NAMES,
};
use cosim::scenario::Scenario;
use cosim::{Outcome, RunRecord};
use fmi_import::{Fmu, LogRouter};
use quadrotor_plant::PlantKind;

/// The figures `--json` prints (exactly these keys).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchFigures {
    /// `FlightController::step` with the paper's settings, ns per call.
    pub controller_update_ns: f64,
    /// `FlightController::step` with the settings of `scenarios/realistic-fault.toml`, ns per
    /// call, on the same replay.
    pub controller_update_ns_realistic: f64,
    /// `fmi2SetReal` + `fmi2DoStep` + `fmi2GetReal`, ns per step.
    pub fmi_step_ns: f64,
    /// `fmi_step_ns / controller_update_ns`, the median of the ratios within a pass.
    pub fmi_over_bare: f64,
    /// `Supervisor::step` (the library call of the FMU's step), ns per call.
    pub supervisor_step_ns: f64,
    /// `fmi_step_ns / supervisor_step_ns` (median within a pass): the FMI layer's cost for
    /// equal work.
    pub fmi_over_supervisor: f64,
    /// Host closed loop with the rapier plant, simulated s per wall s.
    pub rtf_rapier: f64,
    /// Host closed loop with the RK4 plant.
    pub rtf_ode: f64,
    /// The rapier plant alone per step (commands replayed), ns.
    pub plant_step_ns_rapier: f64,
    /// The RK4 plant alone per step (commands replayed), ns.
    pub plant_step_ns_ode: f64,
    /// `h / (plant_step_ns_rapier + supervisor_step_ns)`: the bound of `rtf_rapier` for a host
    /// and FMI layer of zero cost.
    pub rtf_rapier_floor: f64,
    /// `h / (plant_step_ns_ode + supervisor_step_ns)`: the bound of `rtf_ode`.
    pub rtf_ode_floor: f64,
    /// fmpy master around the Python plant (`None` when Python/fmpy is not available).
    pub rtf_fmpy: Option<f64>,
    /// `rtf_rapier / rtf_fmpy`.
    pub host_over_fmpy_rapier: Option<f64>,
    /// `rtf_ode / rtf_fmpy`.
    pub host_over_fmpy_ode: Option<f64>,
    /// Campaign throughput: closed-loop runs per second on one thread, on a quarter of
    /// `campaigns/single-rotor.toml` (RK4 plant, 10 s runs).
    pub campaign_runs_per_s_per_core: f64,
    /// The same runs on every core: runs/s over (cores × one thread's runs/s).
    pub campaign_parallel_efficiency: f64,
    /// Why the three fmpy figures are null and the command that provides them (`None` when
    /// they were measured).
    pub fmpy_missing: Option<String>,
    /// The host's SSP master (Gauss–Seidel) on PaperFault.ssp: controller, rapier plant and
    /// reference FMUs through the C ABI, simulated s per wall s (`None` without the archive).
    pub ssp_realtime_factor: Option<f64>,
}

/// Everything measured (the JSON figures and the context printed beside them).
#[derive(Debug, Clone)]
pub struct BenchReport {
    /// The figures.
    pub figures: BenchFigures,
    /// Scenario name and simulated duration, s.
    pub scenario: (String, f64),
    /// Communication steps per closed-loop run.
    pub steps: usize,
    /// Wall time of `rapier-plant run` on the rapier plant: (unpack + load the FMU, run +
    /// metrics + CSV + plots), s.
    pub run_with_outputs_s: (f64, f64),
    /// Campaign runs measured and the cores used for the parallel figure.
    pub campaign: (usize, usize),
    /// Why there is no fmpy figure, if there is none.
    pub fmpy_note: Option<String>,
    /// `lscpu` model name and logical CPU count.
    pub machine: String,
    /// Why these timings are not the release FMU's (a test-profile FMU was timed), if so.
    pub build_warning: Option<String>,
}

/// The build profile `documentation/build.txt` of the FMU archive at `fmu_path` names
/// (`cargo xtask fmu` writes `release`, `cargo xtask test` packages `test` builds); `None` when
/// the archive has no such entry (an FMU from elsewhere).
pub fn packaged_profile(fmu_path: &Path) -> Option<String> {
    use std::io::Read;
    let file = std::fs::File::open(fmu_path).ok()?;
    let mut zip = zip::ZipArchive::new(file).ok()?;
    let mut text = String::new();
    zip.by_name("documentation/build.txt")
        .ok()?
        .read_to_string(&mut text)
        .ok()?;
    text.lines()
        .find_map(|l| l.strip_prefix("profile = "))
        .map(|p| p.trim().to_string())
}

/// Why `bench` cannot time `sc`, if it cannot: the library replays run the library's default
/// configuration with the scenario's allocation, while the FMU gets every parameter of the
/// scenario, so any other parameter would make them do different work (and the agreement
/// check of [`measure`] fail for the wrong reason).
fn unmirrored_parameters(sc: &Scenario) -> Option<String> {
    let names: Vec<String> = sc
        .file
        .parameters
        .keys()
        .filter(|name| name.as_str() != "allocation")
        .map(|name| format!("`{name}`"))
        .collect();
    (!names.is_empty()).then(|| {
        format!(
            "scenario `{}` sets the FMU parameters {}: bench compares the FMU with the library \
             at the library's default configuration, so it takes only scenarios whose \
             [parameters] set nothing but `allocation` (e.g. scenarios/paper-fault.toml)",
            sc.name,
            names.join(", ")
        )
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Processor model (from /proc/cpuinfo) and the number of logical CPUs.
pub fn machine() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let n = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("{model}, {n} logical CPUs")
}

fn closed_loop(fmu: &Fmu, sc: &Scenario, kind: PlantKind) -> Result<(f64, RunRecord), String> {
    let mut plant = quadrotor_plant::build_plant(kind, &sc.file.plant, &sc.file.initial_state)
        .map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    let record =
        cosim::run(fmu, plant.as_mut(), sc, cosim::Watch::default()).map_err(|e| e.to_string())?;
    let wall = t0.elapsed().as_secs_f64();
    if let Outcome::Crashed { time, reason } = &record.outcome {
        return Err(format!(
            "the benchmark scenario crashed on the {kind} plant at {time} s: {reason}"
        ));
    }
    Ok((wall, record))
}

/// The controller inputs the host gave the FMU in `record` (no sensor noise: the measured
/// state is the true one; `k_ext` as the host sets it with `allocation` ≠ 2).
fn replay_table(sc: &Scenario, record: &RunRecord) -> Vec<ControllerInputs> {
    record
        .samples
        .iter()
        .map(|s| {
            let r = sc.references_at(s.t);
            ControllerInputs {
                measurements: Measurements {
                    position: s.state.position,
                    velocity: s.state.velocity,
                    euler: s.state.euler,
                    body_rates: s.state.body_rates,
                    rotor_speeds: s.state.rotor_speeds,
                    quaternion: None,
                },
                reference: Reference {
                    value: r.map(|x| x.value),
                    rate: r.map(|x| x.rate),
                    accel: r.map(|x| x.accel),
                },
                k_ext: [1.0; 4],
            }
        })
        .collect()
}

fn as_fmu_inputs(i: &ControllerInputs) -> [f64; INPUT_COUNT] {
    let m = &i.measurements;
    ControllerInputValues {
        position: m.position,
        velocity: m.velocity,
        euler: m.euler,
        body_rates: m.body_rates,
        omega_meas: m.rotor_speeds,
        reference: i.reference.value,
        reference_rate: i.reference.rate,
        reference_accel: i.reference.accel,
        k_ext: i.k_ext,
    }
    .to_array()
}

/// The controller configuration the scenario runs: the default with its allocation override.
fn scenario_config(sc: &Scenario) -> Result<ControllerConfig, String> {
    let mut config = ControllerConfig::default();
    if let Some(a) = sc.allocation_override() {
        config.allocation = library_allocation(Allocation::from_code(a, "allocation")?);
    }
    Ok(config)
}

/// The scenario whose controller settings `controller_update_ns_realistic` times.
const REALISTIC_SCENARIO: &str = "scenarios/realistic-fault.toml";

/// One timed pass: mean ns per step over one replay, and the last command (to check the FMU
/// did the same work as the library).
type Pass = Result<(f64, [f64; 4]), String>;

/// One replay of `table` through `step`, `reset` before it (not timed).
fn replay_once<S>(
    table: &[ControllerInputs],
    subject: &mut S,
    reset: impl Fn(&mut S),
    mut step: impl FnMut(&mut S, &ControllerInputs) -> Result<[f64; 4], String>,
) -> Pass {
    reset(subject);
    let mut last = [0.0; 4];
    let t0 = Instant::now();
    for inp in table {
        last = black_box(step(subject, black_box(inp))?);
    }
    Ok((t0.elapsed().as_secs_f64() * 1e9 / table.len() as f64, last))
}

/// The controller configuration the FMU parameters of `sc` give: the library's default with
/// each parameter set at the configuration field of the same dotted path (the FMU's parameter
/// names are those paths: `estimator.motor_time_constant`, `actuator.delay_steps`, ...), the
/// value converted to the field's type, and `allocation` through its code. A name that is no
/// field of the configuration is an error naming it.
fn config_with_parameters(sc: &Scenario) -> Result<ControllerConfig, String> {
    use cosim::contract::StartValue;
    let mut tree = toml::Value::try_from(ControllerConfig::default())
        .map_err(|e| format!("the controller configuration as a table: {e}"))?;
    for (name, value) in &sc.file.parameters {
        if name == "allocation" {
            continue;
        }
        let mut node = &mut tree;
        // The FMU names the vehicle's figures at the top level; the configuration holds them
        // under `params`.
        let vehicle_figure = cosim::scenario::vehicle::model_parameters(&Default::default())
            .iter()
            .any(|(n, _)| n == name);
        if vehicle_figure {
            node = node
                .get_mut("params")
                .ok_or("no `params` in the configuration")?;
        }
        for key in name.split('.') {
            node = node.get_mut(key).ok_or_else(|| {
                format!(
                    "scenario `{}`: parameter `{name}` is no field of the controller                      configuration",
                    sc.name
                )
            })?;
        }
        let number = match *value {
            StartValue::Boolean(b) => f64::from(u8::from(b)),
            StartValue::Integer(i) => i as f64,
            StartValue::Real(x) => x,
        };
        *node = match node {
            toml::Value::Boolean(_) => toml::Value::Boolean(number != 0.0),
            toml::Value::Integer(_) => toml::Value::Integer(number as i64),
            _ => toml::Value::Float(number),
        };
    }
    let mut config: ControllerConfig = tree
        .try_into()
        .map_err(|e| format!("scenario `{}`: {e}", sc.name))?;
    if let Some(a) = sc.allocation_override() {
        config.allocation = library_allocation(Allocation::from_code(a, "allocation")?);
    }
    Ok(config)
}

/// Passes of `FlightController::step` with `config` over the replay, step `h`.
fn library_passes(
    config: ControllerConfig,
    h: f64,
    table: &[ControllerInputs],
) -> Result<impl FnMut() -> Pass + '_, String> {
    let mut ctl = FlightController::new(config).map_err(|e| e.to_string())?;
    Ok(move || {
        replay_once(table, &mut ctl, FlightController::reset, |ctl, inp| {
            Ok(ctl.step(inp, h).map_err(|e| e.to_string())?.omega_cmd)
        })
    })
}

/// Passes of `Supervisor::step` (the FMU model's call per step: the horizontal references at
/// rest, the supervisor's default configuration as the FMU's) over the replay.
fn supervisor_passes<'a>(
    sc: &Scenario,
    table: &'a [ControllerInputs],
) -> Result<impl FnMut() -> Pass + 'a, String> {
    let config = scenario_config(sc)?;
    let supervisor =
        Supervisor::new(SupervisorConfig::default(), &config.params).map_err(|e| e.to_string())?;
    let ctl = FlightController::new(config).map_err(|e| e.to_string())?;
    let horizontal = HorizontalReference::default();
    let h = sc.file.step;
    let mut subject = (ctl, SupervisorState::default());
    Ok(move || {
        let reset = |(ctl, state): &mut (FlightController, SupervisorState)| {
            ctl.reset();
            *state = SupervisorState::default();
        };
        replay_once(table, &mut subject, reset, |(ctl, state), inp| {
            let (out, _) = supervisor
                .step(ctl, inp, &horizontal, state, h)
                .map_err(|e| e.to_string())?;
            Ok(out.omega_cmd)
        })
    })
}

/// Mean ns per plant step (`set_rotor_commands` + `step` + `state`) replaying the commands
/// that acted in `record` (the closed loop's computation delay included); median over `passes`.
/// Each pass must fly the recorded trajectory to the bit, or it timed other work.
fn time_plant(
    sc: &Scenario,
    kind: PlantKind,
    record: &RunRecord,
    passes: usize,
) -> Result<f64, String> {
    let build = || {
        quadrotor_plant::build_plant(kind, &sc.file.plant, &sc.file.initial_state)
            .map_err(|e| e.to_string())
    };
    let initial = build()?.state().rotor_speeds;
    let delay = sc.file.plant.computation_delay_steps;
    let n = record.samples.len();
    let commands: Vec<[f64; 4]> = (0..n)
        .map(|i| match i.checked_sub(delay) {
            Some(j) => record.samples[j].outputs.omega_cmd,
            None => initial,
        })
        .collect();
    let h = sc.file.step;
    let mut times = Vec::with_capacity(passes);
    for _ in 0..passes {
        let mut plant = build()?;
        let mut states = Vec::with_capacity(n);
        let t0 = Instant::now();
        for command in &commands {
            states.push(black_box(plant.state()));
            plant.set_rotor_commands(black_box(command));
            plant.step(h);
        }
        times.push(t0.elapsed().as_secs_f64() * 1e9 / n.max(1) as f64);
        if let Some(i) = (0..n).find(|&i| states[i] != record.samples[i].state) {
            return Err(format!(
                "the {kind} plant replaying the closed loop's commands left the recorded \
                 trajectory at step {i} (t = {} s): the plant is not deterministic",
                record.samples[i].t
            ));
        }
    }
    Ok(median(times))
}

/// Passes of the FMI step (set inputs, step, get outputs) over the replay, through the loaded
/// FMU's C ABI; the instance is reset and initialised before each pass (not timed).
fn fmi_passes<'a>(
    fmu: &'a Fmu,
    sc: &'a Scenario,
    table: &[ControllerInputs],
) -> Result<impl FnMut() -> Pass + 'a, String> {
    let info = fmu.info();
    let vr = |name: &str| {
        info.variable(name)
            .map(|v| v.value_reference)
            .ok_or_else(|| format!("the FMU has no variable `{name}`"))
    };
    let in_vr = INPUT_NAMES
        .iter()
        .map(|n| vr(n))
        .collect::<Result<Vec<_>, _>>()?;
    let out_vr = REAL_OUTPUT_NAMES
        .iter()
        .map(|n| vr(n))
        .collect::<Result<Vec<_>, _>>()?;
    let inputs: Vec<[f64; INPUT_COUNT]> = table.iter().map(as_fmu_inputs).collect();
    let router = Arc::new(LogRouter::new(None));
    let mut inst = fmu
        .instantiate("bench", router, false)
        .map_err(|e| e.to_string())?;
    let h = sc.file.step;
    let mut fresh = true;
    Ok(move || {
        let e = |e: fmi_import::FmuError| e.to_string();
        if !fresh {
            inst.reset().map_err(e)?;
        }
        fresh = false;
        inst.setup_experiment(0.0, None).map_err(e)?;
        for (name, value) in &sc.file.parameters {
            set_start_value(&mut inst, name, *value).map_err(e)?;
        }
        inst.enter_initialization_mode().map_err(e)?;
        inst.set_real(&in_vr, &inputs[0]).map_err(e)?;
        inst.exit_initialization_mode().map_err(e)?;
        let mut out = [0.0; 16];
        let t0 = Instant::now();
        for (i, x) in inputs.iter().enumerate() {
            inst.set_real(&in_vr, black_box(x)).map_err(e)?;
            inst.do_step(i as f64 * h, h).map_err(e)?;
            inst.get_real(&out_vr, &mut out).map_err(e)?;
        }
        let ns = t0.elapsed().as_secs_f64() * 1e9 / inputs.len() as f64;
        Ok((ns, [out[0], out[1], out[2], out[3]]))
    })
}

/// The fmpy-driven loop: (simulated s, wall s) from tests/python/bench_fmpy.py.
fn fmpy_loop(
    python: &Path,
    repo: &Path,
    fmu_path: &Path,
    duration: f64,
) -> Result<(f64, f64), String> {
    let script = repo.join("tests/python/bench_fmpy.py");
    let out = std::process::Command::new(python)
        .arg(&script)
        .arg("--fmu")
        .arg(fmu_path)
        .arg("--duration")
        .arg(duration.to_string())
        .current_dir(repo)
        .output()
        .map_err(|e| format!("cannot run `{}`: {e}", python.display()))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let tail: String = err
            .chars()
            .rev()
            .take(1500)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        return Err(format!(
            "`{} {}` failed: {tail}",
            python.display(),
            script.display()
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let last = text.lines().last().unwrap_or("");
    let v: serde_json::Value = serde_json::from_str(last)
        .map_err(|e| format!("bench_fmpy.py printed no JSON on its last line ({e}): {last}"))?;
    let num = |k: &str| {
        v.get(k)
            .and_then(|x| x.as_f64())
            .ok_or_else(|| format!("bench_fmpy.py: no `{k}` in {last}"))
    };
    Ok((num("simulated_s")?, num("wall_s")?))
}

/// Runs a quarter of the single-rotor campaign (shards 1–3 of 12) on one thread and on `cores`
/// threads: (runs per second on one thread, parallel efficiency, runs, cores).
///
/// This VM's speed drifts by up to ≈ 1.6× within seconds, so one phase of each mode would
/// compare a fast phase with a slow one: efficiencies above 1 were measured that way. Each of
/// the three shards is run in both modes back to back, the order alternating, and each mode's
/// time is summed over the shards, so a drift falls on both modes alike.
fn campaign_throughput(fmu: &Fmu, repo: &Path) -> Result<(f64, f64, usize, usize), String> {
    let c = Campaign::load(
        &repo.join("campaigns/single-rotor.toml"),
        Some(PlantKind::Ode),
    )
    .map_err(|e| e.to_string())?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // (runs, seconds) per mode: one thread, all cores.
    let mut totals = [(0usize, 0.0f64); 2];
    for index in 1..=3 {
        let shard = Some(Shard { index, count: 12 });
        let modes = if index % 2 == 1 { [0, 1] } else { [1, 0] };
        for mode in modes {
            let threads = [1, cores][mode];
            let out = tempfile::tempdir().map_err(|e| e.to_string())?;
            let t0 = Instant::now();
            let summary = campaign::sweep(&c, fmu, out.path(), Some(threads), shard, false)
                .map_err(|e| e.to_string())?;
            totals[mode].0 += summary.runs;
            totals[mode].1 += t0.elapsed().as_secs_f64();
        }
    }
    let rate = totals.map(|(runs, secs)| runs as f64 / secs);
    Ok((
        rate[0],
        rate[1] / (cores as f64 * rate[0]),
        totals[0].0,
        cores,
    ))
}

/// Options of a benchmark run.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// The FMU file (for the Python side, which unpacks it itself).
    pub fmu_path: PathBuf,
    /// The repository root (tests/python, .venv).
    pub repo: PathBuf,
    /// Python interpreter with fmpy; `None`: `<repo>/.venv/bin/python`.
    pub python: Option<PathBuf>,
    /// Closed-loop runs per plant (median taken).
    pub loop_runs: usize,
    /// Replay passes of the per-step timings (median taken).
    pub passes: usize,
    /// The SSP archive timed for `ssp_realtime_factor` (`cargo xtask fmu` writes
    /// target/ssp/PaperFault.ssp).
    pub ssp: PathBuf,
}

/// Measures everything on `sc` (the paper-fault scenario by default).
pub fn measure(
    fmu_path_loaded: &Fmu,
    sc: &Scenario,
    opts: &BenchOptions,
) -> Result<BenchReport, String> {
    let fmu = fmu_path_loaded;
    if let Some(refusal) = unmirrored_parameters(sc) {
        return Err(refusal);
    }
    let build_warning = match packaged_profile(&opts.fmu_path).as_deref() {
        None | Some("release") => None,
        Some(profile) => Some(format!(
            "the FMU `{}` holds a {profile}-profile build (packaged by `cargo xtask test`), not \
             the release build a user ships, and the SSP is made of the same FMUs: these timings \
             are not the FMUs'. Run `cargo xtask fmu` first",
            opts.fmu_path.display()
        )),
    };
    if let Some(w) = &build_warning {
        eprintln!("warning: {w}");
    }
    // Plain `run`: unpack + load, then run, metrics, CSV and plots into a scratch folder.
    let t0 = Instant::now();
    let fresh = Fmu::load(&opts.fmu_path).map_err(|e| e.to_string())?;
    let load_s = t0.elapsed().as_secs_f64();
    let scratch = tempfile::tempdir().map_err(|e| e.to_string())?;
    let t1 = Instant::now();
    let (_, rec) = closed_loop(&fresh, sc, PlantKind::Rapier)?;
    let m = crate::metrics::measure(sc, PlantKind::Rapier.name(), &rec);
    crate::output::write_results(scratch.path(), sc, &rec, &m).map_err(|e| e.to_string())?;
    let run_s = t1.elapsed().as_secs_f64();
    drop(fresh);

    let duration = sc.steps as f64 * sc.file.step;
    let mut rtf = [0.0; 2];
    let mut records = Vec::with_capacity(2);
    for (j, kind) in [PlantKind::Rapier, PlantKind::Ode].into_iter().enumerate() {
        let mut walls = Vec::new();
        let mut last = None;
        for _ in 0..opts.loop_runs.max(1) {
            let (wall, rec) = closed_loop(fmu, sc, kind)?;
            walls.push(wall);
            last = Some(rec);
        }
        rtf[j] = duration / median(walls);
        records.push(last.expect("at least one run"));
    }
    let table = replay_table(sc, &records[1]);
    let passes = opts.passes.max(1);
    let plant_ns = [
        time_plant(sc, PlantKind::Rapier, &records[0], passes)?,
        time_plant(sc, PlantKind::Ode, &records[1], passes)?,
    ];
    // The three per-step timings pass by pass, interleaved, and each ratio taken within a pass:
    // this VM's speed drifts within seconds, and three phases one after the other would divide
    // a fast phase by a slow one.
    let realistic =
        Scenario::load(&opts.repo.join(REALISTIC_SCENARIO)).map_err(|e| e.to_string())?;
    let mut library = library_passes(scenario_config(sc)?, sc.file.step, &table)?;
    let mut library_realistic =
        library_passes(config_with_parameters(&realistic)?, sc.file.step, &table)?;
    let mut supervisor = supervisor_passes(sc, &table)?;
    let mut fmi_step = fmi_passes(fmu, sc, &table)?;
    let mut times: [Vec<f64>; 4] = Default::default();
    let mut ratios: [Vec<f64>; 2] = Default::default();
    let mut lasts = [[0.0; 4]; 3];
    for _ in 0..passes {
        let (l, lib_last) = library()?;
        let (r, _) = library_realistic()?;
        let (s, sup_last) = supervisor()?;
        let (f, fmi_last) = fmi_step()?;
        for (k, t) in [l, s, f, r].into_iter().enumerate() {
            times[k].push(t);
        }
        ratios[0].push(f / l);
        ratios[1].push(f / s);
        lasts = [lib_last, sup_last, fmi_last];
    }
    let [bare, sup, fmi, bare_realistic] = times.map(median);
    let [fmi_over_bare, fmi_over_supervisor] = ratios.map(median);
    let [bare_last, sup_last, fmi_last] = lasts;
    // The replays must have computed the same thing, or the ratio compares different work
    // (the FMU is this library behind the C ABI; 1e-9 relative allows a different compiler
    // flag set in the cdylib, and is far below any behavioural difference).
    for (what, lib_last) in [("FlightController", bare_last), ("Supervisor", sup_last)] {
        for i in 0..4 {
            let d = (lib_last[i] - fmi_last[i]).abs();
            if d > 1e-9 * lib_last[i].abs().max(1.0) {
                return Err(format!(
                    "the FMU and the library ({what}) disagree on the replay (omega_cmd[{}]: {} \
                     vs {}): is the FMU built from this source? Run `cargo xtask fmu`",
                    i + 1,
                    fmi_last[i],
                    lib_last[i]
                ));
            }
        }
    }

    let floor = |plant: f64| sc.file.step * 1e9 / (plant + sup);

    let (per_core, efficiency, campaign_runs, cores) = campaign_throughput(fmu, &opts.repo)?;

    let python = opts
        .python
        .clone()
        .unwrap_or_else(|| opts.repo.join(".venv/bin/python"));
    let (rtf_fmpy, fmpy_note) = if !python.is_file() {
        (
            None,
            Some(format!(
                "fmpy figures missing (rtf_fmpy, host_over_fmpy_rapier, host_over_fmpy_ode): no Python at `{}`. \
                 Provide it with `cargo xtask test` (creates .venv from tests/python/requirements.txt), \
                 or `python3 -m venv .venv && .venv/bin/pip install -r tests/python/requirements.txt`, \
                 or pass `--python <interpreter with fmpy>`",
                python.display()
            )),
        )
    } else {
        match fmpy_loop(&python, &opts.repo, &opts.fmu_path, duration) {
            Ok((sim, wall)) => (Some(sim / wall), None),
            Err(e) => (
                None,
                Some(format!(
                    "fmpy figures missing (rtf_fmpy, host_over_fmpy_rapier, host_over_fmpy_ode): {e}. \
                     `cargo xtask test` sets up .venv with fmpy"
                )),
            ),
        }
    };
    // The SSP run: the median of `loop_runs` Gauss–Seidel runs of the whole archive.
    let (ssp_realtime_factor, ssp_note) = if opts.ssp.is_file() {
        let run_opts = cosim::ssp::RunOptions {
            master: cosim::ssp::Master::GaussSeidel,
            stop_time: None,
            step: None,
        };
        let mut factors = Vec::new();
        for _ in 0..opts.loop_runs.max(1) {
            let run = cosim::ssp::run(&opts.ssp, &run_opts).map_err(|e| e.to_string())?;
            factors.push(run.real_time_factor());
        }
        (Some(median(factors)), None)
    } else {
        (
            None,
            Some(format!(
                "no SSP at `{}`: run `cargo xtask fmu`",
                opts.ssp.display()
            )),
        )
    };
    // The printed note mentions a missing SSP too; the JSON's `fmpy_missing` is fmpy's alone.
    let note = match (fmpy_note.clone(), ssp_note) {
        (Some(a), Some(b)) => Some(format!("{a}; {b}")),
        (a, b) => a.or(b),
    };
    Ok(BenchReport {
        figures: BenchFigures {
            ssp_realtime_factor,
            controller_update_ns: bare,
            controller_update_ns_realistic: bare_realistic,
            fmi_step_ns: fmi,
            fmi_over_bare,
            supervisor_step_ns: sup,
            fmi_over_supervisor,
            rtf_rapier: rtf[0],
            rtf_ode: rtf[1],
            plant_step_ns_rapier: plant_ns[0],
            plant_step_ns_ode: plant_ns[1],
            rtf_rapier_floor: floor(plant_ns[0]),
            rtf_ode_floor: floor(plant_ns[1]),
            rtf_fmpy,
            host_over_fmpy_rapier: rtf_fmpy.map(|f| rtf[0] / f),
            host_over_fmpy_ode: rtf_fmpy.map(|f| rtf[1] / f),
            campaign_runs_per_s_per_core: per_core,
            campaign_parallel_efficiency: efficiency,
            fmpy_missing: fmpy_note.clone(),
        },
        campaign: (campaign_runs, cores),
        scenario: (sc.name.clone(), duration),
        steps: sc.steps,
        run_with_outputs_s: (load_s, run_s),
        fmpy_note: note,
        machine: machine(),
        build_warning,
    })
}

impl BenchReport {
    /// Human-readable report.
    pub fn to_text(&self) -> String {
        let f = &self.figures;
        let opt =
            |v: Option<f64>, d: usize| v.map_or("missing".to_string(), |x| format!("{x:.d$}"));
        let mut s = match &self.build_warning {
            Some(w) => format!("WARNING: {w}\n\n"),
            None => String::new(),
        };
        s += &format!(
            "machine: {}\nscenario: {} ({} s, {} steps at {} Hz), one thread\n\n",
            self.machine,
            self.scenario.0,
            self.scenario.1,
            self.steps,
            (self.steps as f64 / self.scenario.1).round()
        );
        s.push_str(&format!(
            "controller update (FlightController::step), paper settings     {:>10.1} ns   (target < 500 ns)\n",
            f.controller_update_ns
        ));
        s.push_str(&format!(
            "controller update, settings of {REALISTIC_SCENARIO} {:>10.1} ns\n",
            f.controller_update_ns_realistic
        ));
        s.push_str(&format!(
            "FMI step (SetReal 32 + DoStep + GetReal 16)       {:>10.1} ns   = {:.2} × bare (target ≤ 1.3×)\n",
            f.fmi_step_ns, f.fmi_over_bare
        ));
        s.push_str(&format!(
            "supervisor step (Supervisor::step, the FMU's call) {:>10.1} ns;  FMI step = {:.2} × it (equal work)\n",
            f.supervisor_step_ns, f.fmi_over_supervisor
        ));
        s.push_str(&format!(
            "closed loop, Rust host + rapier plant             {:>10.0} × real time (target ≥ 300×)\n",
            f.rtf_rapier
        ));
        s.push_str(&format!(
            "closed loop, Rust host + RK4 plant                {:>10.0} × real time (target ≥ 2000×)\n",
            f.rtf_ode
        ));
        s.push_str(&format!(
            "plant alone per step: rapier {:.1} ns, RK4 {:.1} ns; with the supervisor step, the bound for a free host and FMI layer: rapier {:.0} ×, RK4 {:.0} × real time\n",
            f.plant_step_ns_rapier, f.plant_step_ns_ode, f.rtf_rapier_floor, f.rtf_ode_floor
        ));
        s.push_str(&format!(
            "closed loop, fmpy master + Python plant           {:>10} × real time\n",
            opt(f.rtf_fmpy, 2)
        ));
        s.push_str(&format!(
            "host / fmpy, rapier plant                         {:>10} ×  (target ≥ 10×)\n",
            opt(f.host_over_fmpy_rapier, 0)
        ));
        s.push_str(&format!(
            "host / fmpy, RK4 plant                            {:>10} ×  (target ≥ 50×)\n",
            opt(f.host_over_fmpy_ode, 0)
        ));
        s.push_str(&format!(
            "SSP, Rust host Gauss–Seidel, 3 FMUs (rapier)      {:>10} × real time (target ≥ 150×)\n",
            opt(f.ssp_realtime_factor, 0)
        ));
        s.push_str(&format!(
            "plain `run` on rapier: FMU unpack + load {:.3} s, run + metrics + CSV + plots {:.3} s\n",
            self.run_with_outputs_s.0, self.run_with_outputs_s.1
        ));
        s.push_str(&format!(
            "campaign, RK4 plant, {} runs of single-rotor.toml  {:>10.1} runs/s on one core; parallel efficiency on {} cores {:.2}\n",
            self.campaign.0, f.campaign_runs_per_s_per_core, self.campaign.1, f.campaign_parallel_efficiency
        ));
        if let Some(n) = &self.fmpy_note {
            s.push_str(&format!("fmpy: {n}\n"));
        }
        s
    }

    /// The figures as one line of JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(&self.figures).expect("plain numbers serialise")
    }
}

/// The library's allocation mode of an FMU `allocation` code, for the library replays.
fn library_allocation(a: Allocation) -> ftsta_control::AllocationMode {
    match a {
        Allocation::Nominal => ftsta_control::AllocationMode::Nominal,
        Allocation::Estimated => ftsta_control::AllocationMode::Estimated,
        Allocation::External => ftsta_control::AllocationMode::External,
    }
}

#[cfg(test)]
mod tests {
    use super::{packaged_profile, unmirrored_parameters};
    use cosim::scenario::Scenario;
    use std::io::Write;

    #[test]
    fn scenarios_with_parameters_the_library_replay_cannot_mirror_are_refused_by_name() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let load = |name: &str| Scenario::load(&dir.join(name)).unwrap();
        // `allocation` only: the replays mirror it.
        assert_eq!(unmirrored_parameters(&load("paper-fault.toml")), None);
        let refusal = unmirrored_parameters(&load("realistic-fault.toml")).unwrap();
        let (named, _) = refusal.split_once(": bench").unwrap();
        assert!(
            named.contains("`estimator.motor_time_constant`")
                && named.contains("`actuator.delay_steps`")
                && !named.contains("`allocation`"),
            "{refusal}"
        );
    }

    #[test]
    fn fmu_parameters_set_the_configuration_fields_of_the_same_path() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let path = dir.join("realistic-fault.toml");
        let config = super::config_with_parameters(&Scenario::load(&path).unwrap()).unwrap();
        // The file read on its own, not through the scenario types: the values as written.
        let raw: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
        let p = &raw["parameters"];
        let real = |name: &str| p[name].as_float().unwrap();
        let int = |name: &str| p[name].as_integer().unwrap();
        // The vehicle's figures and motor time constant come from its file, read raw as well.
        let vehicle: toml::Table =
            std::fs::read_to_string(dir.join("..").join(raw["vehicle"].as_str().unwrap()))
                .unwrap()
                .parse()
                .unwrap();
        let motor = |d: &str| vehicle["motor"][d].as_float().unwrap();
        assert_eq!(
            config.estimator.motor_time_constant,
            0.5 * (motor("up") + motor("down"))
        );
        for name in ["mass", "inertia_z", "drag_coefficient", "omega_max"] {
            let figure = vehicle["params"][name].as_float().unwrap();
            let got = toml::Value::try_from(config.params).unwrap()[name]
                .as_float()
                .unwrap();
            assert_eq!(got, figure, "{name}");
        }
        assert_eq!(
            config.estimator.activation_hysteresis,
            real("estimator.activation_hysteresis")
        );
        assert_eq!(
            config.actuator.response_time,
            real("actuator.response_time")
        );
        assert_eq!(
            config.actuator.spin_up_compensation,
            int("actuator.spin_up_compensation") != 0
        );
        assert_eq!(
            i64::from(config.actuator.delay_steps),
            int("actuator.delay_steps")
        );
        assert_eq!(
            config.filter.velocity_time_constant,
            real("filter.velocity_time_constant")
        );
        // What the file does not set stays at the library's default.
        let default = ftsta_control::ControllerConfig::default();
        assert_eq!(config.gains, default.gains);
        assert_eq!(config.params, default.params);

        // paper-fault sets only `allocation`: the paper's settings.
        let paper = Scenario::load(&dir.join("paper-fault.toml")).unwrap();
        assert_eq!(
            super::config_with_parameters(&paper).unwrap(),
            super::scenario_config(&paper).unwrap()
        );

        let mut unknown = paper.clone();
        unknown.file.parameters.insert(
            "estimator.no_such_field".into(),
            cosim::contract::StartValue::Real(1.0),
        );
        let e = super::config_with_parameters(&unknown).unwrap_err();
        assert!(e.contains("`estimator.no_such_field`"), "{e}");
    }

    fn archive(dir: &std::path::Path, name: &str, build: Option<&str>) -> std::path::PathBuf {
        let path = dir.join(name);
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
        let options = zip::write::SimpleFileOptions::default();
        zip.start_file("modelDescription.xml", options).unwrap();
        zip.write_all(b"<fmiModelDescription/>").unwrap();
        if let Some(text) = build {
            zip.start_file("documentation/build.txt", options).unwrap();
            zip.write_all(text.as_bytes()).unwrap();
        }
        zip.finish().unwrap();
        path
    }

    #[test]
    fn the_packaged_profile_is_read_from_the_archive() {
        let dir = tempfile::tempdir().unwrap();
        let release = archive(dir.path(), "r.fmu", Some("profile = release\n"));
        let test = archive(
            dir.path(),
            "t.fmu",
            Some("profile = test\n\nDo not time it.\n"),
        );
        let foreign = archive(dir.path(), "f.fmu", None);
        assert_eq!(packaged_profile(&release).as_deref(), Some("release"));
        assert_eq!(packaged_profile(&test).as_deref(), Some("test"));
        assert_eq!(packaged_profile(&foreign), None);
        assert_eq!(packaged_profile(&dir.path().join("missing.fmu")), None);
    }
}
