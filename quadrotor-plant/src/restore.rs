//! The dynamic state of the plants, apart from their configuration, and its checked restore.
//!
//! A plant that is saved (an FMU state, a checkpoint) and read back from bytes it did not write
//! itself must not run whatever the bytes say: a rapier world read as it is carries its own
//! solver settings, substep count, rotor limits, gravity and body indices, none of which the
//! configuration's validation ever saw. So a plant is restored by building it afresh from its
//! validated configuration ([`crate::RapierPlant::new`], [`crate::OdePlant::new`]) and carrying
//! over only what evolves in time, each part checked: kinematics finite with a unit quaternion,
//! rotor speeds within [0, Ω_max], the fault progress consistent with the schedule and the
//! clock, the crash time within the clock. Anything else is refused with a [`PlantError`] that
//! names the field (prefixed `state.`) and the allowed range.
//!
//! The continuation of a restored plant is the original's to the bit, with one exception: a
//! rapier plant saved while its airframe was in contact with the ground restarts rapier's
//! contact cache (manifolds and their warm-start impulses), so the contact forces of the next
//! steps differ at rounding level (the contact is carried to first order in any case, see the
//! crate docs).

use serde::{Deserialize, Serialize};

use crate::config::{FaultKind, PlantError};
use crate::rotors::{RotorBank, RotorCondition, FAULT_TIME_TOLERANCE};

/// How far a quaternion's norm may be from 1: both plants renormalise it every step, so it is 1
/// to a few ulp; 1e-9 leaves room for any platform's rounding and refuses anything that would
/// shear the body.
pub const UNIT_QUATERNION_TOLERANCE: f64 = 1e-9;

/// Relative slack on Ω_max for the speeds: a first-order motor's speed is a convex combination
/// of speeds within [0, Ω_max], which rounding can put one ulp beyond it.
const SPEED_SLACK: f64 = 1e-12;

fn invalid(field: impl Into<String>, value: impl std::fmt::Display, allowed: &str) -> PlantError {
    PlantError::Invalid {
        field: field.into(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// Every value of `values` finite, else an error naming `field[i]`.
pub(crate) fn check_finite(field: &str, values: &[f64]) -> Result<(), PlantError> {
    for (i, v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(invalid(format!("{field}[{i}]"), v, "finite (-inf, inf)"));
        }
    }
    Ok(())
}

/// `q` (`[w, x, y, z]`) finite and of norm 1 within [`UNIT_QUATERNION_TOLERANCE`].
pub(crate) fn check_unit_quaternion(field: &str, q: &[f64; 4]) -> Result<(), PlantError> {
    check_finite(field, q)?;
    let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    if (norm - 1.0).abs() > UNIT_QUATERNION_TOLERANCE {
        return Err(invalid(
            field,
            format!("{q:?} (norm {norm})"),
            &format!("a unit quaternion (norm within {UNIT_QUATERNION_TOLERANCE} of 1)"),
        ));
    }
    Ok(())
}

/// The plant clock `time` (s) finite and non-negative, and the crash time, if any, within
/// [0, time] (a rapier contact is dated at the start of its substep, hence the small slack
/// below 0 for rounding).
pub(crate) fn check_clock(time: f64, crashed_at: Option<f64>) -> Result<(), PlantError> {
    if !(time.is_finite() && time >= 0.0) {
        return Err(invalid("state.time", time, "[0, inf), finite"));
    }
    if let Some(c) = crashed_at {
        if !(c.is_finite() && c >= -FAULT_TIME_TOLERANCE && c <= time) {
            return Err(invalid(
                "state.crashed_at",
                c,
                &format!("[0, state.time = {time}] s"),
            ));
        }
    }
    Ok(())
}

/// What evolves in time in a [`RotorBank`]: fault progress, conditions, commands and speeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorDynamics {
    /// Number of fault events of the (time-sorted) schedule already applied.
    pub next_event: usize,
    /// Condition of each rotor.
    pub condition: [RotorCondition; 4],
    /// Last commands, limited to [0, Ω_max], rad/s.
    pub command: [f64; 4],
    /// Speeds the rotors have now, rad/s.
    pub speed: [f64; 4],
    /// Speeds held over the last substep, rad/s.
    pub held: [f64; 4],
    /// Spin-up reaction torque of the last substep, N·m.
    pub spin_up_torque: f64,
}

impl RotorBank {
    /// The bank's dynamic state.
    pub fn dynamics(&self) -> RotorDynamics {
        RotorDynamics {
            next_event: self.next_event,
            condition: self.condition,
            command: self.command,
            speed: self.speed,
            held: self.held,
            spin_up_torque: self.spin_up_torque,
        }
    }

    /// Takes over `d` after checking it against this bank's own configuration (built from a
    /// validated one) at plant time `time` (s), where no substep was longer than `max_substep`
    /// (s): speeds within [0, Ω_max], exactly the events due by `time` applied and the
    /// conditions the ones they produce. Nothing changes on an error.
    pub fn restore_dynamics(
        &mut self,
        d: &RotorDynamics,
        time: f64,
        max_substep: f64,
    ) -> Result<(), PlantError> {
        let omega_max = self.params.omega_max;
        let top = omega_max * (1.0 + SPEED_SLACK);
        let allowed = format!("[0, omega_max = {omega_max}] rad/s");
        for (name, values) in [
            ("command", &d.command),
            ("speed", &d.speed),
            ("held", &d.held),
        ] {
            for (i, w) in values.iter().enumerate() {
                if !(w.is_finite() && *w >= 0.0 && *w <= top) {
                    return Err(invalid(format!("state.rotors.{name}[{i}]"), w, &allowed));
                }
            }
        }
        check_finite("state.rotors.spin_up_torque", &[d.spin_up_torque])?;
        let n = self.schedule.len();
        if d.next_event > n {
            return Err(invalid(
                "state.rotors.next_event",
                d.next_event,
                &format!("0..={n} (events in the schedule)"),
            ));
        }
        // The conditions the applied events produce, in the order `apply_faults` applies them.
        let mut expected = [RotorCondition::Healthy; 4];
        for (k, ev) in self.schedule.iter().enumerate() {
            let applied = k < d.next_event;
            if applied && ev.time > time + FAULT_TIME_TOLERANCE {
                return Err(invalid(
                    "state.rotors.next_event",
                    d.next_event,
                    &format!(
                        "the events due by state.time = {time} s (event {} at {} s is not due)",
                        k + 1,
                        ev.time
                    ),
                ));
            }
            if !applied && ev.time + FAULT_TIME_TOLERANCE <= time - max_substep {
                return Err(invalid(
                    "state.rotors.next_event",
                    d.next_event,
                    &format!(
                        "the events due by state.time = {time} s (event {} at {} s is overdue)",
                        k + 1,
                        ev.time
                    ),
                ));
            }
            if applied {
                // ev.rotor is 1..=4: the schedule comes from a validated configuration.
                expected[ev.rotor - 1] = match ev.kind {
                    FaultKind::Thrust => RotorCondition::Thrust(ev.level.unwrap_or(1.0)),
                    FaultKind::Speed => RotorCondition::Speed(ev.level.unwrap_or(1.0)),
                    // The frozen speed is whatever the rotor had: checked below.
                    FaultKind::Stuck => RotorCondition::Stuck(f64::NAN),
                    FaultKind::Loss => RotorCondition::Loss,
                };
            }
        }
        for (i, &want) in expected.iter().enumerate() {
            let field = format!("state.rotors.condition[{i}]");
            match (want, d.condition[i]) {
                (RotorCondition::Stuck(_), RotorCondition::Stuck(w)) => {
                    if !(w.is_finite() && w >= 0.0 && w <= top) {
                        return Err(invalid(field, w, &allowed));
                    }
                    if d.speed[i] != w {
                        return Err(invalid(
                            format!("state.rotors.speed[{i}]"),
                            d.speed[i],
                            &format!("the stuck rotor's speed {w} rad/s"),
                        ));
                    }
                }
                (e, c) if e == c => {
                    if c == RotorCondition::Loss && (d.speed[i] != 0.0 || d.held[i] != 0.0) {
                        return Err(invalid(
                            format!("state.rotors.speed[{i}]"),
                            d.speed[i],
                            "0 rad/s for a lost rotor",
                        ));
                    }
                }
                (e, c) => {
                    return Err(invalid(
                        field,
                        format!("{c:?}"),
                        &format!("{e:?}, what the fault events applied so far produce"),
                    ))
                }
            }
        }
        self.next_event = d.next_event;
        self.condition = d.condition;
        self.command = d.command;
        self.speed = d.speed;
        self.held = d.held;
        self.spin_up_torque = d.spin_up_torque;
        self.fixed = None;
        Ok(())
    }
}

/// What evolves in time in a [`crate::RapierPlant`]: rapier's stored kinematics of the body
/// (velocities at the half step, see [`crate::QuadrotorBody::apply_rotor_forces`]), the body's
/// clock and last-step forces, the contact-detection switch, the crash time and the rotors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RapierDynamics {
    /// The body's clock, s.
    pub time: f64,
    /// Centre-of-mass position, world frame, m.
    pub position: [f64; 3],
    /// Attitude `[w, x, y, z]`, body → world, as rapier stores it.
    pub rotation: [f64; 4],
    /// rapier's stored linear velocity, world frame, m/s.
    pub linvel: [f64; 3],
    /// rapier's stored angular velocity, world frame, rad/s.
    pub angvel: [f64; 3],
    /// Rotor force of the last step, body frame, N.
    pub last_force_body: [f64; 3],
    /// Disturbance force of the last step, world frame, N.
    pub last_force_world: [f64; 3],
    /// Length of the last substep, s.
    pub last_dt: f64,
    /// True body rates minus rapier's stored ones, body frame, rad/s.
    pub half_kick_angular: [f64; 3],
    /// Whether the airframe colliders are enabled (ground within reach; true without ground).
    pub contact_detection: bool,
    /// Time of the first ground contact, s.
    pub crashed_at: Option<f64>,
    /// The rotors.
    pub rotors: RotorDynamics,
}

/// What evolves in time in a [`crate::OdePlant`]: the integrated rigid-body state, the clock,
/// the crash time and the rotors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OdeDynamics {
    /// The plant's clock, s.
    pub time: f64,
    /// Centre-of-mass position, world frame, m.
    pub position: [f64; 3],
    /// Centre-of-mass velocity, world frame, m/s.
    pub velocity: [f64; 3],
    /// Attitude `[w, x, y, z]`, body → world (normalised at the end of every step).
    pub quaternion: [f64; 4],
    /// Angular velocity, body frame, rad/s.
    pub body_rates: [f64; 3],
    /// Time of the first ground contact, s.
    pub crashed_at: Option<f64>,
    /// The rotors.
    pub rotors: RotorDynamics,
}

/// The state of a [`crate::SensorModel`]'s noise stream (ChaCha8): key, stream and position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseStream {
    /// The 256-bit key (from the seed).
    pub key: [u8; 32],
    /// Stream number.
    pub stream: u64,
    /// Position in the stream, 32-bit words, as (low, high) 64-bit halves.
    pub word_pos: [u64; 2],
}

impl crate::RapierPlant {
    /// The plant's dynamic state.
    pub fn dynamics(&self) -> RapierDynamics {
        let b = &self.body;
        let rb = self
            .world
            .bodies
            .get(b.handle)
            .expect("the plant's own body is never removed");
        let r = rb.rotation();
        let contact_detection = match self.ground {
            Some(g) => self
                .world
                .colliders
                .get(g.airframe[0])
                .is_some_and(|c| c.is_enabled()),
            None => true,
        };
        RapierDynamics {
            time: b.time,
            position: rb.translation().to_array(),
            rotation: [r.w, r.x, r.y, r.z],
            linvel: rb.linvel().to_array(),
            angvel: rb.angvel().to_array(),
            last_force_body: b.last_force_body.into(),
            last_force_world: b.last_force_world.into(),
            last_dt: b.last_dt,
            half_kick_angular: b.half_kick_angular.into(),
            contact_detection,
            crashed_at: self.crashed_at,
            rotors: b.rotors.dynamics(),
        }
    }

    /// A plant built from `config` and `initial` (validated, as [`Self::new`]) that continues
    /// from the dynamic state `d`, checked (see the module docs); no substep of the saved run was
    /// longer than `max_substep` (s).
    pub fn restore(
        config: &crate::PlantConfig,
        initial: &crate::InitialState,
        d: &RapierDynamics,
        max_substep: f64,
    ) -> Result<Self, PlantError> {
        use rapier3d_f64::prelude::{Rotation, Vector};
        let mut plant = Self::new(config, initial)?;
        check_clock(d.time, d.crashed_at)?;
        check_finite("state.position", &d.position)?;
        check_unit_quaternion("state.rotation", &d.rotation)?;
        check_finite("state.linvel", &d.linvel)?;
        check_finite("state.angvel", &d.angvel)?;
        check_finite("state.last_force_body", &d.last_force_body)?;
        check_finite("state.last_force_world", &d.last_force_world)?;
        check_finite("state.half_kick_angular", &d.half_kick_angular)?;
        if !(d.last_dt.is_finite() && d.last_dt >= 0.0 && d.last_dt <= max_substep) {
            return Err(invalid(
                "state.last_dt",
                d.last_dt,
                &format!("[0, {max_substep}] s"),
            ));
        }
        // The last substep is known here: events not yet applied must be later than its start.
        plant
            .body
            .rotors
            .restore_dynamics(&d.rotors, d.time, d.last_dt)?;
        let b = &mut plant.body;
        b.time = d.time;
        b.last_force_body = d.last_force_body.into();
        b.last_force_world = d.last_force_world.into();
        b.last_dt = d.last_dt;
        b.half_kick_angular = d.half_kick_angular.into();
        let rb = plant
            .world
            .bodies
            .get_mut(b.handle)
            .expect("a new plant holds its body");
        let [w, x, y, z] = d.rotation;
        // The stored bits as they are (no renormalisation), so the continuation is the same.
        let pose = rapier3d_f64::math::Pose::from_parts(
            Vector::from_array(d.position),
            Rotation::from_xyzw(x, y, z, w),
        );
        rb.set_position(pose, true);
        rb.set_linvel(Vector::from_array(d.linvel), true);
        rb.set_angvel(Vector::from_array(d.angvel), true);
        plant.crashed_at = d.crashed_at;
        if plant.ground.is_some() {
            plant.set_contact_detection(d.contact_detection);
        }
        Ok(plant)
    }
}

impl crate::OdePlant {
    /// The plant's dynamic state.
    pub fn dynamics(&self) -> OdeDynamics {
        let s = &self.state;
        OdeDynamics {
            time: self.time,
            position: s.p.into(),
            velocity: s.v.into(),
            quaternion: [s.q.w, s.q.i, s.q.j, s.q.k],
            body_rates: s.w.into(),
            crashed_at: self.crashed_at,
            rotors: self.rotors.dynamics(),
        }
    }

    /// A plant built from `config` and `initial` (validated, as [`Self::new`]) that continues
    /// from the dynamic state `d`, checked (see the module docs); no substep of the saved run was
    /// longer than `max_substep` (s).
    pub fn restore(
        config: &crate::PlantConfig,
        initial: &crate::InitialState,
        d: &OdeDynamics,
        max_substep: f64,
    ) -> Result<Self, PlantError> {
        let mut plant = Self::new(config, initial)?;
        check_clock(d.time, d.crashed_at)?;
        check_finite("state.position", &d.position)?;
        check_finite("state.velocity", &d.velocity)?;
        check_unit_quaternion("state.quaternion", &d.quaternion)?;
        check_finite("state.body_rates", &d.body_rates)?;
        plant
            .rotors
            .restore_dynamics(&d.rotors, d.time, max_substep)?;
        let [w, x, y, z] = d.quaternion;
        plant.state.p = d.position.into();
        plant.state.v = d.velocity.into();
        plant.state.q = nalgebra::Quaternion::new(w, x, y, z);
        plant.state.w = d.body_rates.into();
        plant.time = d.time;
        plant.crashed_at = d.crashed_at;
        Ok(plant)
    }
}

impl crate::SensorModel {
    /// Where the noise stream is.
    pub fn stream(&self) -> NoiseStream {
        let pos = self.rng.get_word_pos();
        NoiseStream {
            key: self.rng.get_seed(),
            stream: self.rng.get_stream(),
            word_pos: [pos as u64, (pos >> 64) as u64],
        }
    }

    /// A sensor model with the standard deviations of `noise` whose stream continues at
    /// `stream`; refused when the position is beyond the stream's 2^68 words.
    pub fn with_stream(
        noise: &crate::SensorNoise,
        stream: &NoiseStream,
    ) -> Result<Self, PlantError> {
        use rand::SeedableRng as _;
        let mut rng = rand_chacha::ChaCha8Rng::from_seed(stream.key);
        rng.set_stream(stream.stream);
        let pos = u128::from(stream.word_pos[0]) | (u128::from(stream.word_pos[1]) << 64);
        rng.set_word_pos(pos);
        if rng.get_word_pos() != pos {
            return Err(invalid(
                "state.noise.word_pos",
                pos,
                "0..2^68 (words of a ChaCha stream)",
            ));
        }
        let mut m = crate::SensorModel::new(noise, 0);
        m.rng = rng;
        Ok(m)
    }
}
