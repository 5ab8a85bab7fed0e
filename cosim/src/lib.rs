//! The simulation library of the quadrotor closed loop: scenario files ([`scenario`]) with their
//! reference signals, the host's variable contract with the controller FMU ([`contract`]), the
//! built-in co-simulation master around a plant of `quadrotor_plant` ([`master`], re-exported at
//! the root), and SSP archives ([`ssp`]: read, write, the two masters). The controller is met
//! only through its FMU's variables.

pub mod contract;
pub mod files;
pub mod master;
pub mod paths;
pub mod scenario;
pub mod ssp;

pub use master::*;
