//! The `QuadrotorPlant` FMU model: THE variable table and its mapping onto the plant library
//! (`quadrotor_plant`): the same [`RapierPlant`] (or RK4 [`OdePlant`]) and [`SensorModel`] the
//! co-simulation host drives, configured from a [`PlantConfig`] whose defaults are the library's.
//!
//! Sampled-data semantics: `fmi2DoStep(t, h)` holds the rotor speed commands set for `t` over
//! [t, t + h) (the plant does its own substeps) and leaves the outputs at t + h: the measured
//! state (noise drawn once per communication point from the seeded stream) under the
//! controller's input names, the true thrust effectiveness `k_true[i]` and the crash flag.
//! `fmi2ExitInitializationMode` builds the plant from the parameters (checking them all) and
//! draws the first measurement; before it the outputs are the noise-free initial state.
//! With `computation_delay_steps` = d > 0 the command set for t_i acts over [t_(i+d), t_(i+d+1))
//! (the flight computer's computation and transport delay, as the host's built-in master
//! applies it); until the first command arrives the rotors keep their initial speeds.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use fmi2_export::{
    Causality, IntRange, Model, RealBlock, RealRange, Unit, Value, Variability, Variable,
};
use quadrotor_plant::{
    FaultEvent, FaultKind, InitialState, MotorModel, OdePlant, Plant, PlantConfig, PlantState,
    RapierPlant, SensorModel,
};

/// Longest integration step the plant takes, s: `h / substeps` above it is refused by
/// `fmi2DoStep`. The scenarios integrate at 1 ms and the fuzzer's ordinary steps reach 0.1 s;
/// far beyond that one fixed step of the rigid body no longer simulates the vehicle.
pub const MAX_INTEGRATION_STEP: f64 = 0.1;
/// Number of fault-event slots (`fault[1..=N].*`); a slot with rotor 0 is unused.
pub const FAULT_SLOTS: usize = 4;

/// Motor time constant used when the importer selects the first-order motor without setting
/// one, s (a small quadrotor's ESC and motor).
pub const DEFAULT_MOTOR_TIME_CONSTANT: f64 = 0.02;

/// One fault-event slot as the FMU's parameters hold it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FaultSlot {
    /// Rotor 1..=4, 0 = slot unused.
    pub rotor: i32,
    /// Start time, s.
    pub time: f64,
    /// 0 thrust, 1 speed, 2 stuck, 3 loss.
    pub kind: i32,
    /// Thrust effectiveness for thrust and speed faults.
    pub level: f64,
}

/// Fault kind codes of `fault[i].kind`.
pub const FAULT_KINDS: [FaultKind; 4] = [
    FaultKind::Thrust,
    FaultKind::Speed,
    FaultKind::Stuck,
    FaultKind::Loss,
];

impl FaultSlot {
    /// The slot for a library fault event.
    pub fn from_event(e: &FaultEvent) -> Self {
        FaultSlot {
            rotor: e.rotor as i32,
            time: e.time,
            kind: FAULT_KINDS.iter().position(|k| *k == e.kind).unwrap_or(0) as i32,
            level: e.level.unwrap_or(0.0),
        }
    }
}

/// Everything the parameters set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantParameters {
    /// The plant configuration, faults excepted (they come from `faults`), motor excepted
    /// (from `motor_kind` / `motor_time_constant`).
    pub config: PlantConfig,
    /// 0 ideal, 1 first-order lag.
    pub motor_kind: i32,
    /// First-order motor time constant, s.
    pub motor_time_constant: f64,
    /// First-order motor time constant while slowing down, s (0 = `motor_time_constant`).
    pub motor_time_constant_down: f64,
    /// Largest rotor acceleration, rad/s² (0 = no limit).
    pub motor_slew_limit: f64,
    /// Fault slots.
    pub faults: [FaultSlot; FAULT_SLOTS],
    /// Initial state.
    pub initial: InitialState,
    /// 0 rapier, 1 RK4.
    pub plant_kind: i32,
    /// Seed of the measurement noise.
    pub seed: i32,
}

impl Default for PlantParameters {
    fn default() -> Self {
        let config = PlantConfig::default();
        let (motor_kind, motor_time_constant) = match config.motor {
            MotorModel::FirstOrder { time_constant, .. } => (1, time_constant),
            _ => (0, DEFAULT_MOTOR_TIME_CONSTANT),
        };
        let mut faults = [FaultSlot::default(); FAULT_SLOTS];
        for (slot, e) in faults.iter_mut().zip(&config.faults) {
            *slot = FaultSlot::from_event(e);
        }
        PlantParameters {
            config: PlantConfig {
                faults: Vec::new(),
                ..config
            },
            motor_kind,
            motor_time_constant,
            motor_time_constant_down: 0.0,
            motor_slew_limit: 0.0,
            faults,
            initial: InitialState::default(),
            plant_kind: 0,
            seed: 0,
        }
    }
}

impl PlantParameters {
    /// Parameters equal to a library configuration, initial state and noise seed; errors name
    /// what the FMU cannot hold (more than [`FAULT_SLOTS`] faults, a disturbance, a seed beyond
    /// `i32`).
    pub fn from_library(
        config: &PlantConfig,
        initial: &InitialState,
        seed: u64,
    ) -> Result<Self, String> {
        if config.faults.len() > FAULT_SLOTS {
            return Err(format!(
                "plant option `faults` has {} events: QuadrotorPlant.fmu holds at most {FAULT_SLOTS}",
                config.faults.len()
            ));
        }
        if config.disturbance.is_some() {
            return Err(
                "plant option `disturbance` is not available in QuadrotorPlant.fmu: allowed none"
                    .into(),
            );
        }
        let seed = i32::try_from(seed).map_err(|_| {
            format!(
                "`seed` = {seed} is out of range for QuadrotorPlant.fmu: allowed 0..=2147483647"
            )
        })?;
        let mut p = PlantParameters {
            config: PlantConfig {
                faults: Vec::new(),
                ..config.clone()
            },
            initial: *initial,
            seed,
            faults: [FaultSlot::default(); FAULT_SLOTS],
            ..PlantParameters::default()
        };
        if let MotorModel::FirstOrder {
            time_constant,
            time_constant_down,
            slew_limit,
        } = config.motor
        {
            p.motor_kind = 1;
            p.motor_time_constant = time_constant;
            p.motor_time_constant_down = time_constant_down.unwrap_or(0.0);
            p.motor_slew_limit = slew_limit.unwrap_or(0.0);
        }
        for (slot, e) in p.faults.iter_mut().zip(&config.faults) {
            *slot = FaultSlot::from_event(e);
        }
        Ok(p)
    }

    /// The library's configuration, validated by the library (errors name the field).
    pub fn plant_config(&self) -> Result<PlantConfig, String> {
        let mut c = self.config.clone();
        c.motor = match self.motor_kind {
            0 => MotorModel::Ideal,
            1 => MotorModel::FirstOrder {
                time_constant: self.motor_time_constant,
                time_constant_down: (self.motor_time_constant_down > 0.0)
                    .then_some(self.motor_time_constant_down),
                slew_limit: (self.motor_slew_limit > 0.0).then_some(self.motor_slew_limit),
            },
            k => {
                return Err(format!(
                    "parameter `motor.kind` = {k} is out of range: allowed 0 ideal, 1 first-order"
                ))
            }
        };
        c.faults.clear();
        for (i, s) in self.faults.iter().enumerate() {
            if s.rotor == 0 {
                continue;
            }
            let kind = usize::try_from(s.kind)
                .ok()
                .and_then(|k| FAULT_KINDS.get(k))
                .copied()
                .ok_or_else(|| {
                    format!(
                        "parameter `fault[{}].kind` = {} is out of range: allowed 0 thrust, 1 speed, 2 stuck, 3 loss",
                        i + 1,
                        s.kind
                    )
                })?;
            c.faults.push(FaultEvent {
                time: s.time,
                rotor: s.rotor as usize,
                kind,
                level: kind.uses_level().then_some(s.level),
            });
        }
        c.validate().map_err(|e| e.to_string())?;
        self.initial.validate().map_err(|e| e.to_string())?;
        Ok(c)
    }
}

/// The plant inside the FMU (one of the library's two integrators).
#[derive(Clone, Serialize, Deserialize)]
enum Integrator {
    Rapier(Box<RapierPlant>),
    Ode(Box<OdePlant>),
}

impl Integrator {
    fn plant(&self) -> &dyn Plant {
        match self {
            Integrator::Rapier(p) => p.as_ref(),
            Integrator::Ode(p) => p.as_ref(),
        }
    }

    fn plant_mut(&mut self) -> &mut dyn Plant {
        match self {
            Integrator::Rapier(p) => p.as_mut(),
            Integrator::Ode(p) => p.as_mut(),
        }
    }
}

/// A running plant: integrator, sensor model and the rotor commands in flight.
#[derive(Clone, Serialize, Deserialize)]
struct Simulation {
    integrator: Integrator,
    sensors: SensorModel,
    /// The last `computation_delay_steps` commands, oldest first: each step hands the oldest
    /// to the rotors and queues the one just set.
    in_flight: VecDeque<[f64; 4]>,
}

/// What the outputs show.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
struct Outputs {
    measured: PlantState,
    k_true: [f64; 4],
    crashed: bool,
}

/// The FMU model.
#[derive(Clone)]
pub struct QuadrotorPlantModel {
    params: PlantParameters,
    omega_cmd: [f64; 4],
    sim: Option<Simulation>,
    outputs: Outputs,
    /// The Real outputs `x` .. `k_true[4]` in table order, for the FMI layer's bulk path
    /// ([`Model::real_blocks`]); always equal to `outputs` (written only by
    /// [`QuadrotorPlantModel::set_outputs`]).
    output_block: [f64; OUTPUT_BLOCK_LEN],
    /// A parameter changed since `outputs` were computed (before the plant is built).
    outputs_stale: bool,
}

/// Value reference of `x`, the first Real output (after the four `omega_cmd`).
const OUTPUT_BLOCK_FIRST: u32 = 4;
/// `x` .. `r` (12), `omega_meas[1..4]`, `k_true[1..4]`.
const OUTPUT_BLOCK_LEN: usize = 20;

#[derive(Serialize, Deserialize)]
struct Saved {
    params: PlantParameters,
    omega_cmd: [f64; 4],
    sim: Option<Simulation>,
    outputs: Outputs,
    outputs_stale: bool,
}

fn finite_state(s: &PlantState) -> bool {
    [
        &s.position[..],
        &s.velocity,
        &s.euler,
        &s.body_rates,
        &s.rotor_speeds,
        &s.rotor_effectiveness,
    ]
    .iter()
    .flat_map(|a| a.iter())
    .fold(0.0, |acc, v| acc + v * 0.0)
        == 0.0
}

impl QuadrotorPlantModel {
    /// Stores `o` as the outputs, in `outputs` and in the bulk path's `output_block`.
    fn set_outputs(&mut self, o: Outputs) {
        let m = &o.measured;
        let b = &mut self.output_block;
        b[0..3].copy_from_slice(&m.position);
        b[3..6].copy_from_slice(&m.velocity);
        b[6..9].copy_from_slice(&m.euler);
        b[9..12].copy_from_slice(&m.body_rates);
        b[12..16].copy_from_slice(&m.rotor_speeds);
        b[16..20].copy_from_slice(&o.k_true);
        self.outputs = o;
    }

    /// The parameters as set.
    pub fn parameters(&self) -> &PlantParameters {
        &self.params
    }

    /// A model at its start values but with `params` (used to write SSP parameter sets as the
    /// difference to the start values).
    pub fn with_parameters(params: PlantParameters) -> Self {
        let mut m = <Self as Model>::new();
        m.params = params;
        m
    }

    fn build(&self) -> Result<Simulation, String> {
        let config = self.params.plant_config()?;
        let integrator = match self.params.plant_kind {
            0 => Integrator::Rapier(Box::new(
                RapierPlant::new(&config, &self.params.initial).map_err(|e| e.to_string())?,
            )),
            1 => Integrator::Ode(Box::new(
                OdePlant::new(&config, &self.params.initial).map_err(|e| e.to_string())?,
            )),
            k => {
                return Err(format!(
                    "parameter `plant` = {k} is out of range: allowed 0 rapier, 1 RK4"
                ))
            }
        };
        let sensors = SensorModel::new(&config.sensor_noise, self.params.seed as u64);
        let initial_speeds = integrator.plant().state().rotor_speeds;
        Ok(Simulation {
            integrator,
            sensors,
            in_flight: std::iter::repeat_n(initial_speeds, config.computation_delay_steps)
                .collect(),
        })
    }

    fn parameter_changed(&mut self) {
        self.outputs_stale = true;
    }

    /// Outputs of the simulation after a measurement of its current state.
    fn measure(sim: &mut Simulation) -> Result<Outputs, String> {
        let plant = sim.integrator.plant();
        let truth = plant.state();
        if !finite_state(&truth) {
            return Err(format!(
                "the plant state at t = {} s is not finite: the commands drove the vehicle outside \
                 the plant's numeric range",
                truth.time
            ));
        }
        let crashed = plant.crashed_at().is_some();
        let measured = sim.sensors.measure(&truth);
        Ok(Outputs {
            measured,
            k_true: truth.rotor_effectiveness,
            crashed,
        })
    }
}

impl Model for QuadrotorPlantModel {
    const MODEL_IDENTIFIER: &'static str = "QuadrotorPlant";
    const MODEL_NAME: &'static str = "QuadrotorPlant";
    const GUID: &'static str = "{0e6b7c1f-2a4d-4f0e-8d53-7b9a1c2e4f60}";
    const DESCRIPTION: &'static str = "Quadrotor rigid-body plant (rapier3d or RK4 Newton-Euler) with rotor speed limits, motor model, scheduled rotor faults, seeded sensor noise, yaw damping and ground contact: rotor speed commands in, measured state out";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const AUTHOR: &'static str = "FtSta project";
    const LICENSE: &'static str = "MIT OR Apache-2.0";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 10.0, 0.001);

    fn variables() -> &'static [Variable<Self>] {
        &VARIABLES
    }

    fn units() -> &'static [Unit] {
        UNITS
    }

    fn new() -> Self {
        let params = PlantParameters::default();
        let mut m = QuadrotorPlantModel {
            params,
            omega_cmd: [0.0; 4],
            sim: None,
            outputs: Outputs::default(),
            output_block: [0.0; OUTPUT_BLOCK_LEN],
            outputs_stale: true,
        };
        // The library's defaults are valid: the start values of the outputs are the rest state.
        let _ = m.update_outputs();
        m
    }

    fn update_outputs(&mut self) -> Result<(), String> {
        if self.sim.is_some() || !self.outputs_stale {
            return Ok(());
        }
        // Before the plant exists: the noise-free initial state of a plant built from the
        // parameters as they stand (built and dropped, so no noise is drawn yet).
        let sim = self.build()?;
        let truth = sim.integrator.plant().state();
        self.set_outputs(Outputs {
            measured: truth,
            k_true: truth.rotor_effectiveness,
            crashed: false,
        });
        self.outputs_stale = false;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        let mut sim = self.build()?;
        let outputs = Self::measure(&mut sim)?;
        self.set_outputs(outputs);
        self.sim = Some(sim);
        self.outputs_stale = false;
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        let Some(sim) = self.sim.as_mut() else {
            return Err(
                "the plant is not built: fmi2ExitInitializationMode did not succeed".into(),
            );
        };
        // A step far longer than the vehicle's time constants (attitude: tens of ms) is not
        // integrated faithfully by one fixed step: rapier accepted a 4213 s step (found by
        // fmi-fuzz) and left a state the next 0.1 ms step could not continue. Refused up front,
        // naming the way out, before anything changes.
        let substeps = self.params.config.substeps.max(1);
        let dt = h / substeps as f64;
        if dt > MAX_INTEGRATION_STEP {
            return Err(format!(
                "step size h = {h} s in substeps = {substeps} gives an integration step of {dt} s: \
                 allowed at most {MAX_INTEGRATION_STEP} s (a smaller communication step or more \
                 `substeps`)"
            ));
        }
        sim.in_flight.push_back(self.omega_cmd);
        let acting = sim.in_flight.pop_front().unwrap_or(self.omega_cmd);
        let plant = sim.integrator.plant_mut();
        plant.set_rotor_commands(&acting);
        plant.step(h);
        // A non-finite state cannot be continued: the error puts the instance in the error
        // state (only fmi2FreeInstance or an FMU state saved earlier can follow), so there is
        // nothing to roll back here and no copy of the world is taken per step.
        let outputs = Self::measure(sim)?;
        self.set_outputs(outputs);
        Ok(())
    }

    fn save(&self, out: &mut Vec<u8>) {
        let saved = Saved {
            params: self.params.clone(),
            omega_cmd: self.omega_cmd,
            sim: self.sim.clone(),
            outputs: self.outputs,
            outputs_stale: self.outputs_stale,
        };
        ciborium::into_writer(&saved, &mut *out).expect("plain data always serializes");
    }

    fn load(bytes: &[u8]) -> Result<Self, String> {
        let mut reader = std::io::Cursor::new(bytes);
        let saved: Saved = ciborium::from_reader(&mut reader)
            .map_err(|e| format!("serialized model data cannot be read: {e}"))?;
        let rest = bytes.len() - reader.position() as usize;
        if rest != 0 {
            return Err(format!(
                "serialized model data has {rest} unexpected trailing bytes"
            ));
        }
        saved.params.plant_config()?;
        if !saved.omega_cmd.iter().all(|w| w.is_finite()) {
            return Err("serialized model data holds a non-finite rotor command".into());
        }
        if !finite_state(&saved.outputs.measured)
            || !saved.outputs.k_true.iter().all(|k| k.is_finite())
        {
            return Err("serialized model data holds a non-finite output".into());
        }
        if let Some(sim) = &saved.sim {
            let consistent = match &sim.integrator {
                Integrator::Rapier(p) => p.checked_state().is_some_and(|s| finite_state(&s)),
                Integrator::Ode(p) => finite_state(&p.state()),
            };
            if !consistent {
                return Err("serialized model data holds a plant without its body or with a non-finite state".into());
            }
            let delay = saved.params.config.computation_delay_steps;
            if sim.in_flight.len() != delay
                || !sim.in_flight.iter().flatten().all(|w| w.is_finite())
            {
                return Err(format!(
                    "serialized model data holds {} rotor commands in flight for \
                     computation_delay_steps = {delay}, or a non-finite one",
                    sim.in_flight.len()
                ));
            }
        }
        let mut model = QuadrotorPlantModel {
            params: saved.params,
            omega_cmd: saved.omega_cmd,
            sim: saved.sim,
            outputs: saved.outputs,
            output_block: [0.0; OUTPUT_BLOCK_LEN],
            outputs_stale: saved.outputs_stale,
        };
        model.set_outputs(saved.outputs);
        Ok(model)
    }

    fn real_blocks() -> &'static [RealBlock<Self>] {
        REAL_BLOCKS
    }

    fn documentation_html() -> String {
        format!(
            "<p>The plant is the co-simulation host's own: a rapier3d (f64) rigid body with the rotor forces at the \
             mount points (<code>plant</code> = 0), or the Newton&ndash;Euler equations with fixed-step RK4 \
             (<code>plant</code> = 1); the rotor layer (speed limit [0, <code>omega_max</code>], motor model, fault \
             schedule) and the seeded Gaussian sensor noise are shared with the host, so an SSP run and the host's \
             built-in run of a scenario agree to rounding.</p>\
             <p><code>fmi2DoStep(t, h)</code> holds <code>omega_cmd[*]</code> (limited to [0, <code>omega_max</code>]; \
             the host's convention) over [<i>t</i>, <i>t</i>+<i>h</i>) in <code>substeps</code> integration steps and \
             leaves at the outputs the state at <i>t</i>+<i>h</i> as measured (one noise draw per communication \
             point, stream ChaCha8 from <code>seed</code>), the true thrust effectiveness <code>k_true[*]</code> \
             (wire it to the controller's <code>k_ext</code> for allocation 2) and <code>crashed</code> (ground \
             contact, with <code>ground</code> = true; the plant keeps integrating, the contact is the signal). \
             With <code>computation_delay_steps</code> = <i>d</i> &gt; 0 the command set for <i>t<sub>i</sub></i> \
             acts over [<i>t<sub>i+d</sub></i>, <i>t<sub>i+d+1</sub></i>) instead (the flight computer's computation \
             and transport delay); until the first command arrives the rotors keep their initial speeds. \
             A master that sends 0 rad/s before its first exchange (fmpy's SSP master starts every connector at 0 \
             and moves no value at initialization) stops the rotors for that one step: the vehicle, starting at \
             hover speed, falls freely for one step (g h&sup2;/2 = 4.9 &micro;m at 1 kHz) and the next \
             <code>omega_meas</code> reads 0.</p>\
             <p>All parameters are fixed: <code>fmi2ExitInitializationMode</code> builds the plant and checks the \
             whole configuration, naming the first offending parameter. Fault slots <code>fault[1..{FAULT_SLOTS}]</code> \
             with <code>rotor</code> = 0 are unused; fault times count from the start of the plant (time 0 at \
             <code>fmi2ExitInitializationMode</code>). FMU states hold the whole plant, rapier's world included, so \
             a master can roll it back and step again to the bit.</p>\
             <p>Frames: world frame with z up; body frame x forward, y left, z up; attitude as ZYX Euler angles (roll \
             <code>phi</code>, pitch <code>theta</code>, yaw <code>psi</code>); body rates p, q, r in the body frame. \
             Rotor numbering and spin directions as in eq. (6) of the paper.</p>"
        )
    }
}

type M = QuadrotorPlantModel;

/// The rows a master moves every step, stored as plain arrays too, for the FMI layer's bulk
/// path: the four rotor commands (value references 0..4, the rows' own storage) and the 20 Real
/// outputs. (The layer checks each block against the table and ignores one that does not fit;
/// the model's tests check that none is ignored and that each reads and writes the rows'
/// storage.)
static REAL_BLOCKS: &[RealBlock<M>] = &[
    RealBlock {
        first: 0,
        len: 4,
        values: |m| &m.omega_cmd,
        values_mut: Some(|m| &mut m.omega_cmd),
        // The setters only store the command; the step reads it.
        changed: |_| {},
    },
    RealBlock::outputs(OUTPUT_BLOCK_FIRST, OUTPUT_BLOCK_LEN as u32, |m| {
        &m.output_block
    }),
];

macro_rules! output {
    ($name:literal, $unit:literal, $desc:literal, $($path:tt)+) => {
        Variable::<M> {
            name: $name,
            description: $desc,
            causality: Causality::Output,
            variability: Variability::Continuous,
            value: Value::Real {
                unit: $unit,
                range: RealRange::FINITE,
                get: |m| m.outputs.$($path)+,
                set: None,
            },
            initial_dependencies: &[],
        }
    };
}

macro_rules! input {
    ($name:literal, $i:literal) => {
        Variable::<M> {
            name: $name,
            description: concat!(
                "Speed command of rotor ",
                $i,
                " (numbering of eq. (6)), held over the step; limited to [0, omega_max]"
            ),
            causality: Causality::Input,
            variability: Variability::Continuous,
            value: Value::Real {
                unit: "rad/s",
                range: RealRange::FINITE,
                get: |m| m.omega_cmd[$i - 1],
                set: Some(|m, v| m.omega_cmd[$i - 1] = v),
            },
            initial_dependencies: &[],
        }
    };
}

macro_rules! real_parameter {
    ($name:literal, $unit:literal, $range:expr, $desc:literal, $($path:tt)+) => {
        Variable::<M> {
            name: $name,
            description: $desc,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            value: Value::Real {
                unit: $unit,
                range: $range,
                get: |m| m.params.$($path)+,
                set: Some(|m, v| {
                    m.params.$($path)+ = v;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
}

macro_rules! int_parameter {
    ($name:literal, $min:expr, $max:expr, $desc:literal, $($path:tt)+) => {
        Variable::<M> {
            name: $name,
            description: $desc,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            value: Value::Integer {
                range: IntRange { min: $min, max: $max, even: false },
                get: |m| m.params.$($path)+,
                set: Some(|m, v| {
                    m.params.$($path)+ = v;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
}

/// One row of fault slot `$n` (1-based, a literal so that the name and description are
/// `concat!`ed at compile time), field `$i` = `$n` − 1 of the parameters.
macro_rules! fault_row {
    (rotor, $n:literal, $i:literal) => {
        Variable::<M> {
            name: concat!("fault[", $n, "].rotor"),
            description: concat!(
                "Fault event ",
                $n,
                ": rotor 1..4 it hits (numbering of eq. (6)); 0 = no event in this slot"
            ),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            value: Value::Integer {
                range: IntRange {
                    min: 0,
                    max: 4,
                    even: false,
                },
                get: |m| m.params.faults[$i].rotor,
                set: Some(|m, v| {
                    m.params.faults[$i].rotor = v;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
    (time, $n:literal, $i:literal) => {
        Variable::<M> {
            name: concat!("fault[", $n, "].time"),
            description: concat!(
                "Fault event ",
                $n,
                ": time at which it starts, counted from the start of the plant"
            ),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            value: Value::Real {
                unit: "s",
                range: RealRange::NON_NEGATIVE,
                get: |m| m.params.faults[$i].time,
                set: Some(|m, v| {
                    m.params.faults[$i].time = v;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
    (kind, $n:literal, $i:literal) => {
        Variable::<M> {
            name: concat!("fault[", $n, "].kind"),
            description: concat!("Fault event ", $n, ": 0 thrust (propeller damage: thrust and drag x level, speed as commanded), 1 speed (motor: spins at sqrt(level) x command), 2 stuck (speed frozen), 3 loss (no thrust, speed 0)"),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            value: Value::Integer {
                range: IntRange { min: 0, max: 3, even: false },
                get: |m| m.params.faults[$i].kind,
                set: Some(|m, v| {
                    m.params.faults[$i].kind = v;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
    (level, $n:literal, $i:literal) => {
        Variable::<M> {
            name: concat!("fault[", $n, "].level"),
            description: concat!("Fault event ", $n, ": thrust effectiveness k left to the rotor (kinds 0 and 1; ignored for stuck and loss)"),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            value: Value::Real {
                unit: "1",
                range: RealRange::closed(0.0, 1.0),
                get: |m| m.params.faults[$i].level,
                set: Some(|m, v| {
                    m.params.faults[$i].level = v;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
}

/// The table without the outputs' initial dependencies (filled in by [`VARIABLES`]).
const ROWS: [Variable<M>; TABLE_LEN] = [
        input!("omega_cmd[1]", 1),
        input!("omega_cmd[2]", 2),
        input!("omega_cmd[3]", 3),
        input!("omega_cmd[4]", 4),
        output!("x", "m", "Measured position x, world frame (z up)", measured.position[0]),
        output!("y", "m", "Measured position y, world frame (z up)", measured.position[1]),
        output!("z", "m", "Measured position z (altitude), world frame (z up)", measured.position[2]),
        output!("vx", "m/s", "Measured velocity x, world frame", measured.velocity[0]),
        output!("vy", "m/s", "Measured velocity y, world frame", measured.velocity[1]),
        output!("vz", "m/s", "Measured velocity z, world frame (z up)", measured.velocity[2]),
        output!("phi", "rad", "Measured roll angle, ZYX Euler angles of eq. (1)", measured.euler[0]),
        output!("theta", "rad", "Measured pitch angle, ZYX Euler angles of eq. (1)", measured.euler[1]),
        output!("psi", "rad", "Measured yaw angle, ZYX Euler angles of eq. (1)", measured.euler[2]),
        output!("p", "rad/s", "Measured angular velocity about body x (forward), body frame", measured.body_rates[0]),
        output!("q", "rad/s", "Measured angular velocity about body y (left), body frame", measured.body_rates[1]),
        output!("r", "rad/s", "Measured angular velocity about body z (up), body frame", measured.body_rates[2]),
        output!("omega_meas[1]", "rad/s", "Measured speed of rotor 1 (numbering of eq. (6)), >= 0", measured.rotor_speeds[0]),
        output!("omega_meas[2]", "rad/s", "Measured speed of rotor 2 (numbering of eq. (6)), >= 0", measured.rotor_speeds[1]),
        output!("omega_meas[3]", "rad/s", "Measured speed of rotor 3 (numbering of eq. (6)), >= 0", measured.rotor_speeds[2]),
        output!("omega_meas[4]", "rad/s", "Measured speed of rotor 4 (numbering of eq. (6)), >= 0", measured.rotor_speeds[3]),
        output!("k_true[1]", "1", "True thrust effectiveness of rotor 1 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller's k_ext[1] for allocation 2", k_true[0]),
        output!("k_true[2]", "1", "True thrust effectiveness of rotor 2 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller's k_ext[2] for allocation 2", k_true[1]),
        output!("k_true[3]", "1", "True thrust effectiveness of rotor 3 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller's k_ext[3] for allocation 2", k_true[2]),
        output!("k_true[4]", "1", "True thrust effectiveness of rotor 4 (1 healthy, 0 lost; a stuck rotor reads 1): wire to the controller's k_ext[4] for allocation 2", k_true[3]),
        Variable::<M> {
            name: "crashed",
            description: "The airframe has touched the ground (ground = true); the plant keeps integrating",
            causality: Causality::Output,
            variability: Variability::Discrete,
            value: Value::Boolean {
                get: |m| m.outputs.crashed,
                set: None,
            },
            initial_dependencies: &[],
        },
        real_parameter!("mass", "kg", RealRange::POSITIVE, "True total mass m (Table 1 by default)", config.params.mass),
        real_parameter!("arm_length", "m", RealRange::POSITIVE, "True distance l from the centre of mass to each rotor axis", config.params.arm_length),
        real_parameter!("rotor_inertia", "kg.m2", RealRange::NON_NEGATIVE, "True moment of inertia J_R of one rotor about its spin axis", config.params.rotor_inertia),
        real_parameter!("inertia_x", "kg.m2", RealRange::POSITIVE, "True principal moment of inertia I_x about body x", config.params.inertia_x),
        real_parameter!("inertia_y", "kg.m2", RealRange::POSITIVE, "True principal moment of inertia I_y about body y", config.params.inertia_y),
        real_parameter!("inertia_z", "kg.m2", RealRange::POSITIVE, "True principal moment of inertia I_z about body z", config.params.inertia_z),
        real_parameter!("thrust_coefficient", "N.s2/rad2", RealRange::POSITIVE, "True thrust coefficient K_f: rotor thrust = K_f omega^2", config.params.thrust_coefficient),
        real_parameter!("drag_coefficient", "N.m.s2/rad2", RealRange::POSITIVE, "True drag-torque coefficient K_m: reaction torque = K_m omega^2", config.params.drag_coefficient),
        real_parameter!("omega_max", "rad/s", RealRange::POSITIVE, "Maximum rotor speed: commands are limited to [0, omega_max]", config.params.omega_max),
        real_parameter!("gravity", "m/s2", RealRange::POSITIVE, "Gravitational acceleration g, along -z of the world frame", config.params.gravity),
        int_parameter!("motor.kind", 0, 1, "Motor model: 0 = ideal (speed = limited command at once, the paper's assumption); 1 = first-order lag with motor.time_constant", motor_kind),
        real_parameter!("motor.time_constant", "s", RealRange::POSITIVE, "Time constant T of the first-order motor, T dw/dt = w_target - w (motor.kind = 1)", motor_time_constant),
        real_parameter!("motor.time_constant_down", "s", RealRange::NON_NEGATIVE, "Time constant of the first-order motor while the speed falls (motor.kind = 1); 0 = motor.time_constant", motor_time_constant_down),
        real_parameter!("motor.slew_limit", "rad/s2", RealRange::NON_NEGATIVE, "Largest rotor acceleration |dw/dt| of the first-order motor (motor.kind = 1); 0 = no limit", motor_slew_limit),
    fault_row!(rotor, 1, 0),
    fault_row!(time, 1, 0),
    fault_row!(kind, 1, 0),
    fault_row!(level, 1, 0),
    fault_row!(rotor, 2, 1),
    fault_row!(time, 2, 1),
    fault_row!(kind, 2, 1),
    fault_row!(level, 2, 1),
    fault_row!(rotor, 3, 2),
    fault_row!(time, 3, 2),
    fault_row!(kind, 3, 2),
    fault_row!(level, 3, 2),
    fault_row!(rotor, 4, 3),
    fault_row!(time, 4, 3),
    fault_row!(kind, 4, 3),
    fault_row!(level, 4, 3),
        real_parameter!("sensor_noise.position", "m", RealRange::NON_NEGATIVE, "Standard deviation of the Gaussian noise on each measured position component (0 = exact)", config.sensor_noise.position),
        real_parameter!("sensor_noise.velocity", "m/s", RealRange::NON_NEGATIVE, "Standard deviation of the Gaussian noise on each measured velocity component", config.sensor_noise.velocity),
        real_parameter!("sensor_noise.euler", "rad", RealRange::NON_NEGATIVE, "Standard deviation of the Gaussian noise on each measured Euler angle", config.sensor_noise.euler),
        real_parameter!("sensor_noise.body_rates", "rad/s", RealRange::NON_NEGATIVE, "Standard deviation of the Gaussian noise on each measured body rate", config.sensor_noise.body_rates),
        real_parameter!("sensor_noise.rotor_speeds", "rad/s", RealRange::NON_NEGATIVE, "Standard deviation of the Gaussian noise on each measured rotor speed (readings stay >= 0)", config.sensor_noise.rotor_speeds),
        int_parameter!("seed", 0, i32::MAX, "Seed of the measurement-noise stream (ChaCha8), so a run is reproducible", seed),
        real_parameter!("yaw_damping", "N.m.s/rad", RealRange::NON_NEGATIVE, "Aerodynamic yaw damping c: torque -c r about body z", config.yaw_damping),
        Variable::<M> {
            name: "ground",
            description: "A ground plane at ground_height exists; touching it sets crashed",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            value: Value::Boolean {
                get: |m| m.params.config.ground,
                set: Some(|m, v| {
                    m.params.config.ground = v;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        },
        real_parameter!("ground_height", "m", RealRange::FINITE, "Height of the ground plane, world z", config.ground_height),
        int_parameter!("plant", 0, 1, "Integrator: 0 = rapier3d rigid body; 1 = Newton-Euler equations with fixed-step RK4", plant_kind),
        Variable::<M> {
            name: "substeps",
            description: "Plant integration steps per communication step",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            value: Value::Integer {
                range: IntRange { min: 1, max: quadrotor_plant::config::MAX_SUBSTEPS as i32, even: false },
                get: |m| m.params.config.substeps as i32,
                set: Some(|m, v| {
                    // The table's range (1..=MAX_SUBSTEPS) is checked before this is called.
                    m.params.config.substeps = v.max(1) as usize;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        },
        real_parameter!("initial.x", "m", RealRange::FINITE, "Initial position x, world frame", initial.position[0]),
        real_parameter!("initial.y", "m", RealRange::FINITE, "Initial position y, world frame", initial.position[1]),
        real_parameter!("initial.z", "m", RealRange::FINITE, "Initial position z (altitude), world frame (z up)", initial.position[2]),
        real_parameter!("initial.vx", "m/s", RealRange::FINITE, "Initial velocity x, world frame", initial.velocity[0]),
        real_parameter!("initial.vy", "m/s", RealRange::FINITE, "Initial velocity y, world frame", initial.velocity[1]),
        real_parameter!("initial.vz", "m/s", RealRange::FINITE, "Initial velocity z, world frame", initial.velocity[2]),
        real_parameter!("initial.phi", "rad", RealRange::FINITE, "Initial roll angle (ZYX Euler)", initial.euler[0]),
        real_parameter!("initial.theta", "rad", RealRange::open(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2), "Initial pitch angle (ZYX Euler), inside (-pi/2, pi/2)", initial.euler[1]),
        real_parameter!("initial.psi", "rad", RealRange::FINITE, "Initial yaw angle (ZYX Euler)", initial.euler[2]),
        real_parameter!("initial.p", "rad/s", RealRange::FINITE, "Initial angular velocity about body x", initial.body_rates[0]),
        real_parameter!("initial.q", "rad/s", RealRange::FINITE, "Initial angular velocity about body y", initial.body_rates[1]),
        real_parameter!("initial.r", "rad/s", RealRange::FINITE, "Initial angular velocity about body z", initial.body_rates[2]),
        Variable::<M> {
            name: "computation_delay_steps",
            description: "Computation delay in communication steps: the rotor command set for t_i acts from t_(i+d) on; until then the rotors keep their initial speeds (0 = none, the paper's setting)",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            value: Value::Integer {
                range: IntRange { min: 0, max: quadrotor_plant::config::MAX_DELAY_STEPS as i32, even: false },
                get: |m| m.params.config.computation_delay_steps as i32,
                set: Some(|m, v| {
                    // The table's range (0..=MAX_DELAY_STEPS) is checked before this is called.
                    m.params.config.computation_delay_steps = v.max(0) as usize;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        },
];

/// Number of rows of the table.
const TABLE_LEN: usize = 79;

const fn parameter_count(rows: &[Variable<M>]) -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < rows.len() {
        if matches!(rows[i].causality, Causality::Parameter) {
            n += 1;
        }
        i += 1;
    }
    n
}

/// Names of the table's parameters, in table order.
const fn parameter_names<const K: usize>(rows: &[Variable<M>]) -> [&'static str; K] {
    let mut names = [""; K];
    let (mut i, mut k) = (0, 0);
    while i < rows.len() {
        if matches!(rows[i].causality, Causality::Parameter) {
            names[k] = rows[i].name;
            k += 1;
        }
        i += 1;
    }
    assert!(k == K);
    names
}

/// Before the first step every output is the initial measurement, which depends on every
/// parameter (state, vehicle through the hover speed, noise, seed) and on no input.
static PARAMETER_NAMES: [&str; parameter_count(&ROWS)] = parameter_names(&ROWS);

const fn with_initial_dependencies(
    mut rows: [Variable<M>; TABLE_LEN],
    deps: &'static [&'static str],
) -> [Variable<M>; TABLE_LEN] {
    let mut i = 0;
    while i < TABLE_LEN {
        if matches!(rows[i].causality, Causality::Output) {
            rows[i].initial_dependencies = deps;
        }
        i += 1;
    }
    rows
}

/// The variable table (value reference = index): static data, built at compile time, so a
/// host that loads and unloads the library allocates nothing for it.
pub static VARIABLES: [Variable<M>; TABLE_LEN] = with_initial_dependencies(ROWS, &PARAMETER_NAMES);

/// Units with their SI base-unit exponents.
pub static UNITS: &[Unit] = &[
    Unit::new("rad/s2", 0, 0, -2, 1),
    Unit::new("m", 0, 1, 0, 0),
    Unit::new("m/s", 0, 1, -1, 0),
    Unit::new("m/s2", 0, 1, -2, 0),
    Unit::new("rad", 0, 0, 0, 1),
    Unit::new("rad/s", 0, 0, -1, 1),
    Unit::new("s", 0, 0, 1, 0),
    Unit::new("kg", 1, 0, 0, 0),
    Unit::new("kg.m2", 1, 2, 0, 0),
    Unit::new("N.s2/rad2", 1, 1, 0, -2),
    Unit::new("N.m.s2/rad2", 1, 2, 0, -2),
    Unit::new("N.m.s/rad", 1, 2, -1, -1),
    Unit::new("1", 0, 0, 0, 0),
];
