//! Helpers shared by the plant FMU's tests: its variables by name, as an importer sees them.
#![allow(dead_code)]

use fmi2_export::{variables, Model};
use fmu_plant::QuadrotorPlantModel;

/// The model under test.
pub type M = QuadrotorPlantModel;

/// The table row `name`; panics naming it if there is none.
pub fn row(name: &str) -> &'static fmi2_export::Variable<M> {
    variables::find(M::variables(), name).unwrap_or_else(|| panic!("no variable {name}"))
}

/// Sets `name` (integers truncated, booleans nonzero); panics if it cannot be set.
pub fn set(m: &mut M, name: &str, v: f64) {
    assert!(row(name).value.set_number(m, v), "{name} is not settable");
}

/// Reads `name` as a number.
pub fn get(m: &M, name: &str) -> f64 {
    row(name).value.get_number(m)
}

/// The measured outputs and the true effectiveness, in table order.
pub const OUTPUTS: [&str; 20] = [
    "x",
    "y",
    "z",
    "vx",
    "vy",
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
    "k_true[1]",
    "k_true[2]",
    "k_true[3]",
    "k_true[4]",
];
