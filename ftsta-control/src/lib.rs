#![doc = include_str!("method.md")]
#![warn(missing_docs)]
#![doc = include_str!("../../docs/workspace.md")]

pub mod actuator;
pub mod allocation;
pub mod angle;
pub mod controller;
pub mod estimator;
pub mod geometry;
pub mod observer;
pub mod params;
pub mod position;
pub mod relaxed_hover;
pub mod sliding;
pub mod supervisor;
pub mod two_rotor;

pub use actuator::{ActuatorConfig, ActuatorState};
pub use allocation::{Allocation, AllocationMode, Allocator};
pub use angle::wrap_to_pi;
pub use controller::{
    ControllerConfig, ControllerInputs, ControllerOutputs, ControllerState, FlightController,
    Gains, InputError, Measurements, Reference,
};
pub use estimator::{EstimatorConfig, EstimatorState};
pub use geometry::{Rotor, RotorGeometry, Spin};
pub use observer::{FilterConfig, FilterState};
pub use params::{ParamError, VehicleParams};
pub use position::{HorizontalReference, OuterLoop, PositionGains};
pub use relaxed_hover::{equilibrium, Equilibrium, RelaxedHoverConfig};
pub use sliding::{ChannelGains, SwitchingLaw};
pub use supervisor::{FlightMode, LossEntry, Supervisor, SupervisorConfig, SupervisorState};

/// The method as implemented, with the resolutions of the paper's inconsistencies (this crate's
/// front page; the FMU's documentation embeds it).
pub const METHOD: &str = include_str!("method.md");
