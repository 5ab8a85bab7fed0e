#![doc = include_str!("method.md")]
#![warn(missing_docs)]
#![doc = include_str!("../../docs/workspace.md")]

pub mod actuator;
// Vehicle parameters, rotor geometry and attitude conversions live in the model crate the plant
// shares; re-exported so the controller's users need not name it.
pub use quadrotor_model::{attitude, geometry, params, vehicle_file};
pub use quadrotor_model::{
    euler_from_quaternion, quaternion_from_euler, Mismatch, MotorTimeConstants, VehicleFile,
};
pub mod allocation;
pub mod angle;
pub mod controller;
pub mod detector;
pub mod estimator;
pub mod observer;
pub mod position;
pub mod relaxed_hover;
pub mod signals;
pub mod sliding;
pub mod supervisor;
pub mod tuning;
pub mod two_rotor;

pub use actuator::{ActuatorConfig, ActuatorState};
pub use allocation::{Allocation, AllocationMode, Allocator};
pub use angle::wrap_to_pi;
pub use controller::{
    ControllerConfig, ControllerInputs, ControllerOutputs, ControllerState, FlightController,
    Gains, InputError, Measurements, Reference,
};
pub use detector::{DetectorConfig, DetectorState};
pub use estimator::{EstimatorConfig, EstimatorState};
pub use geometry::{Rotor, RotorGeometry, Spin};
pub use observer::{FilterConfig, FilterState};
pub use params::{ParamError, VehicleParams};
pub use position::{HorizontalReference, OuterLoop, PositionGains};
pub use relaxed_hover::{equilibrium, Equilibrium, RelaxedHoverConfig};
pub use sliding::{ChannelGains, SwitchingLaw};
pub use supervisor::{FlightMode, LossEntry, Supervisor, SupervisorConfig, SupervisorState};
pub use tuning::{DerivedSettings, NoiseFigures};

/// The method as implemented, with the resolutions of the paper's inconsistencies (this crate's
/// front page; the FMU's documentation embeds it).
pub const METHOD: &str = include_str!("method.md");
