//! Fault-tolerant super-twisting sliding-mode controller with control allocation for a
//! quadrotor (Karahan, Inal, Kasnakoglu), as a plain Rust library.
//!
//! (The full statement of the method and the resolution of the paper's inconsistencies is
//! below, in "The method as implemented".)

pub mod allocation;
pub mod controller;
pub mod estimator;
pub mod geometry;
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
