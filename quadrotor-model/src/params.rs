//! Vehicle parameters (Table 1 of the paper), their validation and TOML loading.

use serde::{Deserialize, Serialize};

/// A parameter value outside its allowed range, or a parameter file that cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// A numeric field is out of range; the message names the field, the value and the range.
    #[error("parameter `{field}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        /// Dotted name of the offending field.
        field: String,
        /// The value that was given.
        value: f64,
        /// Human-readable allowed range, e.g. "(0, inf)".
        allowed: String,
    },
    /// The TOML text could not be parsed into parameters.
    #[error("cannot read parameters: {0}")]
    Parse(String),
}

/// Checks `lo < value < hi` (open interval; `hi` may be infinite) and names the field otherwise.
pub fn check_open(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    within(field, value, value > lo && value < hi, || {
        format!("({lo}, {hi})")
    })
}

/// Checks `lo <= value <= hi` (closed interval) and names the field otherwise.
pub fn check_closed(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    within(field, value, value >= lo && value <= hi, || {
        format!("[{lo}, {hi}]")
    })
}

/// `Ok` for a finite `value` `inside` its range, else the error naming `field` and the
/// `allowed` range.
fn within(
    field: &str,
    value: f64,
    inside: bool,
    allowed: impl FnOnce() -> String,
) -> Result<(), ParamError> {
    if value.is_finite() && inside {
        Ok(())
    } else {
        Err(ParamError::OutOfRange {
            field: field.to_string(),
            value,
            allowed: allowed(),
        })
    }
}

/// Declares [`VehicleParams`] (every field defaulting to Table 1) and
/// [`VehicleParamsStrict`] (every field required) from one list of fields, all `f64`.
macro_rules! vehicle_params {
    ($($(#[$doc:meta])* $field:ident,)*) => {
        /// Physical parameters of the quadrotor, SI units. Defaults are Table 1 (Parrot
        /// AR.Drone 2.0, indoor hull) with standard gravity.
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct VehicleParams {
            $($(#[$doc])* pub $field: f64,)*
        }

        /// [`VehicleParams`] with every field required (a vehicle file must state all of
        /// them).
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct VehicleParamsStrict {
            $($(#[$doc])* pub $field: f64,)*
        }

        impl VehicleParams {
            /// Every figure with its field's name, in declaration order (the controller FMU's
            /// parameters of the vehicle go by these names).
            pub fn named_values(&self) -> [(&'static str, f64); { [$(stringify!($field)),*].len() }] {
                [$((stringify!($field), self.$field)),*]
            }
        }

        impl From<VehicleParamsStrict> for VehicleParams {
            fn from(p: VehicleParamsStrict) -> Self {
                VehicleParams { $($field: p.$field,)* }
            }
        }
    };
}

vehicle_params! {
    /// Total mass m, kg.
    mass,
    /// Distance l from the centre of mass to each rotor axis, m.
    arm_length,
    /// Moment of inertia J_R of one rotor (motor + propeller) about its spin axis, kg·m².
    rotor_inertia,
    /// Principal moment of inertia I_x about body x, kg·m².
    inertia_x,
    /// Principal moment of inertia I_y about body y, kg·m².
    inertia_y,
    /// Principal moment of inertia I_z about body z, kg·m².
    inertia_z,
    /// Thrust coefficient K_f of eq. (4): thrust = K_f·ω², N/(rad/s)².
    thrust_coefficient,
    /// Drag-torque coefficient K_m of eq. (5): reaction torque = K_m·ω², N·m/(rad/s)².
    drag_coefficient,
    /// Maximum rotor speed Ω_max, rad/s.
    omega_max,
    /// Gravitational acceleration g, m/s² (world z up, gravity along −z).
    gravity,
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self::AR_DRONE_2
    }
}

impl VehicleParams {
    /// Table 1 of the paper.
    pub const AR_DRONE_2: VehicleParams = VehicleParams {
        mass: 0.429,
        arm_length: 0.1785,
        rotor_inertia: 2.03e-5,
        inertia_x: 2.24e-3,
        inertia_y: 2.98e-3,
        inertia_z: 4.80e-3,
        thrust_coefficient: 8.05e-6,
        drag_coefficient: 2.42e-7,
        omega_max: 1047.2,
        gravity: 9.81,
    };

    /// Refuses non-positive or non-finite values, naming the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        let inf = f64::INFINITY;
        check_open("mass", self.mass, 0.0, inf)?;
        check_open("arm_length", self.arm_length, 0.0, inf)?;
        check_closed("rotor_inertia", self.rotor_inertia, 0.0, inf)?;
        check_open("inertia_x", self.inertia_x, 0.0, inf)?;
        check_open("inertia_y", self.inertia_y, 0.0, inf)?;
        check_open("inertia_z", self.inertia_z, 0.0, inf)?;
        check_open("thrust_coefficient", self.thrust_coefficient, 0.0, inf)?;
        check_open("drag_coefficient", self.drag_coefficient, 0.0, inf)?;
        check_open("omega_max", self.omega_max, 0.0, inf)?;
        check_open("gravity", self.gravity, 0.0, inf)?;
        Ok(())
    }

    /// Reads parameters from TOML (missing fields take Table 1 values, unknown fields are
    /// refused) and validates them.
    pub fn from_toml_str(text: &str) -> Result<Self, ParamError> {
        let p: VehicleParams =
            toml::from_str(text).map_err(|e| ParamError::Parse(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// Rotor speed squared at which the four healthy rotors together carry the weight, (rad/s)².
    pub fn hover_speed_squared(&self) -> f64 {
        self.mass * self.gravity / (4.0 * self.thrust_coefficient)
    }

    /// Maximum total thrust over weight with all rotors healthy.
    pub fn thrust_to_weight(&self) -> f64 {
        4.0 * self.thrust_coefficient * self.omega_max * self.omega_max / (self.mass * self.gravity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_is_valid_and_hover_speed_matches_hand_calculation() {
        let p = VehicleParams::default();
        p.validate().unwrap();
        // sqrt(0.429·9.81 / (4·8.05e-6)) = 361.52 rad/s, by hand; 0.01 rad/s is rounding.
        assert!((p.hover_speed_squared().sqrt() - 361.52).abs() < 0.01);
        // 4·8.05e-6·1047.2² / (0.429·9.81) = 8.391.
        assert!((p.thrust_to_weight() - 8.391).abs() < 1e-3);
    }

    #[test]
    fn bad_values_name_the_field() {
        for (field, mutate) in [
            (
                "mass",
                (|p: &mut VehicleParams| p.mass = -1.0) as fn(&mut VehicleParams),
            ),
            ("inertia_y", |p| p.inertia_y = 0.0),
            ("thrust_coefficient", |p| p.thrust_coefficient = f64::NAN),
            ("omega_max", |p| p.omega_max = f64::INFINITY),
            ("arm_length", |p| p.arm_length = 0.0),
        ] {
            let mut p = VehicleParams::default();
            mutate(&mut p);
            let msg = p.validate().unwrap_err().to_string();
            assert!(msg.contains(&format!("`{field}`")), "{msg}");
            assert!(msg.contains("allowed"), "{msg}");
        }
    }

    #[test]
    fn toml_loading_defaults_and_refusals() {
        let p = VehicleParams::from_toml_str("mass = 0.5\n").unwrap();
        assert_eq!(p.mass, 0.5);
        assert_eq!(p.inertia_z, VehicleParams::AR_DRONE_2.inertia_z);
        let e = VehicleParams::from_toml_str("mass = 0.5\nmas = 1\n").unwrap_err();
        assert!(e.to_string().contains("mas"), "{e}");
        let e = VehicleParams::from_toml_str("omega_max = -3.0\n").unwrap_err();
        assert!(e.to_string().contains("omega_max"), "{e}");
    }
}
