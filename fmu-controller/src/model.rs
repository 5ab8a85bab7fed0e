//! The `FtStaController` FMU model: THE variable table (name, value reference = row index,
//! causality, variability, type, unit, allowed range, description, and the initial
//! dependencies of each output) and the mapping of those variables onto [`FlightController`].
//! Start values are those of the freshly built model: [`ControllerConfig::default`] (Table 1 and
//! the library's gains) and [`ControllerInputs::default`].
//!
//! Sampled-data semantics: `fmi2DoStep(t, h)` takes the inputs set for time `t` and calls
//! [`FlightController::step`]`(inputs, h)`: the estimator folds in the measured rotor speeds
//! (which answer the previous command), the command held over `[t, t + h)` is computed from
//! this sample, and the super-twisting integrals advance to `t + h`. The outputs read after the
//! step are that command and its U, s, k_est and saturation flag. Before the first step
//! (initialization mode and right after it) the outputs are [`FlightController::evaluate`] of
//! the current inputs. A tunable parameter set between steps takes effect at the next step.

use serde::{Deserialize, Serialize};

use crate::codes;
use fmi2_export::{
    Causality, IntRange, Model, RealBlock, RealRange, Unit, Value, Variability, Variable,
};
use ftsta_control::supervisor::SupervisorOutputs;
use ftsta_control::{
    ActuatorConfig, ControllerConfig, ControllerInputs, ControllerOutputs, ControllerState,
    DetectorConfig, EstimatorConfig, FilterConfig, FlightController, Gains, HorizontalReference,
    NoiseFigures, Supervisor, SupervisorConfig, SupervisorState, SwitchingLaw, VehicleParams,
};

/// The configuration as the FMU's parameters hold it (codes rather than enums, so a value can
/// be set before the others it combines with).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FmuConfig {
    /// Vehicle parameters.
    pub params: VehicleParams,
    /// Gains.
    pub gains: Gains,
    /// `switching` code: 0 sign, 1 continuous, 2 super-twisting.
    pub switching: i32,
    /// `continuous_exponent`: even n of eq. (24).
    pub continuous_exponent: i32,
    /// `boundary_layer`: |s| at which the continuous law saturates, m/s or rad/s.
    pub boundary_layer: f64,
    /// `allocation` code: 0 nominal, 1 estimated, 2 external.
    pub allocation: i32,
    /// Estimator settings.
    pub estimator: EstimatorConfig,
    /// Actuator-aware shaping: the real-valued settings (`actuator.*`).
    pub actuator: ActuatorConfig,
    /// `actuator.spin_up_compensation` code: 0 off, 1 on.
    pub spin_up_compensation: i32,
    /// `actuator.delay_steps`: computation delay in communication steps.
    pub delay_steps: i32,
    /// Measurement filters (`filter.*`).
    pub filter: FilterConfig,
    /// `outer_loop` code: 0 attitude references from the inputs, 1 position loop.
    pub outer_loop: i32,
    /// `total_loss.rotor` code: −1 never, 0 automatic, 1..4 forced.
    pub loss_entry: i32,
    /// Position loop and loss modes (its `outer_loop` and `loss_entry` are set from the codes).
    pub supervisor: SupervisorConfig,
    /// Thrust-fault detector: the real-valued settings (`detector.*`).
    pub detector: DetectorConfig,
    /// `detector.enable` code: 0 off, 1 on.
    pub detector_enable: i32,
    /// `attitude_input` code: 0 Euler angles `phi`, `theta`, `psi`; 1 quaternion `q.*`.
    pub attitude_input: i32,
    /// `tuning` code: 0 the actuator and filter settings as set; 1 those left at 0 derived from
    /// the vehicle, motor time constant, step, delay and `noise.*` (`ftsta_control::tuning`).
    pub tuning: i32,
    /// `noise.*`: the measurement noise the derived settings are designed for.
    pub noise: NoiseFigures,
}

/// Step the derived settings are computed for until the first `fmi2DoStep` gives the real one
/// (the default experiment's step), s.
pub const TUNING_DEFAULT_STEP: f64 = 0.001;

/// Boundary layer of the continuous law when the importer sets none (the library has no
/// default): 1 m/s or rad/s, the order of the sliding variables in the paper's manoeuvres.
pub const DEFAULT_BOUNDARY_LAYER: f64 = 1.0;
/// Exponent of eq. (24) when the importer sets none (the conventions' default).
pub const DEFAULT_CONTINUOUS_EXPONENT: i32 = 2;

impl Default for FmuConfig {
    fn default() -> Self {
        let c = ControllerConfig::default();
        let sup = SupervisorConfig::default();
        let (n, width) = match c.switching {
            SwitchingLaw::Continuous { n, width } => (n as i32, width),
            _ => (DEFAULT_CONTINUOUS_EXPONENT, DEFAULT_BOUNDARY_LAYER),
        };
        FmuConfig {
            params: c.params,
            gains: c.gains,
            switching: codes::switching_code(&c.switching),
            continuous_exponent: n,
            boundary_layer: width,
            allocation: codes::allocation_code(c.allocation),
            estimator: c.estimator,
            actuator: c.actuator,
            spin_up_compensation: i32::from(c.actuator.spin_up_compensation),
            delay_steps: c.actuator.delay_steps as i32,
            filter: c.filter,
            outer_loop: codes::outer_loop_code(sup.outer_loop),
            loss_entry: codes::loss_entry_code(sup.loss_entry),
            supervisor: sup,
            detector: c.detector,
            detector_enable: i32::from(c.detector.enabled),
            attitude_input: 0,
            tuning: 0,
            noise: NoiseFigures::default(),
        }
    }
}

impl FmuConfig {
    /// The library's configuration, validated field by field by the library, with the derived
    /// settings (`tuning` = 1) for the default step.
    pub fn controller_config(&self) -> Result<ControllerConfig, String> {
        self.controller_config_for_step(TUNING_DEFAULT_STEP)
    }

    /// [`Self::controller_config`] with the derived settings (`tuning` = 1) for step `h`, s.
    pub fn controller_config_for_step(&self, h: f64) -> Result<ControllerConfig, String> {
        let config = self.explicit_controller_config()?;
        match self.tuning {
            0 => Ok(config),
            1 => {
                self.noise.validate().map_err(|e| e.to_string())?;
                let derived = ftsta_control::tuning::derive(&config, &self.noise, h);
                derived.validate().map_err(|e| e.to_string())?;
                Ok(derived)
            }
            other => Err(format!(
                "parameter `tuning` = {other} is out of range: allowed 0 (explicit settings) or \
                 1 (derived from the vehicle)"
            )),
        }
    }

    /// The library's configuration from the parameters as set (no derived settings).
    fn explicit_controller_config(&self) -> Result<ControllerConfig, String> {
        let n = u32::try_from(self.continuous_exponent).map_err(|_| {
            format!(
                "parameter `continuous_exponent` = {} is out of range: allowed even integers 2..=64",
                self.continuous_exponent
            )
        })?;
        let config = ControllerConfig {
            params: self.params,
            gains: self.gains,
            switching: codes::switching_law(self.switching, n, self.boundary_layer)?,
            allocation: codes::allocation_mode(self.allocation)?,
            estimator: self.estimator,
            actuator: ActuatorConfig {
                spin_up_compensation: match self.spin_up_compensation {
                    0 => false,
                    1 => true,
                    other => {
                        return Err(format!(
                            "parameter `actuator.spin_up_compensation` = {other} is out of \
                             range: allowed 0 (off) or 1 (on)"
                        ))
                    }
                },
                delay_steps: u32::try_from(self.delay_steps).map_err(|_| {
                    format!(
                        "parameter `actuator.delay_steps` = {} is out of range: allowed 0..={}",
                        self.delay_steps,
                        ftsta_control::actuator::MAX_DELAY_STEPS
                    )
                })?,
                ..self.actuator
            },
            filter: self.filter,
            detector: DetectorConfig {
                enabled: match self.detector_enable {
                    0 => false,
                    1 => true,
                    other => {
                        return Err(format!(
                            "parameter `detector.enable` = {other} is out of range: allowed 0 \
                             (off) or 1 (on)"
                        ))
                    }
                },
                ..self.detector
            },
        };
        config.validate().map_err(|e| e.to_string())?;
        Ok(config)
    }

    /// The position loop's and loss modes' configuration, validated by the library.
    pub fn supervisor_config(&self) -> Result<SupervisorConfig, String> {
        let config = SupervisorConfig {
            outer_loop: codes::outer_loop(self.outer_loop)?,
            loss_entry: codes::loss_entry(self.loss_entry)?,
            ..self.supervisor
        };
        config.validate().map_err(|e| format!("parameter {e}"))?;
        Ok(config)
    }
}

/// The FMU model: parameters, inputs, outputs and the controller they drive.
#[derive(Debug, Clone)]
pub struct FtStaController {
    config: FmuConfig,
    inputs: ControllerInputs,
    /// `ref.x`, `ref.y` and their derivatives.
    horizontal: HorizontalReference,
    /// `q.w`, `q.x`, `q.y`, `q.z` as set (used with `attitude_input` = 1).
    quaternion: [f64; 4],
    outputs: ControllerOutputs,
    /// Mode, lost rotor and attitude references of the last step.
    extra: SupervisorOutputs,
    controller: FlightController,
    /// Position loop and loss modes around `controller`.
    supervisor: Supervisor,
    supervisor_state: SupervisorState,
    /// A parameter changed since `controller` was built.
    config_changed: bool,
    /// The first [`INPUT_BLOCK_LEN`] inputs (value references 0..) as one array in table order,
    /// for the FMI layer's bulk path ([`Model::real_blocks`]); always equal to the same values
    /// in `inputs`.
    input_block: [f64; INPUT_BLOCK_LEN],
    /// `ref.x` .. `ref.y_ddot` in table order; always equal to `horizontal`.
    horizontal_block: [f64; 6],
    /// The Real outputs `omega_cmd[1]` .. `k_est[4]` in table order; always equal to `outputs`.
    output_block: [f64; OUTPUT_BLOCK_LEN],
    /// An input or parameter changed since `outputs` were evaluated (before the first step).
    outputs_stale: bool,
    /// `outputs` hold a step's result.
    stepped: bool,
    /// Step the derived settings (`tuning` = 1) were computed for, s.
    tuned_step: f64,
}

/// What an FMU state of this model holds (the controller is rebuilt from `config`).
#[derive(Serialize, Deserialize)]
struct SavedModel {
    config: FmuConfig,
    inputs: ControllerInputs,
    horizontal: HorizontalReference,
    quaternion: [f64; 4],
    outputs: ControllerOutputs,
    extra: SupervisorOutputs,
    state: ControllerState,
    supervisor_state: SupervisorState,
    config_changed: bool,
    outputs_stale: bool,
    stepped: bool,
    /// Step the derived settings (`tuning` = 1) were computed for, s.
    tuned_step: f64,
}

impl FtStaController {
    /// The controller for the current configuration, keeping the internal state.
    fn rebuild(&mut self) -> Result<(), String> {
        let config = self.config.controller_config_for_step(self.tuned_step)?;
        let mut controller = FlightController::new(config).map_err(|e| e.to_string())?;
        controller.set_state(*self.controller.state());
        let supervisor = Supervisor::new(self.config.supervisor_config()?, &self.config.params)
            .map_err(|e| format!("parameter {e}"))?;
        self.controller = controller;
        self.supervisor = supervisor;
        self.config_changed = false;
        Ok(())
    }

    fn input_changed(&mut self) {
        self.outputs_stale = true;
    }

    /// `inputs` from `input_block` (after the FMI layer wrote the block).
    fn inputs_from_block(&mut self) {
        let a = &self.input_block;
        let three = |k: usize| [a[k], a[k + 1], a[k + 2]];
        let four = |k: usize| [a[k], a[k + 1], a[k + 2], a[k + 3]];
        let m = &mut self.inputs.measurements;
        m.position = three(0);
        m.velocity = three(3);
        m.euler = three(6);
        m.body_rates = three(9);
        m.rotor_speeds = four(12);
        let r = &mut self.inputs.reference;
        r.value = four(16);
        r.rate = four(20);
        r.accel = four(24);
        self.inputs.k_ext = four(28);
        self.outputs_stale = true;
    }

    /// `horizontal` from `horizontal_block`.
    fn horizontal_from_block(&mut self) {
        let a = &self.horizontal_block;
        self.horizontal.value = [a[0], a[1]];
        self.horizontal.rate = [a[2], a[3]];
        self.horizontal.accel = [a[4], a[5]];
        self.outputs_stale = true;
    }

    /// `input_block` and `horizontal_block` from `inputs` and `horizontal` (a model built from
    /// saved data).
    fn blocks_from_inputs(&mut self) {
        let i = &self.inputs;
        let m = &i.measurements;
        let r = &i.reference;
        let parts: [&[f64]; 9] = [
            &m.position,
            &m.velocity,
            &m.euler,
            &m.body_rates,
            &m.rotor_speeds,
            &r.value,
            &r.rate,
            &r.accel,
            &i.k_ext,
        ];
        for (dst, &src) in self
            .input_block
            .iter_mut()
            .zip(parts.iter().flat_map(|p| p.iter()))
        {
            *dst = src;
        }
        let h = &self.horizontal;
        self.horizontal_block = [
            h.value[0], h.value[1], h.rate[0], h.rate[1], h.accel[0], h.accel[1],
        ];
    }

    /// Sets `outputs` and its mirror `output_block`.
    fn set_outputs(&mut self, o: ControllerOutputs) {
        self.outputs = o;
        let b = &mut self.output_block;
        b[0..4].copy_from_slice(&o.omega_cmd);
        b[4..8].copy_from_slice(&o.u);
        b[8..12].copy_from_slice(&o.s);
        b[12..16].copy_from_slice(&o.k_est);
    }

    fn parameter_changed(&mut self) {
        self.config_changed = true;
        self.outputs_stale = true;
    }

    /// The inputs the controller steps on: as set, or with `attitude_input` = 1 the attitude
    /// from `q.*` (normalised; the ZYX angles of eq. (1) derived from it for the four-rotor law,
    /// the rotation itself for the loss mode).
    fn controller_inputs(&self) -> Result<ControllerInputs, String> {
        match self.config.attitude_input {
            0 => Ok(self.inputs),
            1 => {
                let q = self.quaternion;
                let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
                if !(n.is_finite() && n > 1e-6) {
                    return Err(format!(
                        "inputs `q.w, q.x, q.y, q.z` = {q:?} are not a rotation: allowed a finite \
                         quaternion of norm > 1e-6 (normalised before use)"
                    ));
                }
                let q = q.map(|v| v / n);
                let mut inputs = self.inputs;
                inputs.measurements.euler = euler_from_quaternion(q);
                inputs.measurements.quaternion = Some(q);
                Ok(inputs)
            }
            other => Err(format!(
                "parameter `attitude_input` = {other} is out of range: allowed 0 (Euler angles) or \
                 1 (quaternion)"
            )),
        }
    }

    /// The parameters as set.
    pub fn config(&self) -> &FmuConfig {
        &self.config
    }

    /// The inputs as set.
    pub fn inputs(&self) -> &ControllerInputs {
        &self.inputs
    }

    /// The controller (built from the configuration at the last step or evaluation).
    pub fn controller(&self) -> &FlightController {
        &self.controller
    }
}

/// ZYX Euler angles of a unit quaternion: the one conversion the plant uses too.
pub use ftsta_control::euler_from_quaternion;

/// Whether every value is finite, without a branch per value (this runs on every step): `v·0`
/// is ±0 for a finite `v` and NaN for ±inf or NaN, so the sum is zero exactly when all are.
fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(0.0, |acc, v| acc + v * 0.0) == 0.0
}

/// ±0 when every value is finite, NaN otherwise (fixed size, so the loop unrolls).
fn zero_if_finite<const N: usize>(values: &[f64; N]) -> f64 {
    values.iter().fold(0.0, |acc, v| acc + v * 0.0)
}

/// Err naming the first output group (or the state) that is not finite.
fn non_finite_refusal(o: &ControllerOutputs, s: &ControllerState) -> Result<(), String> {
    // Every step passes here: one unrolled pass, the search by group only to name one.
    let zero = zero_if_finite(&o.omega_cmd)
        + zero_if_finite(&o.u)
        + zero_if_finite(&o.s)
        + zero_if_finite(&o.k_est)
        + zero_if_finite(&s.sta_integral)
        + zero_if_finite(&s.estimator.k_hat)
        + zero_if_finite(&s.last_omega_cmd);
    if zero == 0.0 {
        return Ok(());
    }
    let groups: [(&str, &[f64]); 7] = [
        ("omega_cmd", &o.omega_cmd),
        ("u", &o.u),
        ("s", &o.s),
        ("k_est", &o.k_est),
        ("super-twisting integrals", &s.sta_integral),
        ("effectiveness estimate", &s.estimator.k_hat),
        ("last rotor command", &s.last_omega_cmd),
    ];
    match groups.iter().find(|(_, v)| !all_finite(v)) {
        None => Ok(()),
        Some((name, v)) => Err(format!(
            "these inputs give a non-finite {name} ({v:?}): they are outside the controller's \
             numeric range; outputs and internal state are left as they were"
        )),
    }
}

impl Model for FtStaController {
    const MODEL_IDENTIFIER: &'static str = "FtStaController";
    const MODEL_NAME: &'static str = "FtStaController";
    const GUID: &'static str = "{befdcc47-cbae-4974-8bae-e17875dc71e4}";
    const DESCRIPTION: &'static str = "Fault-tolerant super-twisting sliding-mode flight controller with control allocation for a quadrotor (altitude and attitude channels, rotor speed commands)";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const AUTHOR: &'static str = "FtSta project";
    const LICENSE: &'static str = "MIT OR Apache-2.0";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 10.0, 0.001);

    fn variables() -> &'static [Variable<Self>] {
        VARIABLES
    }

    fn units() -> &'static [Unit] {
        UNITS
    }

    fn new() -> Self {
        let config = FmuConfig::default();
        let controller = FlightController::new(
            config
                .controller_config()
                .expect("the library's default configuration is valid"),
        )
        .expect("the library's default configuration is valid");
        let supervisor = Supervisor::new(
            config
                .supervisor_config()
                .expect("the library's default configuration is valid"),
            &config.params,
        )
        .expect("the library's default configuration is valid");
        let mut model = FtStaController {
            config,
            inputs: ControllerInputs::default(),
            horizontal: HorizontalReference::default(),
            quaternion: [1.0, 0.0, 0.0, 0.0],
            outputs: ControllerOutputs::default(),
            extra: SupervisorOutputs::default(),
            controller,
            supervisor,
            supervisor_state: SupervisorState::default(),
            config_changed: false,
            input_block: [0.0; INPUT_BLOCK_LEN],
            horizontal_block: [0.0; 6],
            output_block: [0.0; OUTPUT_BLOCK_LEN],
            outputs_stale: true,
            stepped: false,
            tuned_step: TUNING_DEFAULT_STEP,
        };
        model.blocks_from_inputs();
        let outputs = model.outputs;
        model.set_outputs(outputs);
        model
    }

    fn update_outputs(&mut self) -> Result<(), String> {
        if self.stepped || !self.outputs_stale {
            return Ok(());
        }
        if self.config_changed {
            self.rebuild()?;
        }
        let (outputs, extra) = self
            .supervisor
            .evaluate(
                &self.controller,
                &self.controller_inputs()?,
                &self.horizontal,
                &self.supervisor_state,
            )
            .map_err(|e| e.to_string())?;
        non_finite_refusal(&outputs, self.controller.state())?;
        self.set_outputs(outputs);
        self.extra = extra;
        self.outputs_stale = false;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        // The whole configuration, checked by the library as one.
        self.rebuild()?;
        self.update_outputs()
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        // Derived settings depend on the step: computed again when it changes.
        if self.config.tuning == 1 && h != self.tuned_step {
            self.tuned_step = h;
            self.config_changed = true;
        }
        if self.config_changed {
            self.rebuild()?;
        }
        // With Euler angles (the default) the inputs as set are the controller's: no copy.
        let derived;
        let inputs = if self.config.attitude_input == 0 {
            &self.inputs
        } else {
            derived = self.controller_inputs()?;
            &derived
        };
        let before = *self.controller.state();
        let mut supervisor_state = self.supervisor_state;
        // Every input value the model holds was checked finite before it was stored: the FMI
        // layer refuses a value outside its row's range (`RealRange::FINITE` for every input)
        // before a setter or block write runs, `load` validates saved inputs, and the
        // quaternion path derives finite angles from a finite, normalised quaternion. So the
        // supervisor does not validate them again (debug builds assert it); a non-finite
        // result would still be refused below.
        let stepped = self.supervisor.step_prevalidated(
            &mut self.controller,
            inputs,
            &self.horizontal,
            &mut supervisor_state,
            h,
        );
        let (outputs, extra) = match stepped {
            Ok(o) => o,
            Err(e) => {
                self.controller.set_state(before);
                return Err(e.to_string());
            }
        };
        // Finite inputs far outside any flight (e.g. an angle of -1.8e308 rad) can overflow to
        // ±inf inside the laws: refuse the step rather than hand out a non-finite command.
        if let Err(e) = non_finite_refusal(&outputs, self.controller.state()) {
            self.controller.set_state(before);
            return Err(e);
        }
        if !all_finite(&extra.attitude_reference) {
            self.controller.set_state(before);
            return Err(format!(
                "these inputs give a non-finite attitude reference ({:?}): they are outside the \
                 controller's numeric range; outputs and internal state are left as they were",
                extra.attitude_reference
            ));
        }
        self.supervisor_state = supervisor_state;
        self.extra = extra;
        self.set_outputs(outputs);
        self.stepped = true;
        self.outputs_stale = false;
        Ok(())
    }

    fn save(&self, out: &mut Vec<u8>) {
        let saved = SavedModel {
            config: self.config,
            inputs: self.inputs,
            horizontal: self.horizontal,
            quaternion: self.quaternion,
            outputs: self.outputs,
            extra: self.extra,
            state: *self.controller.state(),
            supervisor_state: self.supervisor_state,
            config_changed: self.config_changed,
            outputs_stale: self.outputs_stale,
            stepped: self.stepped,
            tuned_step: self.tuned_step,
        };
        let bytes = postcard::to_allocvec(&saved).expect("plain data always serializes");
        out.extend_from_slice(&bytes);
    }

    fn load(bytes: &[u8]) -> Result<Self, String> {
        let (saved, rest): (SavedModel, _) = postcard::take_from_bytes(bytes)
            .map_err(|e| format!("serialized model data cannot be read: {e}"))?;
        if !rest.is_empty() {
            return Err(format!(
                "serialized model data has {} unexpected trailing bytes",
                rest.len()
            ));
        }
        if !(saved.tuned_step.is_finite() && saved.tuned_step > 0.0) {
            return Err(
                "serialized model data holds a step that is not finite and positive".into(),
            );
        }
        let config = saved.config.controller_config_for_step(saved.tuned_step)?;
        let supervisor = Supervisor::new(saved.config.supervisor_config()?, &saved.config.params)
            .map_err(|e| format!("parameter {e}"))?;
        saved.inputs.validate().map_err(|e| e.to_string())?;
        saved.horizontal.validate().map_err(|e| e.to_string())?;
        let o = &saved.outputs;
        let s = &saved.state;
        let finite = [&o.omega_cmd, &o.u, &o.s, &o.k_est]
            .iter()
            .all(|a| all_finite(&a[..]))
            && s.is_finite()
            && all_finite(&saved.extra.attitude_reference)
            && all_finite(&saved.quaternion)
            && all_finite(&saved.supervisor_state.hold)
            && all_finite(&saved.supervisor_state.position.integral)
            && all_finite(&[
                saved.supervisor_state.relaxed.altitude_integral,
                saved.supervisor_state.relaxed.last_thrust,
            ])
            && saved.supervisor_state.lost_rotor.is_none_or(|j| j < 4);
        if !finite {
            return Err("serialized model data holds a non-finite output or state".into());
        }
        let mut controller = FlightController::new(config).map_err(|e| e.to_string())?;
        controller.set_state(saved.state);
        let mut model = FtStaController {
            config: saved.config,
            inputs: saved.inputs,
            horizontal: saved.horizontal,
            quaternion: saved.quaternion,
            outputs: saved.outputs,
            extra: saved.extra,
            controller,
            supervisor,
            supervisor_state: saved.supervisor_state,
            config_changed: saved.config_changed,
            input_block: [0.0; INPUT_BLOCK_LEN],
            horizontal_block: [0.0; 6],
            output_block: [0.0; OUTPUT_BLOCK_LEN],
            outputs_stale: saved.outputs_stale,
            stepped: saved.stepped,
            tuned_step: saved.tuned_step,
        };
        model.blocks_from_inputs();
        let outputs = model.outputs;
        model.set_outputs(outputs);
        Ok(model)
    }

    fn real_blocks() -> &'static [RealBlock<Self>] {
        REAL_BLOCKS
    }

    fn documentation_html() -> String {
        "<p>The controller is a sampled-data system. <code>fmi2DoStep(t, h)</code> takes the inputs set \
         for time <i>t</i> and performs one controller step of length <i>h</i>: the loss-of-effectiveness \
         estimator folds in the measured rotor speeds <code>omega_meas</code> (which answer the command of \
         the previous step), the rotor speed command held over [<i>t</i>, <i>t</i>+<i>h</i>) is computed from \
         this sample, and the super-twisting integrals advance to <i>t</i>+<i>h</i> (explicit Euler over the \
         step, held while the allocator cannot deliver the axis). The outputs read after the step are that \
         command and its <code>u.*</code>, <code>s.*</code>, <code>k_est[*]</code> and <code>saturated</code>; \
         inputs set afterwards reach the outputs only through the next step (hence the empty output \
         dependencies in <code>&lt;Outputs&gt;</code>). Before the first step (initialization mode and right \
         after it) the outputs are the evaluation of the current inputs with the state at rest. A host \
         therefore does, per step: set the inputs from the plant state at <i>t</i>, call \
         <code>fmi2DoStep(t, h)</code>, read <code>omega_cmd[*]</code>, apply it to the plant over \
         [<i>t</i>, <i>t</i>+<i>h</i>). Variable step sizes are fine: the estimator's filter is discretised \
         exactly for each <i>h</i>.</p>\
         <p>Tunable parameters (gains, <code>allocation</code>, <code>estimator.*</code>) set between steps take \
         effect at the next step; the internal state is kept. Fixed parameters (vehicle parameters, \
         <code>switching</code>, <code>continuous_exponent</code>, <code>boundary_layer</code>) may be set \
         only before <code>fmi2ExitInitializationMode</code>, which checks the whole configuration.</p>\
         <p>Frames: world frame with z up; body frame x forward, y left, z up along the rotor axes; attitude as \
         ZYX Euler angles (roll <code>phi</code>, pitch <code>theta</code>, yaw <code>psi</code>). Rotor numbering \
         and spin directions as in eq. (6) of the paper.</p>"
            .to_string()
    }
}

/// Units with their SI base-unit exponents.
pub static UNITS: &[Unit] = &[
    Unit::new("m", 0, 1, 0, 0),
    Unit::new("m/s", 0, 1, -1, 0),
    Unit::new("m/s2", 0, 1, -2, 0),
    Unit::new("m/s3", 0, 1, -3, 0),
    Unit::new("rad", 0, 0, 0, 1),
    Unit::new("rad/s", 0, 0, -1, 1),
    Unit::new("rad/s2", 0, 0, -2, 1),
    Unit::new("rad/s3", 0, 0, -3, 1),
    Unit::new("1", 0, 0, 0, 0),
    Unit::new("1/s", 0, 0, -1, 0),
    Unit::new("1/s2", 0, 0, -2, 0),
    Unit::new("1/s3", 0, 0, -3, 0),
    // Yaw damping: torque per body rate, N·m/(rad/s).
    Unit::new("N.m.s", 1, 2, -1, 0),
    Unit::new("s", 0, 0, 1, 0),
    Unit::new("kg", 1, 0, 0, 0),
    Unit::new("kg.m2", 1, 2, 0, 0),
    Unit::new("N", 1, 1, -2, 0),
    Unit::new("N.m", 1, 2, -2, 0),
    // N/(rad/s)² = kg·m·s⁻²·s²·rad⁻².
    Unit::new("N.s2/rad2", 1, 1, 0, -2),
    // N·m/(rad/s)².
    Unit::new("N.m.s2/rad2", 1, 2, 0, -2),
];

type M = FtStaController;

macro_rules! input {
    // A row of the input block: stored in `input_block[$index]` too (see `REAL_BLOCKS`).
    ($name:literal, $unit:literal, $desc:literal, $index:literal => $($path:tt)+) => {
        Variable::<M> {
            name: $name,
            description: $desc,
            causality: Causality::Input,
            variability: Variability::Continuous,
            value: Value::Real {
                unit: $unit,
                range: RealRange::FINITE,
                get: |m| m.inputs.$($path)+,
                set: Some(|m, v| {
                    m.inputs.$($path)+ = v;
                    m.input_block[$index] = v;
                    m.input_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
    ($name:literal, $unit:literal, $desc:literal, $($path:tt)+) => {
        Variable::<M> {
            name: $name,
            description: $desc,
            causality: Causality::Input,
            variability: Variability::Continuous,
            value: Value::Real {
                unit: $unit,
                range: RealRange::FINITE,
                get: |m| m.inputs.$($path)+,
                set: Some(|m, v| {
                    m.inputs.$($path)+ = v;
                    m.input_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
}

macro_rules! real_parameter {
    ($name:literal, $unit:literal, $var:ident, $range:expr, $desc:literal, $($path:tt)+) => {
        Variable::<M> {
            name: $name,
            description: $desc,
            causality: Causality::Parameter,
            variability: Variability::$var,
            value: Value::Real {
                unit: $unit,
                range: $range,
                get: |m| m.config.$($path)+,
                set: Some(|m, v| {
                    m.config.$($path)+ = v;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
}

macro_rules! int_parameter {
    ($name:literal, $var:ident, $min:expr, $max:expr, $even:expr, $desc:literal, $field:ident) => {
        Variable::<M> {
            name: $name,
            description: $desc,
            causality: Causality::Parameter,
            variability: Variability::$var,
            value: Value::Integer {
                range: IntRange {
                    min: $min,
                    max: $max,
                    even: $even,
                },
                get: |m| m.config.$field,
                set: Some(|m, v| {
                    m.config.$field = v;
                    m.parameter_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
}

macro_rules! output {
    ($name:literal, $unit:literal, $desc:literal, $deps:expr, $($path:tt)+) => {
        Variable::<M> {
            name: $name,
            description: $desc,
            causality: Causality::Output,
            variability: Variability::Discrete,
            value: Value::Real {
                unit: $unit,
                range: RealRange::FINITE,
                get: |m| m.outputs.$($path)+,
                set: None,
            },
            initial_dependencies: $deps,
        }
    };
}

macro_rules! horizontal_input {
    ($name:literal, $unit:literal, $desc:literal, $index:literal => $($path:tt)+) => {
        Variable::<M> {
            name: $name,
            description: $desc,
            causality: Causality::Input,
            variability: Variability::Continuous,
            value: Value::Real {
                unit: $unit,
                range: RealRange::FINITE,
                get: |m| m.horizontal.$($path)+,
                set: Some(|m, v| {
                    m.horizontal.$($path)+ = v;
                    m.horizontal_block[$index] = v;
                    m.input_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
}

macro_rules! quaternion_input {
    ($name:literal, $desc:literal, $index:literal) => {
        Variable::<M> {
            name: $name,
            description: $desc,
            causality: Causality::Input,
            variability: Variability::Continuous,
            value: Value::Real {
                unit: "1",
                range: RealRange::FINITE,
                get: |m| m.quaternion[$index],
                set: Some(|m, v| {
                    m.quaternion[$index] = v;
                    m.input_changed();
                }),
            },
            initial_dependencies: &[],
        }
    };
}

macro_rules! int_output {
    ($name:literal, $min:expr, $max:expr, $desc:literal, $get:expr) => {
        Variable::<M> {
            name: $name,
            description: $desc,
            causality: Causality::Output,
            variability: Variability::Discrete,
            value: Value::Integer {
                range: IntRange {
                    min: $min,
                    max: $max,
                    even: false,
                },
                get: $get,
                set: None,
            },
            initial_dependencies: COMMAND_DEPENDENCIES,
        }
    };
}

/// Knowns that the rotor command (and U, saturation) depends on before the first step: the
/// altitude and attitude measurements (Euler angles or, with `attitude_input` = 1, the
/// quaternion), rotor speeds (gyroscopic term), all references, the
/// external effectiveness (allocation 2), and every parameter but the estimator's (whose state
/// is at rest: k = 1 whatever its settings).
const COMMAND_DEPENDENCIES: &[&str] = &[
    "z",
    "vz",
    "phi",
    "theta",
    "psi",
    "p",
    "q",
    "r",
    "omega_meas[1]",
    "omega_meas[2]",
    "omega_meas[3]",
    "omega_meas[4]",
    "ref.z",
    "ref.phi",
    "ref.theta",
    "ref.psi",
    "ref.z_dot",
    "ref.phi_dot",
    "ref.theta_dot",
    "ref.psi_dot",
    "ref.z_ddot",
    "ref.phi_ddot",
    "ref.theta_ddot",
    "ref.psi_ddot",
    "k_ext[1]",
    "k_ext[2]",
    "k_ext[3]",
    "k_ext[4]",
    "mass",
    "arm_length",
    "rotor_inertia",
    "inertia_x",
    "inertia_y",
    "inertia_z",
    "thrust_coefficient",
    "drag_coefficient",
    "omega_max",
    "gravity",
    "switching",
    "allocation",
    "continuous_exponent",
    "boundary_layer",
    "gains.z.lambda",
    "gains.z.k",
    "gains.phi.lambda",
    "gains.phi.k",
    "gains.theta.lambda",
    "gains.theta.k",
    "gains.psi.lambda",
    "gains.psi.k",
    "x",
    "y",
    "vx",
    "vy",
    "ref.x",
    "ref.y",
    "ref.x_dot",
    "ref.y_dot",
    "ref.x_ddot",
    "ref.y_ddot",
    "outer_loop",
    "position.kp",
    "position.kd",
    "position.ki",
    "position.max_tilt",
    "total_loss.rotor",
    "total_loss.threshold",
    "total_loss.tilt",
    "total_loss.yaw_damping",
    "total_loss.spin_fraction",
    "total_loss.max_tilt_factor",
    "total_loss.axis_gain",
    "total_loss.rate_gain",
    "total_loss.kp_xy",
    "total_loss.kd_xy",
    "total_loss.kp_z",
    "total_loss.kd_z",
    "total_loss.max_horizontal_accel",
    "attitude_input",
    "q.w",
    "q.x",
    "q.y",
    "q.z",
];

/// Number of inputs in the input block (value references 0 ..).
const INPUT_BLOCK_LEN: usize = 32;
/// Number of Real outputs in the output block.
const OUTPUT_BLOCK_LEN: usize = 16;
/// Value reference of `omega_cmd[1]`, the first output.
const OUTPUT_BLOCK_FIRST: u32 = 32;
/// Value reference of `ref.x`, the first position reference.
const HORIZONTAL_BLOCK_FIRST: u32 = 83;

/// The rows stored as plain arrays too, for the FMI layer's bulk path: the 32 inputs a host sets
/// every step, the 16 Real outputs it reads, and the 6 position references. (The layer checks
/// each block against the table and ignores one that does not fit; the model's tests check
/// that none is ignored and that each reads and writes the rows' storage.)
static REAL_BLOCKS: &[RealBlock<M>] = &[
    RealBlock {
        first: 0,
        len: INPUT_BLOCK_LEN as u32,
        values: |m| &m.input_block,
        values_mut: Some(|m| &mut m.input_block),
        changed: M::inputs_from_block,
    },
    RealBlock::outputs(OUTPUT_BLOCK_FIRST, OUTPUT_BLOCK_LEN as u32, |m| {
        &m.output_block
    }),
    RealBlock {
        first: HORIZONTAL_BLOCK_FIRST,
        len: 6,
        values: |m| &m.horizontal_block,
        values_mut: Some(|m| &mut m.horizontal_block),
        changed: M::horizontal_from_block,
    },
];

/// The variable table. Value reference = index.
pub static VARIABLES: &[Variable<M>] = &[
    input!("x", "m", "Position x, world frame (z up); used by the position loop (outer_loop = 1) and the loss modes", 0 => measurements.position[0]),
    input!("y", "m", "Position y, world frame (z up); used by the position loop (outer_loop = 1) and the loss modes", 1 => measurements.position[1]),
    input!("z", "m", "Position z (altitude), world frame (z up)", 2 => measurements.position[2]),
    input!("vx", "m/s", "Velocity x, world frame; used by the position loop (outer_loop = 1) and the loss modes", 3 => measurements.velocity[0]),
    input!("vy", "m/s", "Velocity y, world frame; used by the position loop (outer_loop = 1) and the loss modes", 4 => measurements.velocity[1]),
    input!("vz", "m/s", "Velocity z, world frame (z up)", 5 => measurements.velocity[2]),
    input!("phi", "rad", "Roll angle, ZYX Euler angles of eq. (1)", 6 => measurements.euler[0]),
    input!("theta", "rad", "Pitch angle, ZYX Euler angles of eq. (1)", 7 => measurements.euler[1]),
    input!("psi", "rad", "Yaw angle, ZYX Euler angles of eq. (1)", 8 => measurements.euler[2]),
    input!("p", "rad/s", "Angular velocity about body x (forward), body frame, as a gyro measures it", 9 => measurements.body_rates[0]),
    input!("q", "rad/s", "Angular velocity about body y (left), body frame, as a gyro measures it", 10 => measurements.body_rates[1]),
    input!("r", "rad/s", "Angular velocity about body z (up), body frame, as a gyro measures it", 11 => measurements.body_rates[2]),
    input!("omega_meas[1]", "rad/s", "Measured speed of rotor 1 (numbering of eq. (6))", 12 => measurements.rotor_speeds[0]),
    input!("omega_meas[2]", "rad/s", "Measured speed of rotor 2 (numbering of eq. (6))", 13 => measurements.rotor_speeds[1]),
    input!("omega_meas[3]", "rad/s", "Measured speed of rotor 3 (numbering of eq. (6))", 14 => measurements.rotor_speeds[2]),
    input!("omega_meas[4]", "rad/s", "Measured speed of rotor 4 (numbering of eq. (6))", 15 => measurements.rotor_speeds[3]),
    input!("ref.z", "m", "Altitude reference z_d, world frame (z up)", 16 => reference.value[0]),
    input!("ref.phi", "rad", "Roll reference phi_d", 17 => reference.value[1]),
    input!("ref.theta", "rad", "Pitch reference theta_d", 18 => reference.value[2]),
    input!("ref.psi", "rad", "Yaw reference psi_d", 19 => reference.value[3]),
    input!("ref.z_dot", "m/s", "First time derivative of ref.z", 20 => reference.rate[0]),
    input!("ref.phi_dot", "rad/s", "First time derivative of ref.phi", 21 => reference.rate[1]),
    input!("ref.theta_dot", "rad/s", "First time derivative of ref.theta", 22 => reference.rate[2]),
    input!("ref.psi_dot", "rad/s", "First time derivative of ref.psi", 23 => reference.rate[3]),
    input!("ref.z_ddot", "m/s2", "Second time derivative of ref.z", 24 => reference.accel[0]),
    input!("ref.phi_ddot", "rad/s2", "Second time derivative of ref.phi", 25 => reference.accel[1]),
    input!("ref.theta_ddot", "rad/s2", "Second time derivative of ref.theta", 26 => reference.accel[2]),
    input!("ref.psi_ddot", "rad/s2", "Second time derivative of ref.psi", 27 => reference.accel[3]),
    input!("k_ext[1]", "1", "Thrust effectiveness of rotor 1 supplied from outside, used when allocation = 2 (clamped to [0, 1])", 28 => k_ext[0]),
    input!("k_ext[2]", "1", "Thrust effectiveness of rotor 2 supplied from outside, used when allocation = 2 (clamped to [0, 1])", 29 => k_ext[1]),
    input!("k_ext[3]", "1", "Thrust effectiveness of rotor 3 supplied from outside, used when allocation = 2 (clamped to [0, 1])", 30 => k_ext[2]),
    input!("k_ext[4]", "1", "Thrust effectiveness of rotor 4 supplied from outside, used when allocation = 2 (clamped to [0, 1])", 31 => k_ext[3]),
    output!("omega_cmd[1]", "rad/s", "Speed command of rotor 1, within [0, omega_max], held over the step", COMMAND_DEPENDENCIES, omega_cmd[0]),
    output!("omega_cmd[2]", "rad/s", "Speed command of rotor 2, within [0, omega_max], held over the step", COMMAND_DEPENDENCIES, omega_cmd[1]),
    output!("omega_cmd[3]", "rad/s", "Speed command of rotor 3, within [0, omega_max], held over the step", COMMAND_DEPENDENCIES, omega_cmd[2]),
    output!("omega_cmd[4]", "rad/s", "Speed command of rotor 4, within [0, omega_max], held over the step", COMMAND_DEPENDENCIES, omega_cmd[3]),
    output!("u.thrust", "N", "Total thrust U1 (along body z) that the commanded rotor speeds produce with the effectiveness in use", COMMAND_DEPENDENCIES, u[0]),
    output!("u.tau_phi", "N.m", "Roll torque U2 (about body x) that the commanded rotor speeds produce with the effectiveness in use", COMMAND_DEPENDENCIES, u[1]),
    output!("u.tau_theta", "N.m", "Pitch torque U3 (about body y) that the commanded rotor speeds produce with the effectiveness in use", COMMAND_DEPENDENCIES, u[2]),
    output!("u.tau_psi", "N.m", "Yaw torque U4 (about body z) that the commanded rotor speeds produce with the effectiveness in use", COMMAND_DEPENDENCIES, u[3]),
    output!("s.z", "m/s", "Sliding variable of the altitude channel, eq. (13): s = de/dt + lambda e, e = z - z_d", &["z", "vz", "ref.z", "ref.z_dot", "gains.z.lambda", "total_loss.rotor", "total_loss.yaw_damping"], s[0]),
    output!("s.phi", "rad/s", "Sliding variable of the roll channel, eq. (13), with Euler rates from p, q, r", &["attitude_input", "q.w", "q.x", "q.y", "q.z", "phi", "theta", "p", "q", "r", "ref.phi", "ref.phi_dot", "gains.phi.lambda", "gravity", "outer_loop", "position.kd", "position.kp", "psi", "ref.psi_dot", "ref.x", "ref.x_ddot", "ref.x_dot", "ref.y", "ref.y_ddot", "ref.y_dot", "ref.z_ddot", "total_loss.rotor", "total_loss.yaw_damping", "vx", "vy", "x", "y", "position.ki", "position.max_tilt"], s[1]),
    output!("s.theta", "rad/s", "Sliding variable of the pitch channel, eq. (13), with Euler rates from p, q, r", &["attitude_input", "q.w", "q.x", "q.y", "q.z", "phi", "theta", "q", "r", "ref.theta", "ref.theta_dot", "gains.theta.lambda", "gravity", "outer_loop", "position.kd", "position.kp", "psi", "ref.psi_dot", "ref.x", "ref.x_ddot", "ref.x_dot", "ref.z_ddot", "total_loss.rotor", "total_loss.yaw_damping", "vx", "x", "position.ki", "position.max_tilt", "ref.y", "ref.y_ddot", "ref.y_dot", "vy", "y"], s[2]),
    output!("s.psi", "rad/s", "Sliding variable of the yaw channel, eq. (13), with Euler rates from p, q, r", &["attitude_input", "q.w", "q.x", "q.y", "q.z", "phi", "theta", "psi", "q", "r", "ref.psi", "ref.psi_dot", "gains.psi.lambda", "total_loss.rotor", "total_loss.yaw_damping"], s[3]),
    output!("k_est[1]", "1", "Thrust effectiveness of rotor 1 the allocator is using", &["allocation", "k_ext[1]", "total_loss.rotor", "total_loss.yaw_damping"], k_est[0]),
    output!("k_est[2]", "1", "Thrust effectiveness of rotor 2 the allocator is using", &["allocation", "k_ext[2]", "total_loss.rotor"], k_est[1]),
    output!("k_est[3]", "1", "Thrust effectiveness of rotor 3 the allocator is using", &["allocation", "k_ext[3]", "total_loss.rotor"], k_est[2]),
    output!("k_est[4]", "1", "Thrust effectiveness of rotor 4 the allocator is using", &["allocation", "k_ext[4]", "total_loss.rotor", "total_loss.threshold", "total_loss.yaw_damping"], k_est[3]),
    Variable::<M> {
        name: "saturated",
        description: "A rotor speed limit was hit, or an axis was given up, in the last step",
        causality: Causality::Output,
        variability: Variability::Discrete,
        value: Value::Boolean {
            get: |m| m.outputs.saturated,
            set: None,
        },
        initial_dependencies: COMMAND_DEPENDENCIES,
    },
    real_parameter!("mass", "kg", Fixed, RealRange::POSITIVE, "Total mass m (Table 1)", params.mass),
    real_parameter!("arm_length", "m", Fixed, RealRange::POSITIVE, "Distance l from the centre of mass to each rotor axis (Table 1)", params.arm_length),
    real_parameter!("rotor_inertia", "kg.m2", Fixed, RealRange::NON_NEGATIVE, "Moment of inertia J_R of one rotor about its spin axis (Table 1)", params.rotor_inertia),
    real_parameter!("inertia_x", "kg.m2", Fixed, RealRange::POSITIVE, "Principal moment of inertia I_x about body x (Table 1)", params.inertia_x),
    real_parameter!("inertia_y", "kg.m2", Fixed, RealRange::POSITIVE, "Principal moment of inertia I_y about body y (Table 1)", params.inertia_y),
    real_parameter!("inertia_z", "kg.m2", Fixed, RealRange::POSITIVE, "Principal moment of inertia I_z about body z (Table 1)", params.inertia_z),
    real_parameter!("thrust_coefficient", "N.s2/rad2", Fixed, RealRange::POSITIVE, "Thrust coefficient K_f: rotor thrust = K_f omega^2 (Table 1)", params.thrust_coefficient),
    real_parameter!("drag_coefficient", "N.m.s2/rad2", Fixed, RealRange::POSITIVE, "Drag-torque coefficient K_m: reaction torque = K_m omega^2 (Table 1)", params.drag_coefficient),
    real_parameter!("omega_max", "rad/s", Fixed, RealRange::POSITIVE, "Maximum rotor speed Omega_max (Table 1)", params.omega_max),
    real_parameter!("gravity", "m/s2", Fixed, RealRange::POSITIVE, "Gravitational acceleration g, along -z of the world frame", params.gravity),
    int_parameter!("switching", Fixed, 0, 2, false, "Switching law: 0 = sign, eqs. (20)-(23); 1 = continuous function, eq. (24); 2 = super-twisting, eqs. (26)-(29)", switching),
    int_parameter!("allocation", Tunable, 0, 2, false, "Rotor effectiveness used by the allocator: 0 = nominal (k = 1); 1 = estimated from commanded vs measured rotor speed, eqs. (30)-(33); 2 = k_ext", allocation),
    int_parameter!("continuous_exponent", Fixed, 2, 64, true, "Even exponent n of the continuous function of eq. (24) (switching = 1)", continuous_exponent),
    real_parameter!("boundary_layer", "", Fixed, RealRange::open(0.0, 1e6), "Width w of the continuous law (switching = 1): |s| at which fun(s/w) reaches +-1, in the channel's units of s (m/s or rad/s)", boundary_layer),
    real_parameter!("gains.z.lambda", "1/s", Tunable, RealRange::open(0.0, 1e6), "Sliding-surface slope lambda of the altitude channel", gains.z.lambda),
    real_parameter!("gains.z.k", "m/s3", Tunable, RealRange::closed(0.0, 1e9), "Switching gain k of the altitude channel: bound on the disturbance rate for super-twisting (m/s3; alpha = 1.5 sqrt(k), beta = 1.1 k), on the disturbance for sign/continuous (m/s2)", gains.z.k),
    real_parameter!("gains.phi.lambda", "1/s", Tunable, RealRange::open(0.0, 1e6), "Sliding-surface slope lambda of the roll channel", gains.phi.lambda),
    real_parameter!("gains.phi.k", "rad/s3", Tunable, RealRange::closed(0.0, 1e9), "Switching gain k of the roll channel (rad/s3 for super-twisting, rad/s2 for sign/continuous)", gains.phi.k),
    real_parameter!("gains.theta.lambda", "1/s", Tunable, RealRange::open(0.0, 1e6), "Sliding-surface slope lambda of the pitch channel", gains.theta.lambda),
    real_parameter!("gains.theta.k", "rad/s3", Tunable, RealRange::closed(0.0, 1e9), "Switching gain k of the pitch channel (rad/s3 for super-twisting, rad/s2 for sign/continuous)", gains.theta.k),
    real_parameter!("gains.psi.lambda", "1/s", Tunable, RealRange::open(0.0, 1e6), "Sliding-surface slope lambda of the yaw channel", gains.psi.lambda),
    real_parameter!("gains.psi.k", "rad/s3", Tunable, RealRange::closed(0.0, 1e9), "Switching gain k of the yaw channel (rad/s3 for super-twisting, rad/s2 for sign/continuous)", gains.psi.k),
    real_parameter!("estimator.time_constant", "s", Tunable, RealRange::open(0.0, 1e6), "Time constant of the first-order low-pass on (omega_meas/omega_cmd)^2 of the effectiveness estimator", estimator.time_constant),
    real_parameter!("estimator.min_command_speed", "rad/s", Tunable, RealRange::closed(0.0, 1e6), "Commanded rotor speed below which the estimate of that rotor is held", estimator.min_command_speed),
    real_parameter!("estimator.activation_threshold", "1", Tunable, RealRange::closed(0.0, 1.0), "Estimated loss 1 - k below which a rotor is taken as healthy (k = 1)", estimator.activation_threshold),
    real_parameter!("estimator.motor_time_constant", "s", Tunable, RealRange::closed(0.0, 1e3), "Time constant of the motors' first-order response assumed by the estimator (0 = ideal motors, the paper): the measured speed is compared with the speed a healthy motor would have reached, so motor lag is not read as a loss; also the motor model of the lag compensation (actuator.*)", estimator.motor_time_constant),
    // Realistic vehicle: actuator-aware shaping, noise-aware filters, estimator hysteresis (all
    // off by default; derivation in the crate docs of ftsta_control, "Realistic actuators and
    // measurements").
    real_parameter!("actuator.response_time", "s", Tunable, RealRange::closed(0.0, 1e3), "Lag compensation: response time T_c asked of the rotor speeds (thrust, roll, pitch modes); the command gain is estimator.motor_time_constant / T_c. 0 = off (the paper)", actuator.response_time),
    int_parameter!("actuator.spin_up_compensation", Tunable, 0, 1, false, "Lag compensation of the yaw mode: 1 = drive it with T_z = J_R/(2 K_m omega) so that spin-up torque plus drag torque is the requested yaw torque; 0 = the same gain as the other modes", spin_up_compensation),
    int_parameter!("actuator.delay_steps", Tunable, 0, 1, false, "Communication steps between the sample and the command taking effect, assumed by the lag compensation and the estimator (0 = none, the paper)", delay_steps),
    real_parameter!("actuator.speed_observer_time_constant", "s", Tunable, RealRange::closed(0.0, 1e3), "Time constant with which the lag compensation's motor model is pulled toward omega_meas (0 = use omega_meas directly)", actuator.speed_observer_time_constant),
    real_parameter!("filter.attitude_time_constant", "s", Tunable, RealRange::closed(0.0, 1e3), "Crossover time constant of the attitude complementary filter (body rates integrated, corrected toward the measured angles); 0 = measured angles used directly (the paper)", filter.attitude_time_constant),
    real_parameter!("filter.position_time_constant", "s", Tunable, RealRange::closed(0.0, 1e3), "Crossover time constant of the position complementary filter (velocity integrated, corrected toward the measured position); 0 = off", filter.position_time_constant),
    real_parameter!("filter.velocity_time_constant", "s", Tunable, RealRange::closed(0.0, 1e3), "1/omega_n of the observer of velocity and body rates driven by the predicted rotor forces and torques, with a bias state for model error; 0 = off", filter.velocity_time_constant),
    real_parameter!("estimator.activation_hysteresis", "1", Tunable, RealRange::closed(0.0, 1.0), "A rotor taken as faulty returns to k = 1 only when its estimated loss falls below activation_threshold minus this (0 = no hysteresis; at or above activation_threshold a faulty rotor stays faulty)", estimator.activation_hysteresis),
    // ---- Position control and flight after the loss of a rotor (appended: value references
    // of the rows above are unchanged).
    horizontal_input!("ref.x", "m", "Position reference x_d, world frame (used when outer_loop = 1, and by the loss modes)", 0 => value[0]),
    horizontal_input!("ref.y", "m", "Position reference y_d, world frame (used when outer_loop = 1, and by the loss modes)", 1 => value[1]),
    horizontal_input!("ref.x_dot", "m/s", "First time derivative of ref.x", 2 => rate[0]),
    horizontal_input!("ref.y_dot", "m/s", "First time derivative of ref.y", 3 => rate[1]),
    horizontal_input!("ref.x_ddot", "m/s2", "Second time derivative of ref.x", 4 => accel[0]),
    horizontal_input!("ref.y_ddot", "m/s2", "Second time derivative of ref.y", 5 => accel[1]),
    int_parameter!("outer_loop", Tunable, 0, 1, false, "Source of the roll/pitch references: 0 = the inputs ref.phi, ref.theta (the paper); 1 = a position loop on ref.x, ref.y (yaw reference still ref.psi)", outer_loop),
    real_parameter!("position.kp", "1/s2", Tunable, RealRange::closed(0.0, 1e4), "Stiffness k_p of the horizontal position loop (outer_loop = 1)", supervisor.position.kp),
    real_parameter!("position.kd", "1/s", Tunable, RealRange::closed(0.0, 1e4), "Damping k_d of the horizontal position loop (outer_loop = 1)", supervisor.position.kd),
    real_parameter!("position.ki", "1/s3", Tunable, RealRange::closed(0.0, 1e4), "Integral gain k_i of the horizontal position loop (outer_loop = 1)", supervisor.position.ki),
    real_parameter!("position.max_tilt", "rad", Tunable, RealRange::open(0.0, 1.5), "Largest tilt of the thrust direction the position loop asks for", supervisor.position.max_tilt),
    int_parameter!("total_loss.rotor", Tunable, -1, 4, false, "Loss of a rotor: -1 = never leave the normal mode; 0 = enter the relaxed-hover mode automatically when a rotor's effectiveness in use (estimated with allocation = 1, k_ext with allocation = 2) falls below total_loss.threshold; 1..4 = take that rotor as lost from the first step", loss_entry),
    real_parameter!("total_loss.threshold", "1", Tunable, RealRange::closed(0.0, 1.0), "Thrust effectiveness below which a rotor counts as lost (total_loss.rotor = 0)", supervisor.loss_threshold),
    real_parameter!("total_loss.tilt", "rad", Tunable, RealRange::closed(0.0, 0.6), "Tilt of the spin axis from body z at the nominal spin, relaxed-hover mode", supervisor.relaxed.tilt),
    real_parameter!("total_loss.yaw_damping", "N.m.s", Tunable, RealRange::closed(0.0, 1.0), "Aerodynamic yaw damping assumed by the relaxed-hover mode (sets the nominal spin of the tilt schedule)", supervisor.relaxed.yaw_damping),
    real_parameter!("total_loss.spin_fraction", "1", Tunable, RealRange::open(0.0, 1e3), "Fraction of the nominal spin at which the full tilt is scheduled (and mode 1 becomes 2)", supervisor.relaxed.spin_fraction),
    real_parameter!("total_loss.max_tilt_factor", "1", Tunable, RealRange::closed(1.0, 5.0), "Upper bound of the tilt schedule factor: a faster spin tilts the axis up to this multiple of total_loss.tilt", supervisor.relaxed.max_tilt_factor),
    real_parameter!("total_loss.axis_gain", "1/s", Tunable, RealRange::open(0.0, 1e4), "Gain of the spin-axis direction loop, relaxed-hover mode", supervisor.relaxed.axis_gain),
    real_parameter!("total_loss.rate_gain", "1/s", Tunable, RealRange::open(0.0, 1e4), "Gain of the roll/pitch-rate loop, relaxed-hover mode", supervisor.relaxed.rate_gain),
    real_parameter!("total_loss.kp_xy", "1/s2", Tunable, RealRange::closed(0.0, 1e4), "Horizontal position stiffness, relaxed-hover mode", supervisor.relaxed.kp_xy),
    real_parameter!("total_loss.kd_xy", "1/s", Tunable, RealRange::closed(0.0, 1e4), "Horizontal position damping, relaxed-hover mode", supervisor.relaxed.kd_xy),
    real_parameter!("total_loss.kp_z", "1/s2", Tunable, RealRange::closed(0.0, 1e4), "Altitude stiffness, relaxed-hover mode", supervisor.relaxed.kp_z),
    real_parameter!("total_loss.kd_z", "1/s", Tunable, RealRange::closed(0.0, 1e4), "Altitude damping, relaxed-hover mode", supervisor.relaxed.kd_z),
    real_parameter!("total_loss.ki_z", "1/s3", Tunable, RealRange::closed(0.0, 1e4), "Altitude integral gain, relaxed-hover mode", supervisor.relaxed.ki_z),
    real_parameter!("total_loss.max_horizontal_accel", "m/s2", Tunable, RealRange::open(0.0, 1e3), "Largest horizontal acceleration the relaxed-hover position loop asks for", supervisor.relaxed.max_horizontal_accel),
    int_output!("mode", 0, 3, "Flight mode of the last step: 0 = normal (super-twisting, four rotors); 1 = one rotor lost, spin-up; 2 = one rotor lost, relaxed hover (yaw given up); 3 = two opposing rotors lost, spinning on the live pair (yaw given up; lost_rotor is the first of the pair)", |m| codes::mode_code(m.extra.mode)),
    int_output!("lost_rotor", 0, 4, "Rotor (1..4) the controller takes as lost, 0 if none", |m| m.extra.lost_rotor),
    int_parameter!("detector.enable", Tunable, 0, 1, false, "Thrust-fault detection from the attitude dynamics (allocation = 1): 1 = the measured body rates are compared with the torque the model gives for the measured rotor speeds, and a rotor whose fitted loss reaches detector.threshold gets effectiveness 1 - loss in the allocation and in the total-loss entry (multiplying the speed-based estimate); 0 = off (the paper)", detector_enable),
    real_parameter!("detector.threshold", "1", Tunable, RealRange::closed(0.01, 1.0), "Fitted thrust loss at which the detector takes a rotor as damaged (released below half of it)", detector.threshold),
    real_parameter!("detector.time_constant", "s", Tunable, RealRange::open(0.0, 1e3), "Time constant of the first-order low-pass on the detector's per-sample loss fit", detector.time_constant),
    real_parameter!("detector.min_rotor_speed", "rad/s", Tunable, RealRange::closed(0.0, 1e6), "Below this measured speed a rotor's loss estimate is held (its torque signature is too small to fit)", detector.min_rotor_speed),
    quaternion_input!("q.w", "Attitude quaternion, scalar part (body to world, world z up), used with attitude_input = 1", 0),
    quaternion_input!("q.x", "Attitude quaternion, x component (body to world), used with attitude_input = 1", 1),
    quaternion_input!("q.y", "Attitude quaternion, y component (body to world), used with attitude_input = 1", 2),
    quaternion_input!("q.z", "Attitude quaternion, z component (body to world), used with attitude_input = 1", 3),
    int_parameter!("attitude_input", Tunable, 0, 1, false, "Attitude input: 0 = the ZYX Euler angles phi, theta, psi (the paper); 1 = the quaternion q.* (normalised): the four-rotor law uses its ZYX angles, the total-loss mode its rotation (no yaw wrapping, no singularity at theta = +-90 deg)", attitude_input),
    // Derived settings (tuning = 1): added after every earlier row, so value references stay.
    int_parameter!("tuning", Tunable, 0, 1, false, "Actuator and filter settings: 0 = as set (the defaults switch them off: the paper); 1 = every actuator.*, filter.* setting and estimator.activation_hysteresis left at 0 derived from the vehicle, estimator.motor_time_constant, actuator.delay_steps, the communication step and noise.* (design rule in the documentation); a setting given a non-zero value keeps it; gains.phi.k, gains.theta.k, gains.psi.k left at the paper's 500 are lowered where the noise they pass on would not fit the rotors' headroom", tuning),
    real_parameter!("noise.attitude", "rad", Tunable, RealRange::NON_NEGATIVE, "Standard deviation of the Euler-angle measurement noise, used by the derived settings (tuning = 1)", noise.attitude),
    real_parameter!("noise.body_rates", "rad/s", Tunable, RealRange::NON_NEGATIVE, "Standard deviation of the body-rate measurement noise, used by the derived settings (tuning = 1)", noise.body_rates),
    real_parameter!("noise.position", "m", Tunable, RealRange::NON_NEGATIVE, "Standard deviation of the position measurement noise, used by the derived settings (tuning = 1)", noise.position),
    real_parameter!("noise.velocity", "m/s", Tunable, RealRange::NON_NEGATIVE, "Standard deviation of the velocity measurement noise, used by the derived settings (tuning = 1)", noise.velocity),
    real_parameter!("noise.rotor_speed", "rad/s", Tunable, RealRange::NON_NEGATIVE, "Standard deviation of the rotor-speed measurement noise, used by the derived settings (tuning = 1)", noise.rotor_speed),
];

#[cfg(test)]
mod block_tests {
    use super::*;

    #[test]
    fn the_real_blocks_are_used_and_are_the_rows_storage() {
        // The FMI layer's own check: every block accepted, each element the row's value, each
        // row's setter storing at its place, `changed` bringing the rows up to date.
        fmi2_export::instance::check_real_blocks::<FtStaController>().unwrap();
    }

    #[test]
    fn the_output_block_holds_the_outputs_of_a_step() {
        // After a step the block must read what the rows read (the rows read `outputs`, which
        // the step wrote; the block is its mirror). Bit-for-bit: the same numbers copied.
        let mut m = FtStaController::new();
        for (i, var) in VARIABLES.iter().take(INPUT_BLOCK_LEN).enumerate() {
            if let Value::Real { set: Some(set), .. } = &var.value {
                // A hover-like sample: 2 m altitude, small angles, rotor speeds near hover.
                let v = match var.name {
                    "z" | "ref.z" => 2.0,
                    n if n.starts_with("omega_meas") => 400.0,
                    n if n.starts_with("k_ext") => 1.0,
                    _ => 0.001 * i as f64,
                };
                set(&mut m, v);
            }
        }
        m.exit_initialization().unwrap();
        for k in 0..3 {
            m.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            for (i, var) in VARIABLES[OUTPUT_BLOCK_FIRST as usize..][..OUTPUT_BLOCK_LEN]
                .iter()
                .enumerate()
            {
                let Value::Real { get, .. } = &var.value else {
                    panic!("`{}` is not Real", var.name)
                };
                assert_eq!(
                    get(&m).to_bits(),
                    m.output_block[i].to_bits(),
                    "{}",
                    var.name
                );
            }
        }
        assert!(m.output_block[..4].iter().any(|&w| w > 0.0));
    }
}
