//! Vehicle files (`vehicles/*.toml`): one vehicle's physical parameters, its motors' time
//! constants and where the figures come from, read once and used by the controller's model and
//! the plant alike; and the mismatch factors that make a scenario's true vehicle from it.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::params::{check_closed, check_open, ParamError, VehicleParams};

/// Largest accepted motor time constant, s (a rotor that takes longer than this to respond is
/// not a flight actuator).
pub const MAX_MOTOR_TIME_CONSTANT: f64 = 10.0;

/// First-order motor response of the rotors, s (0 = ideal motors).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorTimeConstants {
    /// Time constant while the rotor speeds up, s.
    pub up: f64,
    /// Time constant while the rotor slows down, s.
    pub down: f64,
}

impl MotorTimeConstants {
    /// The one time constant a first-order model of both directions uses: the mean of up and
    /// down, s (the controller's motor model has a single τ).
    pub fn mean(&self) -> f64 {
        0.5 * (self.up + self.down)
    }

    /// Refuses negative, non-finite or implausibly long time constants, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_closed("motor.up", self.up, 0.0, MAX_MOTOR_TIME_CONSTANT)?;
        check_closed("motor.down", self.down, 0.0, MAX_MOTOR_TIME_CONSTANT)
    }
}

/// One vehicle file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleFile {
    /// Human-readable name of the vehicle.
    pub name: String,
    /// Where the figures come from (publication or identification report); required so that no
    /// vehicle file is without provenance.
    pub source: String,
    /// Physical parameters; every field is required in a vehicle file (no silent Table 1
    /// defaults for another vehicle).
    pub params: VehicleParamsStrict,
    /// Motor time constants, s.
    pub motor: MotorTimeConstants,
}

pub use crate::params::VehicleParamsStrict;

impl VehicleFile {
    /// Parses and validates a vehicle file's text; errors name the field (`params.mass`,
    /// `motor.up`, …).
    pub fn from_toml_str(text: &str) -> Result<Self, ParamError> {
        let v: VehicleFile = toml::from_str(text).map_err(|e| ParamError::Parse(e.to_string()))?;
        v.validate()?;
        Ok(v)
    }

    /// Reads, parses and validates a vehicle file; errors name the file.
    pub fn load(path: &Path) -> Result<Self, ParamError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ParamError::Parse(format!("{}: {e}", path.display())))?;
        Self::from_toml_str(&text).map_err(|e| match e {
            ParamError::Parse(m) => ParamError::Parse(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    /// Refuses out-of-range figures, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.vehicle()
            .validate()
            .map_err(|e| prefixed("params", e))?;
        self.motor.validate()
    }

    /// The vehicle's parameters.
    pub fn vehicle(&self) -> VehicleParams {
        self.params.into()
    }
}

/// A scenario's true vehicle relative to its vehicle file: each figure multiplied by its factor
/// (1 = as in the file).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mismatch {
    /// Factor on the mass.
    pub mass: f64,
    /// Factor on all three principal moments of inertia.
    pub inertia: f64,
    /// Factor on the thrust coefficient K_f.
    pub thrust_coefficient: f64,
    /// Factor on the drag coefficient K_m.
    pub drag_coefficient: f64,
    /// Factor on the rotor inertia J_R.
    pub rotor_inertia: f64,
    /// Factor on the motor time constants.
    pub motor_time_constant: f64,
}

impl Default for Mismatch {
    fn default() -> Self {
        Mismatch {
            mass: 1.0,
            inertia: 1.0,
            thrust_coefficient: 1.0,
            drag_coefficient: 1.0,
            rotor_inertia: 1.0,
            motor_time_constant: 1.0,
        }
    }
}

impl Mismatch {
    /// Refuses factors outside (0, 10), naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (field, v) in [
            ("mismatch.mass", self.mass),
            ("mismatch.inertia", self.inertia),
            ("mismatch.thrust_coefficient", self.thrust_coefficient),
            ("mismatch.drag_coefficient", self.drag_coefficient),
            ("mismatch.rotor_inertia", self.rotor_inertia),
            ("mismatch.motor_time_constant", self.motor_time_constant),
        ] {
            check_open(field, v, 0.0, 10.0)?;
        }
        Ok(())
    }

    /// The true vehicle: `params` with every figure multiplied by its factor.
    pub fn apply(&self, params: &VehicleParams) -> VehicleParams {
        VehicleParams {
            mass: params.mass * self.mass,
            inertia_x: params.inertia_x * self.inertia,
            inertia_y: params.inertia_y * self.inertia,
            inertia_z: params.inertia_z * self.inertia,
            thrust_coefficient: params.thrust_coefficient * self.thrust_coefficient,
            drag_coefficient: params.drag_coefficient * self.drag_coefficient,
            rotor_inertia: params.rotor_inertia * self.rotor_inertia,
            ..*params
        }
    }

    /// The true motors' time constants.
    pub fn apply_motor(&self, motor: &MotorTimeConstants) -> MotorTimeConstants {
        MotorTimeConstants {
            up: motor.up * self.motor_time_constant,
            down: motor.down * self.motor_time_constant,
        }
    }
}

/// Puts `prefix.` in front of the field an [`ParamError::OutOfRange`] names.
fn prefixed(prefix: &str, e: ParamError) -> ParamError {
    match e {
        ParamError::OutOfRange {
            field,
            value,
            allowed,
        } => ParamError::OutOfRange {
            field: format!("{prefix}.{field}"),
            value,
            allowed,
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const AR_DRONE: &str = r#"
name = "test"
source = "Table 1"
[params]
mass = 0.429
arm_length = 0.1785
rotor_inertia = 2.03e-5
inertia_x = 2.24e-3
inertia_y = 2.98e-3
inertia_z = 4.80e-3
thrust_coefficient = 8.05e-6
drag_coefficient = 2.42e-7
omega_max = 1047.2
gravity = 9.81
[motor]
up = 0.02
down = 0.03
"#;

    #[test]
    fn reads_table1_and_refuses_bad_fields_by_name() {
        let v = VehicleFile::from_toml_str(AR_DRONE).unwrap();
        assert_eq!(v.vehicle(), VehicleParams::AR_DRONE_2);
        assert_eq!(v.motor.mean(), 0.025);
        let e =
            VehicleFile::from_toml_str(&AR_DRONE.replace("mass = 0.429", "mass = -1")).unwrap_err();
        assert!(e.to_string().contains("`params.mass`"), "{e}");
        let e =
            VehicleFile::from_toml_str(&AR_DRONE.replace("up = 0.02", "up = 20.0")).unwrap_err();
        assert!(e.to_string().contains("`motor.up`"), "{e}");
        // A missing field is an error, not a silent Table 1 value.
        let e = VehicleFile::from_toml_str(&AR_DRONE.replace("gravity = 9.81\n", "")).unwrap_err();
        assert!(e.to_string().contains("gravity"), "{e}");
        let e = VehicleFile::from_toml_str(&AR_DRONE.replace("source = \"Table 1\"\n", ""))
            .unwrap_err();
        assert!(e.to_string().contains("source"), "{e}");
    }

    #[test]
    fn mismatch_scales_the_named_figures_only() {
        let m = Mismatch {
            mass: 1.1,
            inertia: 1.2,
            ..Mismatch::default()
        };
        m.validate().unwrap();
        let p = VehicleParams::AR_DRONE_2;
        let t = m.apply(&p);
        assert_eq!(t.mass, 0.429 * 1.1);
        assert_eq!(t.inertia_z, 4.80e-3 * 1.2);
        assert_eq!(t.thrust_coefficient, p.thrust_coefficient);
        assert_eq!(Mismatch::default().apply(&p), p);
        let e = Mismatch {
            mass: 0.0,
            ..Mismatch::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("mismatch.mass"), "{e}");
    }
}
