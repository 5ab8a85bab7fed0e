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
    FaultEvent, FaultKind, InitialState, MotorModel, NoiseStream, OdeDynamics, OdePlant, Plant,
    PlantConfig, PlantState, RapierDynamics, RapierPlant, SensorModel,
};

/// Longest integration step the plant takes, s: `h / substeps` above it is refused by
/// `fmi2DoStep`. The scenarios integrate at 1 ms and the fuzzer's ordinary steps reach 0.1 s;
/// far beyond that one fixed step of the rigid body no longer simulates the vehicle.
pub const MAX_INTEGRATION_STEP: f64 = 0.1;
/// Number of fault-event slots (`fault[1..=N].*`); a slot with rotor 0 is unused.
pub const FAULT_SLOTS: usize = 4;

/// The parameters' ranges: what a physical multirotor can have, wide enough for any vehicle from
/// a gram-scale micro drone to a heavy-lift octocopter, narrow enough that no product the plant
/// forms (thrust K_f·Ω², noise σ·z, kinematics over a run) overflows. A value beyond them is
/// refused by the setter, naming the range.
pub mod ranges {
    use fmi2_export::RealRange;

    /// (0, max].
    const fn positive_up_to(max: f64) -> RealRange {
        RealRange {
            min: 0.0,
            min_open: true,
            max,
            max_open: false,
        }
    }

    /// Total mass, kg: up to 10 t.
    pub const MASS: RealRange = positive_up_to(1e4);
    /// Arm length, m: up to 100 m.
    pub const ARM_LENGTH: RealRange = positive_up_to(100.0);
    /// One rotor's spin inertia, kg·m².
    pub const ROTOR_INERTIA: RealRange = RealRange::closed(0.0, 1e3);
    /// Principal moments of inertia, kg·m².
    pub const INERTIA: RealRange = positive_up_to(1e6);
    /// Thrust and drag-torque coefficients, N·s²/rad² and N·m·s²/rad².
    pub const ROTOR_COEFFICIENT: RealRange = positive_up_to(1e3);
    /// Largest rotor speed, rad/s: 1e5 rad/s is ten times the fastest small brushless motor.
    pub const OMEGA_MAX: RealRange = positive_up_to(1e5);
    /// Gravitational acceleration, m/s²: a magnitude along −z of the world frame (never a
    /// sign), up to 100 m/s² (Jupiter's is 24.8).
    pub const GRAVITY: RealRange = positive_up_to(100.0);
    /// First-order motor time constant, s.
    pub const TIME_CONSTANT: RealRange = positive_up_to(1e3);
    /// Time constant while slowing down, s (0 = the rising one).
    pub const TIME_CONSTANT_DOWN: RealRange = RealRange::closed(0.0, 1e3);
    /// Largest rotor acceleration, rad/s² (0 = no limit).
    pub const SLEW_LIMIT: RealRange = RealRange::closed(0.0, 1e9);
    /// Fault start time, s: up to 1e9 s (three decades of flight).
    pub const FAULT_TIME: RealRange = RealRange::closed(0.0, 1e9);
    /// Standard deviation of the position noise, m.
    pub const NOISE_POSITION: RealRange = RealRange::closed(0.0, 1e3);
    /// Standard deviation of the velocity noise, m/s.
    pub const NOISE_VELOCITY: RealRange = RealRange::closed(0.0, 1e3);
    /// Standard deviation of the Euler-angle noise, rad.
    pub const NOISE_EULER: RealRange = RealRange::closed(0.0, 10.0);
    /// Standard deviation of the body-rate noise, rad/s.
    pub const NOISE_BODY_RATES: RealRange = RealRange::closed(0.0, 1e3);
    /// Standard deviation of the rotor-speed noise, rad/s (up to the largest `omega_max`).
    pub const NOISE_ROTOR_SPEEDS: RealRange = RealRange::closed(0.0, 1e5);
    /// Yaw damping, N·m·s/rad.
    pub const YAW_DAMPING: RealRange = RealRange::closed(0.0, 1e6);
    /// A position or height, m: within 1000 km of the origin.
    pub const POSITION: RealRange = RealRange::closed(-1e6, 1e6);
    /// A velocity component, m/s.
    pub const VELOCITY: RealRange = RealRange::closed(-1e4, 1e4);
    /// A body rate, rad/s.
    pub const BODY_RATE: RealRange = RealRange::closed(-1e4, 1e4);
    /// Roll or yaw angle, rad: a thousand turns either way.
    pub const ANGLE: RealRange =
        RealRange::closed(-2e3 * std::f64::consts::PI, 2e3 * std::f64::consts::PI);
}

/// Motor time constant used when the importer selects the first-order motor without setting
/// one, s (a small quadrotor's ESC and motor).
pub const DEFAULT_MOTOR_TIME_CONSTANT: f64 = 0.02;

/// One fault-event slot as the FMU's parameters hold it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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

/// Fault kind codes of `fault[i].kind`: the code of a kind is its index.
pub const FAULT_KINDS: [FaultKind; 4] = [
    FaultKind::Thrust,
    FaultKind::Speed,
    FaultKind::Stuck,
    FaultKind::Loss,
];

/// The `fault[i].kind` code of a library fault kind (its index in [`FAULT_KINDS`]).
pub fn fault_kind_code(kind: FaultKind) -> i32 {
    FAULT_KINDS.iter().position(|k| *k == kind).unwrap_or(0) as i32
}

/// Codes of `motor.kind`.
pub mod motor_kind {
    /// Speed = limited command at once (the paper's assumption).
    pub const IDEAL: i32 = 0;
    /// First-order lag with `motor.time_constant`.
    pub const FIRST_ORDER: i32 = 1;
}

impl FaultSlot {
    /// The slot for a library fault event.
    pub fn from_event(e: &FaultEvent) -> Self {
        FaultSlot {
            rotor: e.rotor as i32,
            time: e.time,
            kind: fault_kind_code(e.kind),
            level: e.level.unwrap_or(0.0),
        }
    }
}

/// Everything the parameters set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
            MotorModel::FirstOrder { time_constant, .. } => {
                (motor_kind::FIRST_ORDER, time_constant)
            }
            _ => (motor_kind::IDEAL, DEFAULT_MOTOR_TIME_CONSTANT),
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
            p.motor_kind = motor_kind::FIRST_ORDER;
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
            motor_kind::IDEAL => MotorModel::Ideal,
            motor_kind::FIRST_ORDER => MotorModel::FirstOrder {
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
#[derive(Clone)]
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
#[derive(Clone)]
struct Simulation {
    integrator: Integrator,
    sensors: SensorModel,
    /// The last `computation_delay_steps` commands, oldest first: each step hands the oldest
    /// to the rotors and queues the one just set.
    in_flight: VecDeque<[f64; 4]>,
}

/// What the outputs show.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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

/// The serialized model: the parameters, inputs and outputs and, once the plant is built, only
/// its dynamic state. Loading rebuilds the plant from the (validated) parameters and carries the
/// dynamic state over, checked (`quadrotor_plant::restore`): a blob cannot bring its own solver
/// settings, substeps, rotor limits, gravity or fault schedule.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Saved {
    params: PlantParameters,
    omega_cmd: [f64; 4],
    sim: Option<SavedSimulation>,
    outputs: Outputs,
    outputs_stale: bool,
}

/// The dynamic state of a built plant.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SavedSimulation {
    plant: SavedPlant,
    noise: NoiseStream,
    /// The rotor commands in flight, oldest first (checked against `computation_delay_steps`).
    in_flight: VecDeque<[f64; 4]>,
}

/// The dynamic state of the integrator, of the kind `plant` selects.
#[derive(Serialize, Deserialize)]
enum SavedPlant {
    Rapier(RapierDynamics),
    Ode(OdeDynamics),
}

/// Deepest nesting of CBOR arrays and maps the loader follows. The saved model nests at most 6
/// deep (model, simulation, plant kind, rotors, condition); a crafted blob nesting hundreds of
/// maps is refused before the parser's recursion can exhaust a small thread's stack (the test
/// `deeply_nested_cbor_is_refused_on_a_small_stack` runs it on 128 KiB).
pub const CBOR_RECURSION_LIMIT: usize = 16;

/// Largest distance of a saved measurement from the truth, in standard deviations of its
/// noise: the Gaussian sampler draws nothing near it (P(|z| > 64) is below 1e-890), so only a
/// crafted state exceeds it.
pub const MEASUREMENT_SIGMAS: f64 = 64.0;

/// Relative tolerance between the plant's clock and the instance's in a deserialized state.
pub const CLOCK_TOLERANCE: f64 = 1e-6;

/// Names of the Real outputs in `output_block` order, for errors.
fn output_name(i: usize) -> &'static str {
    VARIABLES[OUTPUT_BLOCK_FIRST as usize + i].name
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
        let outputs = Outputs {
            measured,
            k_true: truth.rotor_effectiveness,
            crashed,
        };
        Self::check_outputs(&outputs, truth.time)?;
        Ok(outputs)
    }

    /// Every Real output finite, else an error naming the first one that is not.
    fn check_outputs(o: &Outputs, time: f64) -> Result<(), String> {
        let m = &o.measured;
        let values = m
            .position
            .iter()
            .chain(&m.velocity)
            .chain(&m.euler)
            .chain(&m.body_rates)
            .chain(&m.rotor_speeds)
            .chain(&o.k_true);
        for (i, v) in values.enumerate() {
            if !v.is_finite() {
                return Err(format!(
                    "output `{}` = {v} at plant time {time} s is not finite: the vehicle or its \
                     measurement left the plant's numeric range (parameters or commands far \
                     outside a physical vehicle)",
                    output_name(i)
                ));
            }
        }
        Ok(())
    }

    /// A saved measurement `m` of the plant's state `truth` must be one the sensor model can
    /// draw: the same time, and each component within [`MEASUREMENT_SIGMAS`] standard deviations
    /// of the truth (exactly the truth where the deviation is 0).
    fn check_measurement(
        m: &PlantState,
        truth: &PlantState,
        noise: &quadrotor_plant::SensorNoise,
    ) -> Result<(), String> {
        if m.time != truth.time {
            return Err(format!(
                "serialized model data holds a measurement at t = {} s of a plant at t = {} s",
                m.time, truth.time
            ));
        }
        let groups: [(&str, &[f64], &[f64], f64); 5] = [
            ("position", &m.position, &truth.position, noise.position),
            ("velocity", &m.velocity, &truth.velocity, noise.velocity),
            ("euler", &m.euler, &truth.euler, noise.euler),
            (
                "body_rates",
                &m.body_rates,
                &truth.body_rates,
                noise.body_rates,
            ),
            (
                "rotor_speeds",
                &m.rotor_speeds,
                &truth.rotor_speeds,
                noise.rotor_speeds,
            ),
        ];
        for (name, measured, true_values, sigma) in groups {
            for (i, (a, b)) in measured.iter().zip(true_values).enumerate() {
                if (a - b).abs() > MEASUREMENT_SIGMAS * sigma {
                    return Err(format!(
                        "serialized model data holds measured {name}[{i}] = {a}, the plant's is \
                         {b}: allowed within {MEASUREMENT_SIGMAS} x sensor_noise.{name} = {sigma}"
                    ));
                }
            }
        }
        // The rest of the measurement is no output but is kept in the state: the sensor model
        // copies the effectiveness and derives the quaternion (from the noisy angles when they
        // carry noise), so both are determined by what was checked above.
        for (i, (a, b)) in m
            .rotor_effectiveness
            .iter()
            .zip(&truth.rotor_effectiveness)
            .enumerate()
        {
            if a.to_bits() != b.to_bits() {
                return Err(format!(
                    "serialized model data holds measured rotor_effectiveness[{i}] = {a}, the \
                     plant's is {b}: the sensors pass it on unchanged"
                ));
            }
        }
        let quaternion = if noise.euler > 0.0 {
            quadrotor_plant::quaternion_from_euler(m.euler)
        } else {
            truth.quaternion
        };
        // 1e-12 on components of magnitude <= 1: room for the rounding of recomputing the
        // quaternion, far below any change a crafted value would make; NaN fails the test.
        let off = m
            .quaternion
            .iter()
            .zip(&quaternion)
            .any(|(a, b)| (a - b).abs().is_nan() || (a - b).abs() > 1e-12);
        if off {
            return Err(format!(
                "serialized model data holds measured quaternion {:?}, the sensor model \
                 gives {quaternion:?}: allowed within 1e-12",
                m.quaternion
            ));
        }
        Ok(())
    }

    /// The simulation of `params` (validated into `config`) continuing from `saved`.
    fn restore_simulation(
        params: &PlantParameters,
        config: &PlantConfig,
        saved: &SavedSimulation,
    ) -> Result<Simulation, String> {
        let e = |e: quadrotor_plant::PlantError| format!("serialized model data: {e}");
        let integrator = match (params.plant_kind, &saved.plant) {
            (0, SavedPlant::Rapier(d)) => Integrator::Rapier(Box::new(
                RapierPlant::restore(config, &params.initial, d, MAX_INTEGRATION_STEP)
                    .map_err(e)?,
            )),
            (1, SavedPlant::Ode(d)) => Integrator::Ode(Box::new(
                OdePlant::restore(config, &params.initial, d, MAX_INTEGRATION_STEP).map_err(e)?,
            )),
            (k, _) => {
                return Err(format!(
                    "serialized model data holds the state of the other integrator than \
                     parameter `plant` = {k} selects"
                ))
            }
        };
        let sensors = SensorModel::with_stream(&config.sensor_noise, &saved.noise).map_err(e)?;
        Ok(Simulation {
            integrator,
            sensors,
            in_flight: saved.in_flight.clone(),
        })
    }
}

impl Model for QuadrotorPlantModel {
    const MODEL_IDENTIFIER: &'static str = "QuadrotorPlant";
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
            sim: self.sim.as_ref().map(|s| SavedSimulation {
                plant: match &s.integrator {
                    Integrator::Rapier(p) => SavedPlant::Rapier(p.dynamics()),
                    Integrator::Ode(p) => SavedPlant::Ode(p.dynamics()),
                },
                noise: s.sensors.stream(),
                in_flight: s.in_flight.clone(),
            }),
            outputs: self.outputs,
            outputs_stale: self.outputs_stale,
        };
        ciborium::into_writer(&saved, &mut *out).expect("plain data always serializes");
    }

    fn load(bytes: &[u8]) -> Result<Self, String> {
        let mut reader = std::io::Cursor::new(bytes);
        let saved: Saved =
            ciborium::de::from_reader_with_recursion_limit(&mut reader, CBOR_RECURSION_LIMIT)
                .map_err(|e| format!("serialized model data cannot be read: {e}"))?;
        let rest = bytes.len() - reader.position() as usize;
        if rest != 0 {
            return Err(format!(
                "serialized model data has {rest} unexpected trailing bytes"
            ));
        }
        let config = saved.params.plant_config()?;
        if !saved.omega_cmd.iter().all(|w| w.is_finite()) {
            return Err("serialized model data holds a non-finite rotor command".into());
        }
        Self::check_outputs(&saved.outputs, saved.outputs.measured.time)
            .map_err(|e| format!("serialized model data: {e}"))?;
        let sim = match &saved.sim {
            Some(s) => Some(Self::restore_simulation(&saved.params, &config, s)?),
            None => None,
        };
        if let Some(sim) = &sim {
            let plant = sim.integrator.plant();
            let truth = plant.state();
            if !finite_state(&truth) {
                return Err("serialized model data holds a plant whose state is not finite".into());
            }
            // What the outputs show of the truth without noise must be the truth.
            if saved.outputs.k_true != truth.rotor_effectiveness {
                return Err(format!(
                    "serialized model data holds k_true = {:?}, the plant's rotors have {:?}",
                    saved.outputs.k_true, truth.rotor_effectiveness
                ));
            }
            Self::check_measurement(&saved.outputs.measured, &truth, &config.sensor_noise)?;
            if saved.outputs.crashed != plant.crashed_at().is_some() {
                return Err(format!(
                    "serialized model data holds crashed = {}, the plant's crash time is {:?}",
                    saved.outputs.crashed,
                    plant.crashed_at()
                ));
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
            sim,
            outputs: saved.outputs,
            output_block: [0.0; OUTPUT_BLOCK_LEN],
            outputs_stale: saved.outputs_stale,
        };
        model.set_outputs(saved.outputs);
        Ok(model)
    }

    fn check_clock(&self, start_time: f64, time: f64) -> Result<(), String> {
        let Some(sim) = &self.sim else {
            return Ok(());
        };
        // The plant's clock sums the steps since fmi2ExitInitializationMode; the instance's is
        // the importer's. They differ by rounding only (1e6 steps accumulate ~1e-10 relative).
        let plant = sim.integrator.plant().state().time;
        let elapsed = time - start_time;
        let tolerance = CLOCK_TOLERANCE * elapsed.abs().max(1.0);
        if (plant - elapsed).abs() > tolerance {
            return Err(format!(
                "serialized state holds a plant at t = {plant} s after the start, while the \
                 instance is {elapsed} s after it (time {time} s, start {start_time} s): allowed \
                 within {tolerance:e} s"
            ));
        }
        Ok(())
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
             <code>fmi2ExitInitializationMode</code>). FMU states hold the parameters and the plant's dynamic state \
             (kinematics, rotor speeds, fault progress, crash time, noise stream), so a master can roll it back and \
             step again to the bit; a deserialized state rebuilds the plant from its parameters and admits only a \
             dynamic state within them (finite, unit quaternion, rotor speeds in [0, <code>omega_max</code>], fault \
             progress and crash time consistent with the plant's clock), naming the first field that is not. After \
             every step each output is checked finite: a vehicle driven out of the numeric range ends the step with \
             <code>fmi2Error</code> naming the output.</p>\
             <p>Frames: world frame with z up; body frame x forward, y left, z up; attitude as ZYX Euler angles (roll \
             <code>phi</code>, pitch <code>theta</code>, yaw <code>psi</code>); body rates p, q, r in the body frame. \
             Rotor numbering and spin directions as in eq. (6) of the paper.</p>"
        )
    }
}

mod table;
use table::REAL_BLOCKS;
pub use table::{UNITS, VARIABLES};
