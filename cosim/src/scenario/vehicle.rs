//! A scenario's `vehicle = "vehicles/x.toml"`: the one file the controller's model parameters
//! and the plant's true vehicle both come from, with `[true_vehicle]` factors for the mismatch
//! between the two.
//!
//! Resolution writes the vehicle into the scenario as if it had been typed there, so every
//! consumer (run, campaigns, bench, SSP) reads `parameters` and `plant` as before:
//! - the controller's FMU parameters `mass`, `arm_length`, `rotor_inertia`, `inertia_x/y/z`,
//!   `thrust_coefficient`, `drag_coefficient`, `omega_max`, `gravity` take the file's figures;
//! - `plant.params` is the file's vehicle with each figure times its `[true_vehicle]` factor;
//! - without a `[plant.motor]` table the plant's motors are first-order with the file's up/down
//!   time constants times `true_vehicle.motor_time_constant`, and the controller's
//!   `estimator.motor_time_constant` is the file's mean of up and down (its one motor model);
//!   a `[plant.motor]` table (e.g. `kind = "ideal"`) keeps the plant's motors and leaves the
//!   controller's motor model to `[parameters]`.
//!
//! A parameter given in `[parameters]` wins over the file's figure (an experiment that changes
//! one figure of the model only). `plant.params` next to `vehicle` is refused: the true vehicle
//! is the file's times the factors, never a second typed copy.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use quadrotor_model::{Mismatch, ParamError, VehicleFile, VehicleParams};
use quadrotor_plant::MotorModel;

use crate::contract::StartValue;

/// Significant decimal digits the true vehicle's figures are rounded to (see [`decimal_round`]).
const TRUE_VEHICLE_DIGITS: usize = 15;

/// `x` rounded to 15 significant decimal digits. The file's figures and the factors are short
/// decimals, and so is their exact product (0.429 × 1.1 = 0.4719); the binary product differs
/// from the double nearest that decimal by an ulp or so (0.47190000000000004). Rounding to 15
/// digits — fewer than the 15.95 a double holds, more than any figure in a vehicle file has —
/// gives the double a person typing the decimal product would get, so a mismatch written as a
/// factor flies bit for bit as the same figure typed in full.
fn decimal_round(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{x:.prec$e}", prec = TRUE_VEHICLE_DIGITS - 1)
        .parse()
        .unwrap_or(x)
}

/// The true vehicle: the file's figures times the factors, as decimals (see [`decimal_round`]).
pub fn true_vehicle(file: &VehicleParams, mismatch: &Mismatch) -> VehicleParams {
    let p = mismatch.apply(file);
    VehicleParams {
        mass: decimal_round(p.mass),
        arm_length: decimal_round(p.arm_length),
        rotor_inertia: decimal_round(p.rotor_inertia),
        inertia_x: decimal_round(p.inertia_x),
        inertia_y: decimal_round(p.inertia_y),
        inertia_z: decimal_round(p.inertia_z),
        thrust_coefficient: decimal_round(p.thrust_coefficient),
        drag_coefficient: decimal_round(p.drag_coefficient),
        omega_max: decimal_round(p.omega_max),
        gravity: decimal_round(p.gravity),
    }
}

/// The vehicle file a scenario names: `name` relative to the scenario's folder, else to the
/// nearest folder above it that has it (so `vehicle = "vehicles/f450.toml"` reads the same from
/// `scenarios/` and from a campaign's copy one level deeper). Returns the candidates tried when
/// none exists.
pub fn locate(name: &str, scenario_dir: &Path) -> Result<PathBuf, Vec<PathBuf>> {
    let given = Path::new(name);
    if given.is_absolute() {
        return if given.is_file() {
            Ok(given.to_path_buf())
        } else {
            Err(vec![given.to_path_buf()])
        };
    }
    let mut tried = Vec::new();
    let start = if scenario_dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        scenario_dir
    };
    let start = start.canonicalize().unwrap_or_else(|_| start.to_path_buf());
    for dir in start.ancestors() {
        let candidate = dir.join(given);
        if candidate.is_file() {
            return Ok(candidate);
        }
        tried.push(candidate);
    }
    Err(tried)
}

/// The controller's FMU parameters a vehicle sets, by name, as the vehicle file states them
/// (the FMU names them as [`VehicleParams`] names its fields).
pub fn model_parameters(p: &VehicleParams) -> [(&'static str, f64); 10] {
    p.named_values()
}

/// What a resolution changes, written into the scenario by the caller.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    /// The plant's true vehicle.
    pub plant_params: VehicleParams,
    /// The plant's motors, when the scenario has no `[plant.motor]` of its own.
    pub plant_motor: Option<MotorModel>,
}

/// Applies `vehicle` with `mismatch` to a scenario's `parameters` (filling only the names not
/// given) and returns the plant's side. `motor_written`: whether the scenario has a
/// `[plant.motor]` table. Errors: (field, message).
pub fn resolve(
    vehicle: &VehicleFile,
    mismatch: &Mismatch,
    motor_written: bool,
    parameters: &mut BTreeMap<String, StartValue>,
) -> Result<Resolved, (String, String)> {
    mismatch.validate().map_err(|e| {
        let text = e.to_string().replace("mismatch.", "true_vehicle.");
        let field = match &e {
            ParamError::OutOfRange { field, .. } => field.replace("mismatch.", "true_vehicle."),
            _ => "true_vehicle".to_string(),
        };
        (field, text)
    })?;
    let model = vehicle.vehicle();
    for (name, value) in model_parameters(&model) {
        parameters
            .entry(name.to_string())
            .or_insert(StartValue::Real(value));
    }
    let plant_motor = if motor_written {
        None
    } else {
        parameters
            .entry("estimator.motor_time_constant".to_string())
            .or_insert(StartValue::Real(vehicle.motor.mean()));
        let m = mismatch.apply_motor(&vehicle.motor);
        let (up, down) = (decimal_round(m.up), decimal_round(m.down));
        Some(match (up > 0.0, down > 0.0) {
            (false, false) => MotorModel::Ideal,
            (true, true) => MotorModel::FirstOrder {
                time_constant: up,
                time_constant_down: (down != up).then_some(down),
                slew_limit: None,
            },
            _ => {
                return Err((
                    "vehicle".to_string(),
                    format!(
                        "motor time constants up = {up} s, down = {down} s: a first-order \
                         motor needs both > 0 (both 0 = ideal motors)"
                    ),
                ))
            }
        })
    };
    Ok(Resolved {
        plant_params: true_vehicle(&model, mismatch),
        plant_motor,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimal_products_come_out_as_typed() {
        // The binary products are an ulp off the typed decimals; rounded, they are the typed
        // doubles exactly (compared bit for bit: the point is byte-identical runs).
        assert_ne!(0.429 * 1.1, 0.4719);
        assert_eq!(decimal_round(0.429 * 1.1).to_bits(), 0.4719f64.to_bits());
        assert_eq!(decimal_round(0.0122 * 1.1).to_bits(), 0.01342f64.to_bits());
        assert_eq!(decimal_round(0.0224 * 1.1).to_bits(), 0.02464f64.to_bits());
        // A figure already short stays itself.
        for x in [8.05e-6, 2.42e-7, 1047.2, 9.81, 6e-5] {
            assert_eq!(decimal_round(x).to_bits(), f64::to_bits(x));
        }
    }
}
