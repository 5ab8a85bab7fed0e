//! The co-simulation master: a fixed communication step around any FMU that declares the
//! controller's variables, and any [`Plant`].
//!
//! Per step, at t = i·h: plant state at t → sensor model → FMU inputs (state, measured rotor
//! speeds, references with their derivatives, `k_ext` = the plant's true effectiveness when
//! `allocation` = 2) → `fmi2DoStep(t, h)` → `omega_cmd` → (held for
//! `plant.computation_delay_steps` steps, the flight computer's delay) → `plant.set_rotor_commands` →
//! `plant.step(h)` (the plant does its own substeps). Sample i records the state at t_i and the
//! command computed from it. A run ends early as crashed on ground contact, a non-finite state
//! or command, or an FMU error.

use std::collections::VecDeque;
use std::sync::Arc;

use serde::Serialize;

use crate::contract::{
    set_start_value, ControllerInputValues, ControllerOutputValues, ControllerPorts, OptionalPorts,
    StartValue, StepInputs,
};
use crate::scenario::{ReferenceSample, Scenario};
use fmi_import::{ffi, Fmu, FmuError, LogRouter};
use quadrotor_plant::SensorModel;
use quadrotor_plant::{Plant, PlantState};

/// One communication point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Time t_i, s.
    pub t: f64,
    /// True plant state at t_i.
    pub state: PlantState,
    /// References z, φ, θ, ψ at t_i (m, rad).
    pub reference: [f64; 4],
    /// Horizontal references x, y at t_i (world frame, m).
    pub reference_xy: [f64; 2],
    /// FMU `mode` after the step (0 normal, 1 spin-up, 2 relaxed hover; 0 if not declared).
    pub mode: i32,
    /// FMU `lost_rotor` after the step (1..4, 0 if none or not declared).
    pub lost_rotor: i32,
    /// FMU outputs after `fmi2DoStep(t_i, h)`: the command held over [t_i, t_i + h).
    pub outputs: ControllerOutputValues,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "outcome", rename_all = "lowercase")]
pub enum Outcome {
    /// Ran for the whole duration.
    Completed,
    /// Stopped early.
    Crashed {
        /// When, s.
        time: f64,
        /// Why.
        reason: String,
    },
}

/// A run's record.
#[derive(Debug, Clone)]
pub struct RunRecord {
    /// Communication points, in time order.
    pub samples: Vec<Sample>,
    /// How it ended.
    pub outcome: Outcome,
    /// FMU messages at warning or worse, one per line.
    pub fmu_problems: String,
}

/// The master could not start the run (a failure during the run is a crash, not an error).
#[derive(Debug, thiserror::Error)]
pub enum CosimError {
    /// Connecting, instantiating or initialising the FMU failed.
    #[error("{0}")]
    Fmu(#[from] FmuError),
}

/// Called after every communication step with the number of steps done.
pub type Progress<'a> = &'a dyn Fn(usize);

/// What a run reports while it goes (the default: nothing).
#[derive(Clone, Copy, Default)]
pub struct Watch<'a> {
    /// FMU messages at this level or worse are echoed to stderr (`None`: FMU logging off).
    pub echo_from: Option<ffi::Fmi2Status>,
    /// Called after every communication step.
    pub progress: Option<Progress<'a>>,
}

fn state_is_finite(s: &PlantState) -> bool {
    // Once per step, so without a branch per value and without a chain of dependent float
    // operations: each value's exponent bits tested on their own (all ones is ±inf or NaN),
    // combined with integer ANDs the compiler vectorises (fixed sizes, so the loops unroll).
    fn finite<const N: usize>(values: &[f64; N]) -> bool {
        values.iter().fold(true, |ok, v| ok & v.is_finite())
    }
    finite(&s.position)
        & finite(&s.velocity)
        & finite(&s.euler)
        & finite(&s.body_rates)
        & finite(&s.rotor_speeds)
}

fn inputs_from(
    measured: &PlantState,
    truth: &PlantState,
    refs: &[ReferenceSample; 4],
    pass_true_effectiveness: bool,
) -> ControllerInputValues {
    ControllerInputValues {
        position: measured.position,
        velocity: measured.velocity,
        euler: measured.euler,
        body_rates: measured.body_rates,
        omega_meas: measured.rotor_speeds,
        reference: refs.map(|r| r.value),
        reference_rate: refs.map(|r| r.rate),
        reference_accel: refs.map(|r| r.accel),
        k_ext: if pass_true_effectiveness {
            truth.rotor_effectiveness
        } else {
            [1.0; 4]
        },
    }
}

/// Runs `scenario` with `fmu` as the controller around `plant` (already built at the
/// scenario's initial state), reporting as `watch` asks.
pub fn run(
    fmu: &Fmu,
    plant: &mut dyn Plant,
    scenario: &Scenario,
    watch: Watch<'_>,
) -> Result<RunRecord, CosimError> {
    let mut samples = Vec::with_capacity(scenario.steps);
    let end = run_streaming(fmu, plant, scenario, watch, &mut |s| samples.push(*s))?;
    Ok(RunRecord {
        samples,
        outcome: end.outcome,
        fmu_problems: end.fmu_problems,
    })
}

/// How a streamed run ended (see [`run_streaming`]).
#[derive(Debug, Clone)]
pub struct RunEnd {
    /// How it ended.
    pub outcome: Outcome,
    /// FMU messages at warning or worse, one per line.
    pub fmu_problems: String,
}

/// [`run`] without keeping the time series: each sample is handed to `on_sample` as it is
/// made (in time order), so a campaign of thousands of runs keeps only what it measures.
pub fn run_streaming(
    fmu: &Fmu,
    plant: &mut dyn Plant,
    scenario: &Scenario,
    watch: Watch<'_>,
    on_sample: &mut dyn FnMut(&Sample),
) -> Result<RunEnd, CosimError> {
    let Watch {
        echo_from,
        progress,
    } = watch;
    let ports = ControllerPorts::connect(fmu.info())?;
    let mut optional = OptionalPorts::connect(fmu.info());
    if !matches!(
        scenario.file.parameters.get("attitude_input"),
        Some(StartValue::Integer(1))
    ) {
        optional = optional.without_quaternion();
    }
    let step_inputs = StepInputs::new(&ports, &optional);
    let router = Arc::new(LogRouter::new(echo_from));
    let mut instance = fmu.instantiate("controller", router.clone(), echo_from.is_some())?;
    if echo_from.is_some_and(|level| level >= ffi::status::WARNING) {
        // Only problems are wanted: restrict the FMU to its status categories (the standard's
        // logStatus* names) when it declares them, so it does not format a message per call.
        let status: Vec<&str> = fmu
            .info()
            .log_categories
            .iter()
            .map(String::as_str)
            .filter(|c| c.starts_with("logStatus"))
            .collect();
        if !status.is_empty() {
            // All off, then the status ones on: the same result whether an FMU reads a
            // category list as "these change" or "only these".
            instance.set_debug_logging(false, &[])?;
            instance.set_debug_logging(true, &status)?;
        }
    }
    let h = scenario.file.step;
    instance.setup_experiment(0.0, Some(scenario.file.duration))?;
    for (name, value) in &scenario.file.parameters {
        set_start_value(&mut instance, name, *value)?;
    }
    let allocation = scenario.allocation_override().or_else(|| {
        fmu.info()
            .variable("allocation")
            .and_then(|v| v.start_integer)
            .map(i64::from)
    });
    let pass_truth = allocation == Some(2);
    let noise = scenario.file.plant.sensor_noise;
    let mut sensors = SensorModel::new(&noise, scenario.file.seed);

    // Inputs at t = 0 before and during initialisation, so the outputs the FMU computes in
    // initialisation mode are those of the real initial state.
    let truth0 = plant.state();
    let measured0 = sensors.measure(&truth0);
    // References classified once for the run (the same bits as `Scenario::references_at`).
    let plan = scenario.reference_plan();
    let references = |t: f64| {
        let (refs, [x, y]) = plan.at(t);
        (refs, [x.value, y.value, x.rate, y.rate, x.accel, y.accel])
    };
    let (refs0, horizontal0) = references(0.0);
    let inputs0 = inputs_from(&measured0, &truth0, &refs0, pass_truth);
    step_inputs.set(&mut instance, &inputs0, &horizontal0, &measured0.quaternion)?;
    instance.enter_initialization_mode()?;
    step_inputs.set(&mut instance, &inputs0, &horizontal0, &measured0.quaternion)?;
    instance.exit_initialization_mode()?;
    // The true effectiveness as a detector with `k_ext_delay` reports it: a queue of the last
    // `delay/h` samples, the oldest handed out.
    let delay_steps = (scenario.file.k_ext_delay / h).round() as usize;
    let mut effectiveness_history: std::collections::VecDeque<[f64; 4]> =
        std::iter::repeat_n(truth0.rotor_effectiveness, delay_steps).collect();

    let mut outcome = Outcome::Completed;
    let mut first_measurement = Some(measured0);
    // Computation delay: a command computed at t_i acts from t_(i+d) on. Before the first
    // command arrives the rotors keep the speeds they start with (the plant's initial command).
    let delay = scenario.file.plant.computation_delay_steps;
    let mut in_flight: VecDeque<[f64; 4]> =
        std::iter::repeat_n(truth0.rotor_speeds, delay).collect();
    for i in 0..scenario.steps {
        // t from the index, not a running sum, so the clock does not drift over 10⁴ steps.
        let t = i as f64 * h;
        let truth = plant.state();
        if let Some(tc) = plant.crashed_at() {
            outcome = Outcome::Crashed {
                time: tc,
                reason: "ground contact".into(),
            };
            break;
        }
        if !state_is_finite(&truth) {
            outcome = Outcome::Crashed {
                time: t,
                reason: "the plant state is not finite".into(),
            };
            break;
        }
        let measured = match first_measurement.take() {
            Some(m) => m,
            None => sensors.measure(&truth),
        };
        let (refs, reference_xy) = references(t);
        let mut inputs = inputs_from(&measured, &truth, &refs, pass_truth);
        if pass_truth && delay_steps > 0 {
            effectiveness_history.push_back(truth.rotor_effectiveness);
            if let Some(k) = effectiveness_history.pop_front() {
                inputs.k_ext = k;
            }
        }
        let mut outputs = ControllerOutputValues::default();
        let mut mode = [0; 2];
        let step = step_inputs
            .set(&mut instance, &inputs, &reference_xy, &measured.quaternion)
            .and_then(|_| instance.do_step(t, h))
            .and_then(|_| ports.read_outputs(&mut instance, &mut outputs))
            .and_then(|_| optional.read_mode(&mut instance, &mut mode));
        let [mode, lost_rotor] = match step {
            Ok(()) => mode,
            Err(e) => {
                outcome = Outcome::Crashed {
                    time: t,
                    reason: format!("FMU error: {e}"),
                };
                break;
            }
        };
        on_sample(&Sample {
            t,
            state: truth,
            reference: inputs.reference,
            reference_xy: [reference_xy[0], reference_xy[1]],
            mode,
            lost_rotor,
            outputs,
        });
        if !outputs.omega_cmd.iter().all(|w| w.is_finite()) {
            outcome = Outcome::Crashed {
                time: t,
                reason: format!(
                    "the FMU returned a non-finite command {:?}",
                    outputs.omega_cmd
                ),
            };
            break;
        }
        in_flight.push_back(outputs.omega_cmd);
        let acting = in_flight.pop_front().unwrap_or(outputs.omega_cmd);
        plant.set_rotor_commands(&acting);
        plant.step(h);
        if let Some(p) = progress {
            p(i + 1);
        }
    }
    if outcome == Outcome::Completed {
        if let Some(tc) = plant.crashed_at() {
            outcome = Outcome::Crashed {
                time: tc,
                reason: "ground contact".into(),
            };
        }
    }
    // A terminate failure after a finished run is reported, but the record is kept. After
    // fmi2Error the standard allows only fmi2FreeInstance (done on drop).
    if instance.is_usable() {
        if let Err(e) = instance.terminate() {
            if outcome == Outcome::Completed {
                outcome = Outcome::Crashed {
                    time: scenario.file.duration,
                    reason: format!("FMU error at the end: {e}"),
                };
            }
        }
    }
    Ok(RunEnd {
        outcome,
        fmu_problems: router.problems(),
    })
}
