//! The flight modes around the sliding-mode controller: the optional horizontal position loop
//! in the normal mode, detection of a lost rotor, and the relaxed-hover mode after it.
//!
//! Modes ([`FlightMode`]): normal — the super-twisting law of the paper with four rotors;
//! spin-up — one rotor lost, relaxed-hover control running while the spin builds towards its
//! scheduled rate; relaxed hover — spinning at (or beyond) that rate.
//! A lost rotor does not come back: once left, the normal mode is not re-entered until reset.
//!
//! Entry into the loss modes ([`LossEntry`]): automatically when the smallest effectiveness
//! the allocator would use falls below the threshold — the estimate from the measured rotor
//! speeds (times the thrust-fault detector's, [`crate::detector`], when enabled) with
//! [`AllocationMode::Estimated`], `k_ext` with [`AllocationMode::External`] (with
//! [`AllocationMode::Nominal`] the controller is fault-unaware and never enters); forced for a
//! given rotor from the first step; or never.

use serde::{Deserialize, Serialize};

use crate::allocation::AllocationMode;
use crate::controller::{ControllerInputs, ControllerOutputs, FlightController, InputError};
use crate::params::{check_closed, ParamError, VehicleParams};
use crate::position::{HorizontalReference, OuterLoop, PositionGains, PositionLoop, PositionState};
use crate::relaxed_hover::{
    EquilibriumError, HoverTarget, RelaxedHoverConfig, RelaxedHoverController, RelaxedHoverState,
};

/// Which law runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FlightMode {
    /// Four rotors, super-twisting sliding-mode control (the paper).
    #[default]
    Normal,
    /// One rotor lost, spin building up.
    SpinUp,
    /// One rotor lost, relaxed hover at the scheduled spin.
    RelaxedHover,
    /// Two opposing rotors lost: the live pair spins the vehicle about body z and steers the
    /// axis through the gyroscopic coupling (see [`crate::two_rotor`]).
    TwoRotorSpin,
}

/// How the loss mode is entered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LossEntry {
    /// Never (the paper's behaviour).
    Disabled,
    /// Automatically, from the effectiveness the allocator uses.
    Automatic,
    /// Rotor index `j` (0..3) is taken as lost from the first step.
    Forced(usize),
}

/// Configuration of the modes around the sliding-mode controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SupervisorConfig {
    /// Which outer loop gives the roll/pitch references in the normal mode.
    pub outer_loop: OuterLoop,
    /// Position loop of the normal mode.
    pub position: PositionGains,
    /// How the loss mode is entered.
    pub loss_entry: LossEntry,
    /// Effectiveness below which a rotor counts as lost (automatic entry), in [0, 1].
    pub loss_threshold: f64,
    /// The relaxed-hover controller.
    pub relaxed: RelaxedHoverConfig,
}

/// Default loss threshold: below 10 % thrust effectiveness a rotor is treated as gone. The
/// four-rotor allocation holds thrust, roll and pitch down to about 12–16 % (the physical limit
/// of four-axis control with Table 1), so the paper's 60 % speed loss (16 %) stays in the
/// normal mode.
pub const DEFAULT_LOSS_THRESHOLD: f64 = 0.1;

impl Default for SupervisorConfig {
    fn default() -> Self {
        SupervisorConfig {
            outer_loop: OuterLoop::Attitude,
            position: PositionGains::default(),
            loss_entry: LossEntry::Automatic,
            loss_threshold: DEFAULT_LOSS_THRESHOLD,
            relaxed: RelaxedHoverConfig::default(),
        }
    }
}

impl SupervisorConfig {
    /// Validates every part, naming the first offending field.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.position.validate()?;
        check_closed("total_loss.threshold", self.loss_threshold, 0.0, 1.0)?;
        self.relaxed.validate()
    }
}

/// State of the modes: plain data.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SupervisorState {
    /// The mode running.
    pub mode: FlightMode,
    /// Index 0..3 of the rotor taken as lost, once one is.
    pub lost_rotor: Option<usize>,
    /// Position held in the loss modes when the outer loop is the attitude one (the position at
    /// entry), world frame, m.
    pub hold: [f64; 2],
    /// Position loop integral.
    pub position: PositionState,
    /// Relaxed-hover controller state.
    pub relaxed: RelaxedHoverState,
    /// The rotor opposite `lost_rotor` is lost too (two-rotor mode).
    #[serde(default)]
    pub lost_pair: bool,
}

/// What the modes add to the sliding-mode controller's outputs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SupervisorOutputs {
    /// Mode that produced the command.
    pub mode: FlightMode,
    /// Rotor number 1..4 taken as lost, 0 if none.
    pub lost_rotor: i32,
    /// Roll and pitch references the attitude channels used (normal mode), rad.
    pub attitude_reference: [f64; 2],
}

/// The modes, built once for a vehicle: position loop and one relaxed-hover controller per
/// rotor (a rotor whose equilibrium does not exist cannot be flown without).
#[derive(Debug, Clone)]
pub struct Supervisor {
    config: SupervisorConfig,
    position: PositionLoop,
    relaxed: [Option<RelaxedHoverController>; 4],
}

/// The roll and pitch references the attitude channels use with these inputs.
fn attitude_reference(inputs: &ControllerInputs) -> [f64; 2] {
    [inputs.reference.value[1], inputs.reference.value[2]]
}

impl Supervisor {
    /// Modes for `params` with validated `config`. Fails only on a bad configuration; a vehicle
    /// without an equilibrium for some rotor gets no loss mode for that rotor.
    pub fn new(config: SupervisorConfig, params: &VehicleParams) -> Result<Self, ParamError> {
        config.validate()?;
        let position = PositionLoop::new(config.position, params)?;
        let relaxed =
            [0, 1, 2, 3].map(
                |j| match RelaxedHoverController::new(params, &config.relaxed, j) {
                    Ok(c) => Some(c),
                    Err(EquilibriumError::Param(_)) | Err(_) => None,
                },
            );
        Ok(Supervisor {
            config,
            position,
            relaxed,
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &SupervisorConfig {
        &self.config
    }

    /// The relaxed-hover controller for rotor index `j`, if that rotor can be lost.
    pub fn relaxed_hover(&self, j: usize) -> Option<&RelaxedHoverController> {
        self.relaxed.get(j).and_then(Option::as_ref)
    }

    /// The effectiveness automatic entry reads, if it reads any.
    fn effectiveness_in_use(
        &self,
        ctl: &FlightController,
        inputs: &ControllerInputs,
    ) -> Option<[f64; 4]> {
        match (self.config.loss_entry, ctl.config().allocation) {
            (LossEntry::Automatic, AllocationMode::Estimated) => Some(ctl.effectiveness_estimate()),
            (LossEntry::Automatic, AllocationMode::External) => Some(inputs.k_ext),
            _ => None,
        }
    }

    /// The rotor (index) the effectiveness in use says is lost, if any.
    fn detect(&self, ctl: &FlightController, inputs: &ControllerInputs) -> Option<usize> {
        let k = match self.config.loss_entry {
            LossEntry::Disabled => return None,
            LossEntry::Forced(j) => return Some(j),
            LossEntry::Automatic => self.effectiveness_in_use(ctl, inputs)?,
        };
        let (j, kmin) =
            k.iter().enumerate().fold(
                (0, f64::INFINITY),
                |best, (i, &v)| if v < best.1 { (i, v) } else { best },
            );
        (kmin < self.config.loss_threshold && self.relaxed[j].is_some()).then_some(j)
    }

    /// One step of the whole controller: the normal mode (with the position loop if selected)
    /// through `ctl`, or the relaxed-hover mode once a rotor is lost. Advances `state` and
    /// `ctl`'s state by `dt`.
    pub fn step(
        &self,
        ctl: &mut FlightController,
        inputs: &ControllerInputs,
        horizontal: &HorizontalReference,
        state: &mut SupervisorState,
        dt: f64,
    ) -> Result<(ControllerOutputs, SupervisorOutputs), InputError> {
        // The step size first, as before (which error a call with both wrong gets).
        if !(dt.is_finite() && dt > 0.0) {
            return Err(InputError::BadStep(dt));
        }
        inputs.validate()?;
        horizontal.validate()?;
        self.step_prevalidated(ctl, inputs, horizontal, state, dt)
    }

    /// [`Supervisor::step`] for a caller whose inputs passed the checks of
    /// [`ControllerInputs::validate`] and [`HorizontalReference::validate`] already (every value
    /// finite), so they are not repeated on every step: the FMU model, whose inputs are only
    /// ever set through its variable table, which refuses a non-finite value before it is
    /// stored. `dt` is still checked. Given non-finite inputs anyway, the outputs may be
    /// non-finite (nothing else goes wrong); debug builds assert the precondition.
    pub fn step_prevalidated(
        &self,
        ctl: &mut FlightController,
        inputs: &ControllerInputs,
        horizontal: &HorizontalReference,
        state: &mut SupervisorState,
        dt: f64,
    ) -> Result<(ControllerOutputs, SupervisorOutputs), InputError> {
        debug_assert!(
            inputs.validate().is_ok() && horizontal.validate().is_ok(),
            "step_prevalidated with inputs that do not pass validate"
        );
        if !(dt.is_finite() && dt > 0.0) {
            return Err(InputError::BadStep(dt));
        }
        let mut next = *state;
        let mut extra = SupervisorOutputs::default();
        if next.mode == FlightMode::Normal {
            if let Some(j) = self.forced_or_latched_detection(ctl, inputs) {
                self.enter(&mut next, j, ctl, inputs);
            } else {
                let out = match self.position_inputs(inputs, horizontal, &next) {
                    // References computed from finite inputs can still overflow: checked.
                    Some(sta_inputs) => {
                        extra.attitude_reference = attitude_reference(&sta_inputs);
                        ctl.step(&sta_inputs, dt)?
                    }
                    // The inputs and dt were validated above: not again on every step.
                    None => {
                        extra.attitude_reference = attitude_reference(inputs);
                        ctl.step_validated(inputs, dt)
                    }
                };
                if self.config.outer_loop == OuterLoop::Position {
                    self.position
                        .advance(&inputs.measurements, horizontal, &mut next.position, dt);
                }
                // The estimator has just folded in this sample's rotor speeds.
                match self.detect(ctl, inputs) {
                    Some(j) => self.enter(&mut next, j, ctl, inputs),
                    None => {
                        *state = next;
                        extra.mode = FlightMode::Normal;
                        return Ok((out, extra));
                    }
                }
            }
        }
        let tau = ctl.config().estimator.motor_time_constant;
        let out = self.relaxed_step(inputs, horizontal, &mut next, &mut extra, tau, dt);
        *state = next;
        Ok((out, extra))
    }

    /// The outputs for this sample without advancing anything.
    pub fn evaluate(
        &self,
        ctl: &FlightController,
        inputs: &ControllerInputs,
        horizontal: &HorizontalReference,
        state: &SupervisorState,
    ) -> Result<(ControllerOutputs, SupervisorOutputs), InputError> {
        inputs.validate()?;
        horizontal.validate()?;
        let mut scratch = *state;
        let mut extra = SupervisorOutputs::default();
        if scratch.mode == FlightMode::Normal {
            match self.forced_or_latched_detection(ctl, inputs) {
                Some(j) => self.enter(&mut scratch, j, ctl, inputs),
                None => {
                    let sta_inputs = self
                        .position_inputs(inputs, horizontal, &scratch)
                        .unwrap_or(*inputs);
                    extra.attitude_reference = attitude_reference(&sta_inputs);
                    return Ok((ctl.evaluate(&sta_inputs)?, extra));
                }
            }
        }
        // Evaluation must not advance: a zero-length step of the relaxed law changes nothing
        // but the last-thrust memory, which is discarded with `scratch`.
        let tau = ctl.config().estimator.motor_time_constant;
        let out = self.relaxed_step(inputs, horizontal, &mut scratch, &mut extra, tau, 0.0);
        Ok((out, extra))
    }

    fn forced_or_latched_detection(
        &self,
        ctl: &FlightController,
        inputs: &ControllerInputs,
    ) -> Option<usize> {
        match self.config.loss_entry {
            LossEntry::Forced(j) if self.relaxed[j].is_some() => Some(j),
            // External effectiveness is known before the step: act on it at once.
            LossEntry::Automatic if ctl.config().allocation == AllocationMode::External => {
                self.detect(ctl, inputs)
            }
            _ => None,
        }
    }

    fn enter(
        &self,
        state: &mut SupervisorState,
        j: usize,
        ctl: &FlightController,
        inputs: &ControllerInputs,
    ) {
        // Two opposing rotors lost at once: both below the threshold in the same sample (they
        // go through the same filter from the same step on).
        state.lost_pair = self
            .effectiveness_in_use(ctl, inputs)
            .is_some_and(|k| k[(j + 2) % 4] < self.config.loss_threshold);
        state.mode = if state.lost_pair {
            FlightMode::TwoRotorSpin
        } else {
            FlightMode::SpinUp
        };
        state.lost_rotor = Some(j);
        let p = inputs.measurements.position;
        state.hold = [p[0], p[1]];
        state.relaxed = RelaxedHoverState::default();
    }

    /// The inputs of the sliding-mode controller in the normal mode when the position loop
    /// sets the attitude references; `None` with the attitude outer loop, where they are
    /// `inputs` themselves (no copy on that path).
    fn position_inputs(
        &self,
        inputs: &ControllerInputs,
        horizontal: &HorizontalReference,
        state: &SupervisorState,
    ) -> Option<ControllerInputs> {
        if self.config.outer_loop != OuterLoop::Position {
            return None;
        }
        let mut sta = *inputs;
        sta.reference = self.position.attitude_reference(
            &inputs.measurements,
            horizontal,
            &inputs.reference,
            &state.position,
        );
        Some(sta)
    }

    fn relaxed_step(
        &self,
        inputs: &ControllerInputs,
        horizontal: &HorizontalReference,
        state: &mut SupervisorState,
        extra: &mut SupervisorOutputs,
        motor_time_constant: f64,
        dt: f64,
    ) -> ControllerOutputs {
        let j = state.lost_rotor.unwrap_or(0);
        let Some(rh) = self.relaxed[j].as_ref() else {
            // Not reachable: a rotor without an equilibrium is never entered.
            return ControllerOutputs::default();
        };
        let r = &inputs.reference;
        let (xy, vxy, axy) = match self.config.outer_loop {
            OuterLoop::Position => (horizontal.value, horizontal.rate, horizontal.accel),
            OuterLoop::Attitude => (state.hold, [0.0; 2], [0.0; 2]),
        };
        let target = HoverTarget {
            position: [xy[0], xy[1], r.value[0]],
            velocity: [vxy[0], vxy[1], r.rate[0]],
            accel: [axy[0], axy[1], r.accel[0]],
        };
        let mut k = [1.0; 4];
        k[j] = 0.0;
        if state.lost_pair {
            k[(j + 2) % 4] = 0.0;
        }
        let mut cmd = rh.step_with_motor_lag(
            &inputs.measurements,
            &target,
            &k,
            &mut state.relaxed,
            dt,
            motor_time_constant,
        );
        if state.lost_pair {
            cmd.omega_cmd = rh.pair_command_lag(
                &cmd.omega_cmd,
                &inputs.measurements.rotor_speeds,
                motor_time_constant,
                &mut state.relaxed,
                dt,
            );
        }
        if !state.lost_pair && rh.spun_up(inputs.measurements.body_rates[2]) {
            state.mode = FlightMode::RelaxedHover;
        }
        extra.mode = state.mode;
        extra.lost_rotor = j as i32 + 1;
        ControllerOutputs {
            omega_cmd: cmd.omega_cmd,
            u: cmd.achieved,
            s: [0.0; 4],
            k_est: k,
            saturated: cmd.saturated,
        }
    }
}
