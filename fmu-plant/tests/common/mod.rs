//! Helpers shared by the plant FMU's tests: its variables by name, as an importer sees them.
#![allow(dead_code)]

use fmi2_export::{variables, Causality, Model, VarType};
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

/// The Real outputs (the measured states and the true effectiveness), in table order.
pub fn outputs() -> [&'static str; 20] {
    variables::names(M::variables(), Causality::Output, &[VarType::Real])
        .try_into()
        .unwrap_or_else(|n: Vec<_>| panic!("{} Real outputs, the tests expect 20", n.len()))
}
