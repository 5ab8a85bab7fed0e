//! What the controller and the plant share about a quadrotor: its physical parameters
//! ([`VehicleParams`], Table 1 by default), the rotor geometry from which both the mixer B of
//! eq. (6)/(33) and the plant's force points are derived ([`RotorGeometry`]), the one pair of
//! attitude conversions ([`attitude`]), the shared error type ([`ParamError`]) and vehicle files
//! ([`VehicleFile`], `vehicles/*.toml`).
//!
//! Frames: world z up (gravity along −z); body x forward, y left, z up along the rotor axes;
//! attitude as the ZYX Euler angles of eq. (1), R = Rz(ψ)·Ry(θ)·Rx(φ) body → world.
#![warn(missing_docs)]

pub mod attitude;
pub mod geometry;
pub mod params;
pub mod vehicle_file;

pub use attitude::{euler_from_quaternion, quaternion_from_euler};
pub use geometry::{Rotor, RotorGeometry, Spin};
pub use params::{ParamError, VehicleParams};
pub use vehicle_file::{Mismatch, MotorTimeConstants, VehicleFile, VehicleParamsStrict};
