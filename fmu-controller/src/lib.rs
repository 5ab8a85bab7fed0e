#![doc = include_str!("method.md")]
#![warn(missing_docs)]

pub mod allocation;
pub mod controller;
pub mod estimator;
pub mod fmi2;
pub mod geometry;
pub mod model;
pub mod params;
pub mod sliding;

pub use allocation::{Allocation, AllocationMode, Allocator};
pub use controller::{
    ControllerConfig, ControllerInputs, ControllerOutputs, ControllerState, FlightController,
    Gains, InputError, Measurements, Reference,
};
pub use estimator::{EstimatorConfig, EstimatorState};
pub use geometry::{Rotor, RotorGeometry, Spin};
pub use params::{ParamError, VehicleParams};
pub use sliding::{ChannelGains, SwitchingLaw};
