//! The rotor/actuator layer shared by both plants: speed limits, motor dynamics and the fault
//! schedule turn rotor commands into the speeds the rotors really have, and those speeds into a
//! body-frame wrench. Keeping this in one place means the two plants can differ only in how
//! they integrate the rigid body.

use quadrotor_model::{RotorGeometry, VehicleParams};

use crate::config::{FaultEvent, FaultKind, MotorModel, PlantConfig};

/// A fault event at `time` is in force from the first (sub)step that starts at or after
/// `time − FAULT_TIME_TOLERANCE`: the plant's clock is a sum of step sizes and an event meant for
/// t = 0.2 s must not slip one step because the clock reads 0.19999999999999998.
const FAULT_TIME_TOLERANCE: f64 = 1e-9;

/// What is currently wrong with one rotor.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum RotorCondition {
    /// Works as designed.
    Healthy,
    /// Propeller damage: thrust and drag × k, speed as commanded.
    Thrust(f64),
    /// Motor degradation: spins at √k·commanded.
    Speed(f64),
    /// Speed frozen at this value, rad/s.
    Stuck(f64),
    /// No thrust, no torque, speed 0.
    Loss,
}

impl RotorCondition {
    /// Factor on K_f and K_m for the speed the rotor really has.
    fn aero_factor(self) -> f64 {
        match self {
            RotorCondition::Thrust(k) => k,
            RotorCondition::Loss => 0.0,
            _ => 1.0,
        }
    }

    /// Thrust obtained over thrust commanded at steady state, what allocation mode 2 (`k_ext`)
    /// should be told: k for thrust and speed faults, 0 for a lost rotor. A stuck rotor has no
    /// such ratio; it is reported as 1 because its propeller is intact.
    pub fn command_effectiveness(self) -> f64 {
        match self {
            RotorCondition::Healthy | RotorCondition::Stuck(_) => 1.0,
            RotorCondition::Thrust(k) | RotorCondition::Speed(k) => k,
            RotorCondition::Loss => 0.0,
        }
    }
}

/// Rotor thrusts and the body-frame wrench they produce with the speeds held over a substep.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RotorWrench {
    /// Thrust of each rotor along body +z, N.
    pub thrust: [f64; 4],
    /// Drag reaction torque of each rotor about body z (−spin·k·K_m·ω²), N·m.
    pub reaction: [f64; 4],
    /// Net rotor angular momentum along body z, J_R·Σ spin_i·ω_i, kg·m²/s (its gyroscopic torque
    /// on the airframe is −ω_body × (h·e_z), computed by the integrators since it depends on ω).
    pub rotor_momentum: f64,
    /// Spin-up reaction torque about body z, N·m: −J_R·Σ spin_i·ω̇_i, the mean over the substep
    /// (−J_R·Σ spin_i·Δω_i/h, exact: the impulse equals the rotors' momentum change). 0 for
    /// ideal motors, whose speed jumps (see [`MotorModel::Ideal`]).
    pub spin_up_torque: f64,
}

impl RotorWrench {
    /// Total rotor force, body frame, N (thrusts along +z).
    pub fn force_body(&self) -> [f64; 3] {
        [0.0, 0.0, self.thrust.iter().sum()]
    }

    /// Rotor torque about the centre of mass, body frame, N·m: thrust moments r_i × (0, 0, T_i)
    /// plus the drag reactions. (The rapier plant gets the thrust moments from rapier instead,
    /// by applying each thrust at its world point.)
    pub fn torque_body(&self, geometry: &RotorGeometry) -> [f64; 3] {
        let mut tau = [0.0; 3];
        for (i, rotor) in geometry.rotors.iter().enumerate() {
            let [x, y, _] = rotor.position;
            let t = self.thrust[i];
            // r × (0, 0, T) = (y·T, −x·T, 0)
            tau[0] += y * t;
            tau[1] -= x * t;
            tau[2] += self.reaction[i];
        }
        tau[2] += self.spin_up_torque;
        tau
    }
}

/// The four rotors of the true vehicle: limits, motor model and faults.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct RotorBank {
    params: VehicleParams,
    geometry: RotorGeometry,
    motor: MotorModel,
    /// Fault events sorted by time (stable: same-time events apply in file order).
    schedule: Vec<FaultEvent>,
    next_event: usize,
    condition: [RotorCondition; 4],
    /// Last commands, limited to [0, Ω_max], rad/s.
    command: [f64; 4],
    /// Speeds the rotors have now, rad/s.
    speed: [f64; 4],
    /// Speeds held over the last substep (what the forces used), rad/s.
    held: [f64; 4],
    /// Spin-up reaction torque of the last substep, N·m (see [`RotorWrench::spin_up_torque`]).
    spin_up_torque: f64,
    /// What [`Self::advance`] needs that is fixed between fault events and step-size changes;
    /// `None` until the next substep rebuilds it. Not serialized: derived from the fields above.
    #[serde(skip)]
    fixed: Option<PerStepSize>,
}

/// Per-run constants of [`RotorBank::advance`], so that a square root and an exponential are
/// taken once per fault event or step size rather than per rotor per substep.
#[derive(Debug, Clone, Copy)]
struct PerStepSize {
    /// The substep length they are for, s.
    h: f64,
    /// The first-order motor's decay over `h`, exp(−h/τ) for τ up and τ down (unused with ideal
    /// motors, 1 then). The same expression as in [`first_order_substep`], so the same bits.
    decay: [f64; 2],
    /// √k of each rotor with a speed fault, 1 otherwise.
    speed_factor: [f64; 4],
    /// Thrust and reaction torque per ω² of each rotor, k·K_f and −spin·k·K_m (the leading
    /// products of [`RotorBank::wrench`], so the same bits).
    thrust_factor: [f64; 4],
    reaction_factor: [f64; 4],
}

impl RotorBank {
    /// Rotors of `config.params` spinning at `initial_speed` (commanded the same), no fault yet.
    /// `config` is assumed validated.
    pub fn new(config: &PlantConfig, initial_speed: [f64; 4]) -> Self {
        let mut schedule = config.faults.clone();
        schedule.sort_by(|a, b| a.time.total_cmp(&b.time));
        let omega_max = config.params.omega_max;
        let speed = initial_speed.map(|w| limit(w, omega_max));
        RotorBank {
            params: config.params,
            geometry: RotorGeometry::from_params(&config.params),
            motor: config.motor,
            schedule,
            next_event: 0,
            condition: [RotorCondition::Healthy; 4],
            command: speed,
            speed,
            held: speed,
            spin_up_torque: 0.0,
            fixed: None,
        }
    }

    /// The rotor layout (one definition shared with the controller).
    pub fn geometry(&self) -> &RotorGeometry {
        &self.geometry
    }

    /// Sets the commands, limited to [0, Ω_max]; a NaN command counts as 0 (motor off) so that a
    /// broken controller output cannot put NaN into the dynamics.
    pub fn set_commands(&mut self, omega_cmd: &[f64; 4]) {
        let omega_max = self.params.omega_max;
        self.command = omega_cmd.map(|w| limit(w, omega_max));
    }

    /// Speeds the rotors have now, rad/s (what a tachometer measures).
    pub fn speeds(&self) -> [f64; 4] {
        self.speed
    }

    /// Current condition of each rotor.
    pub fn conditions(&self) -> [RotorCondition; 4] {
        self.condition
    }

    /// Thrust effectiveness each rotor has now (see [`RotorCondition::command_effectiveness`]).
    pub fn effectiveness(&self) -> [f64; 4] {
        self.condition.map(RotorCondition::command_effectiveness)
    }

    /// Applies the fault events due by time `t` (s).
    pub fn apply_faults(&mut self, t: f64) {
        while let Some(ev) = self.schedule.get(self.next_event) {
            if ev.time > t + FAULT_TIME_TOLERANCE {
                break;
            }
            let i = ev.rotor - 1;
            self.condition[i] = match ev.kind {
                FaultKind::Thrust => RotorCondition::Thrust(ev.level.unwrap_or(1.0)),
                FaultKind::Speed => RotorCondition::Speed(ev.level.unwrap_or(1.0)),
                FaultKind::Stuck => RotorCondition::Stuck(self.speed[i]),
                FaultKind::Loss => RotorCondition::Loss,
            };
            if self.condition[i] == RotorCondition::Loss {
                self.speed[i] = 0.0;
            }
            self.fixed = None;
            self.next_event += 1;
        }
    }

    /// Advances the rotors over the substep [t, t + h): applies due faults, moves the speeds
    /// along the motor model, and returns the wrench of the speeds held over the substep.
    pub fn advance(&mut self, t: f64, h: f64) -> RotorWrench {
        self.apply_faults(t);
        let omega_max = self.params.omega_max;
        let fixed = match self.fixed {
            Some(f) if f.h.to_bits() == h.to_bits() => f,
            _ => {
                let f = self.per_step_size(h);
                self.fixed = Some(f);
                f
            }
        };
        let start = self.speed;
        let mut change = [0.0; 4];
        for i in 0..4 {
            let target = match self.condition[i] {
                RotorCondition::Healthy | RotorCondition::Thrust(_) => self.command[i],
                RotorCondition::Speed(_) => {
                    limit(fixed.speed_factor[i] * self.command[i], omega_max)
                }
                RotorCondition::Stuck(w) => {
                    self.held[i] = w;
                    self.speed[i] = w;
                    continue;
                }
                RotorCondition::Loss => {
                    // A lost rotor's momentum leaves with the rotor (broken off or stopped by
                    // the failure itself), not through the airframe: no spin-up torque.
                    self.held[i] = 0.0;
                    self.speed[i] = 0.0;
                    continue;
                }
            };
            match self.motor {
                MotorModel::Ideal => {
                    // The speed jumps; no spin-up torque (see `MotorModel::Ideal`).
                    self.held[i] = target;
                    self.speed[i] = target;
                    continue;
                }
                MotorModel::FirstOrder {
                    time_constant,
                    time_constant_down,
                    slew_limit,
                } => {
                    let w0 = self.speed[i];
                    // The target is held over the substep, so the speed moves one way only and
                    // one time constant applies throughout.
                    let (tau, decay) = match time_constant_down {
                        Some(down) if target < w0 => (down, fixed.decay[1]),
                        _ => (time_constant, fixed.decay[0]),
                    };
                    let (end, mean) =
                        first_order_substep_with(w0, target, tau, slew_limit, h, decay);
                    self.held[i] = mean;
                    self.speed[i] = end;
                }
            }
            change[i] = self.speed[i] - start[i];
        }
        self.spin_up_torque = -self.params.rotor_inertia
            * self
                .geometry
                .rotors
                .iter()
                .zip(change)
                .map(|(r, d)| r.spin.sign() * d)
                .sum::<f64>()
            / h;
        self.wrench_with(&fixed)
    }

    /// The constants of substeps of length `h` under the current conditions.
    fn per_step_size(&self, h: f64) -> PerStepSize {
        let decay = match self.motor {
            MotorModel::Ideal => [1.0; 2],
            MotorModel::FirstOrder {
                time_constant,
                time_constant_down,
                ..
            } => {
                let down = time_constant_down.unwrap_or(time_constant);
                [(-h / time_constant).exp(), (-h / down).exp()]
            }
        };
        let kf = self.params.thrust_coefficient;
        let km = self.params.drag_coefficient;
        let aero = self.condition.map(RotorCondition::aero_factor);
        PerStepSize {
            h,
            decay,
            speed_factor: self.condition.map(|c| match c {
                RotorCondition::Speed(k) => k.sqrt(),
                _ => 1.0,
            }),
            thrust_factor: aero.map(|k| k * kf),
            reaction_factor: std::array::from_fn(|i| {
                -self.geometry.rotors[i].spin.sign() * aero[i] * km
            }),
        }
    }

    /// [`Self::wrench`] from the factors of `fixed`.
    fn wrench_with(&self, fixed: &PerStepSize) -> RotorWrench {
        let mut w = RotorWrench::default();
        for i in 0..4 {
            let sq = self.held[i] * self.held[i];
            w.thrust[i] = fixed.thrust_factor[i] * sq;
            w.reaction[i] = fixed.reaction_factor[i] * sq;
        }
        w.rotor_momentum = self.params.rotor_inertia * self.geometry.net_rotor_speed(&self.held);
        w.spin_up_torque = self.spin_up_torque;
        w
    }

    /// The wrench of the speeds held over the last substep.
    pub fn wrench(&self) -> RotorWrench {
        let kf = self.params.thrust_coefficient;
        let km = self.params.drag_coefficient;
        let mut w = RotorWrench::default();
        for (i, rotor) in self.geometry.rotors.iter().enumerate() {
            let k = self.condition[i].aero_factor();
            let sq = self.held[i] * self.held[i];
            w.thrust[i] = k * kf * sq;
            w.reaction[i] = -rotor.spin.sign() * k * km * sq;
        }
        w.rotor_momentum = self.params.rotor_inertia * self.geometry.net_rotor_speed(&self.held);
        w.spin_up_torque = self.spin_up_torque;
        w
    }
}

/// Exact solution over a substep of length `h` of the first-order motor with an optional slew
/// limit, `ω̇ = clamp((target − ω)/τ, −S, S)`, from `w0` with `target` held: the speed at the end
/// and the mean speed over the substep (what the forces use, so the impulse does not depend on
/// h). While the first-order rate would exceed S the speed ramps at ±S; once within S·τ of the
/// target it follows the exponential.
pub fn first_order_substep(
    w0: f64,
    target: f64,
    tau: f64,
    slew_limit: Option<f64>,
    h: f64,
) -> (f64, f64) {
    first_order_substep_with(w0, target, tau, slew_limit, h, (-h / tau).exp())
}

/// [`first_order_substep`] with the decay over the whole substep, `decay_h` = exp(−h/τ), from
/// the caller (computed once per step size); the remainder after a slew ramp, shorter than `h`,
/// still takes its own exponential.
fn first_order_substep_with(
    w0: f64,
    target: f64,
    tau: f64,
    slew_limit: Option<f64>,
    h: f64,
    decay_h: f64,
) -> (f64, f64) {
    let exponential = |w: f64, dt: f64| -> (f64, f64) {
        // Exact solution of τ·ω̇ = target − ω and its integral over dt.
        let a = if dt == h { decay_h } else { (-dt / tau).exp() };
        let end = target + (w - target) * a;
        let area = target * dt + (w - target) * tau * (1.0 - a);
        (end, area)
    };
    let gap = target - w0;
    let (end, area) = match slew_limit {
        Some(slew) if gap.abs() > slew * tau => {
            let dir = gap.signum();
            // Ramp until the gap is S·τ (where the first-order rate equals S).
            let ramp_time = (gap.abs() - slew * tau) / slew;
            if ramp_time >= h {
                let end = w0 + dir * slew * h;
                (end, 0.5 * (w0 + end) * h)
            } else {
                let w1 = w0 + dir * slew * ramp_time;
                let (end, area) = exponential(w1, h - ramp_time);
                (end, 0.5 * (w0 + w1) * ramp_time + area)
            }
        }
        _ => exponential(w0, h),
    };
    (end, area / h)
}

/// Clamps to [0, Ω_max]; NaN and −∞ give 0, +∞ gives Ω_max.
fn limit(w: f64, omega_max: f64) -> f64 {
    if w.is_nan() {
        0.0
    } else {
        w.clamp(0.0, omega_max)
    }
}

#[cfg(test)]
mod cache_tests {
    use super::*;

    fn event(time: f64, rotor: usize, kind: FaultKind, level: Option<f64>) -> FaultEvent {
        FaultEvent {
            time,
            rotor,
            kind,
            level,
        }
    }

    #[test]
    fn cached_factors_give_the_uncached_speeds_and_wrench_bit_for_bit() {
        // The per-step-size constants (√k, exp(−h/τ), k·K_f, −spin·k·K_m) are only a cache:
        // speeds must equal `first_order_substep` (which takes its own exp) on the √k-scaled
        // command, and the returned wrench must equal `wrench()` (its own products), to the bit,
        // across fault events (which rebuild the cache) and a change of step size.
        for motor in [
            MotorModel::Ideal,
            MotorModel::first_order(0.03),
            MotorModel::FirstOrder {
                time_constant: 0.02,
                time_constant_down: Some(0.05),
                slew_limit: None,
            },
        ] {
            let config = PlantConfig {
                motor,
                faults: vec![
                    event(0.004, 2, FaultKind::Speed, Some(0.36)),
                    event(0.007, 3, FaultKind::Thrust, Some(0.5)),
                    event(0.011, 1, FaultKind::Stuck, None),
                    event(0.013, 4, FaultKind::Loss, None),
                ],
                ..PlantConfig::default()
            };
            let mut bank = RotorBank::new(&config, [400.0; 4]);
            let omega_max = config.params.omega_max;
            let mut t = 0.0;
            for n in 0..20 {
                let h = if n < 10 { 0.001 } else { 0.0005 };
                let cmd = [
                    300.0 + 17.0 * n as f64,
                    520.0 - 9.0 * n as f64,
                    450.0,
                    610.0,
                ];
                bank.set_commands(&cmd);
                let before = bank.speeds();
                let wrench = bank.advance(t, h);
                assert_eq!(
                    format!("{wrench:?}"),
                    format!("{:?}", bank.wrench()),
                    "step {n}"
                );
                for i in 0..4 {
                    let factor = match bank.conditions()[i] {
                        RotorCondition::Speed(k) => k.sqrt(),
                        RotorCondition::Stuck(_) | RotorCondition::Loss => continue,
                        _ => 1.0,
                    };
                    let target = limit(factor * cmd[i], omega_max);
                    let expected = match motor {
                        MotorModel::Ideal => target,
                        MotorModel::FirstOrder {
                            time_constant,
                            time_constant_down,
                            slew_limit,
                        } => {
                            let tau = match time_constant_down {
                                Some(down) if target < before[i] => down,
                                _ => time_constant,
                            };
                            first_order_substep(before[i], target, tau, slew_limit, h).0
                        }
                    };
                    assert_eq!(
                        bank.speeds()[i].to_bits(),
                        expected.to_bits(),
                        "{motor:?}, step {n}, rotor {}",
                        i + 1
                    );
                }
                t += h;
            }
        }
    }
}
