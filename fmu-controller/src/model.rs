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
use crate::finite::{all_finite, non_finite_refusal};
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
    fn set_outputs(&mut self, o: &ControllerOutputs) {
        self.outputs = *o;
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

    /// The outputs of the current inputs with the state at rest (before the first step), for
    /// [`Model::update_outputs`].
    fn evaluate_outputs(&mut self) -> Result<(), String> {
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
        // Only a step refuses a non-finite attitude reference; an evaluation never did.
        non_finite_refusal(&outputs, self.controller.state(), &[])?;
        self.set_outputs(&outputs);
        self.extra = extra;
        self.outputs_stale = false;
        Ok(())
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

impl Model for FtStaController {
    const MODEL_IDENTIFIER: &'static str = "FtStaController";
    const GUID: &'static str = "{befdcc47-cbae-4974-8bae-e17875dc71e4}";
    const DESCRIPTION: &'static str = "Fault-tolerant super-twisting sliding-mode flight controller with control allocation for a quadrotor (altitude and attitude channels, rotor speed commands)";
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
        model.set_outputs(&outputs);
        model
    }

    #[inline]
    fn update_outputs(&mut self) -> Result<(), String> {
        // After the first step (every getter call of a running host) nothing to do.
        if self.stepped || !self.outputs_stale {
            return Ok(());
        }
        self.evaluate_outputs()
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
        // By reference: the results are copied once, into the model, after the checks.
        let (outputs, extra) = match &stepped {
            Ok((outputs, extra)) => (outputs, extra),
            Err(e) => {
                self.controller.set_state(before);
                return Err(e.to_string());
            }
        };
        // Finite inputs far outside any flight (e.g. an angle of -1.8e308 rad) can overflow to
        // ±inf inside the laws: refuse the step rather than hand out a non-finite command.
        if let Err(e) =
            non_finite_refusal(outputs, self.controller.state(), &extra.attitude_reference)
        {
            self.controller.set_state(before);
            return Err(e);
        }
        self.supervisor_state = supervisor_state;
        self.extra = *extra;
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
        model.set_outputs(&outputs);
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

/// Number of inputs in the input block (value references 0 ..).
const INPUT_BLOCK_LEN: usize = 32;
/// Number of Real outputs in the output block.
const OUTPUT_BLOCK_LEN: usize = 16;
/// Value reference of `omega_cmd[1]`, the first output.
const OUTPUT_BLOCK_FIRST: u32 = 32;
/// Value reference of `ref.x`, the first position reference.
const HORIZONTAL_BLOCK_FIRST: u32 = 83;

mod table;
use table::REAL_BLOCKS;
pub use table::{UNITS, VARIABLES};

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
