//! The co-simulation host around `FtStaController.fmu`: FMU import ([`fmu`]), the master loop
//! ([`cosim`]) around a plant of [`quadrotor_plant`], scenarios, metrics, outputs, plots,
//! benchmarks and fault campaigns. The command line is `rapier-plant`.
#![doc = include_str!("../../docs/workspace.md")]

pub mod cosim;
pub mod files;
pub mod fmu;
pub mod metrics;
pub mod output;
pub mod paths;
pub mod plot;
pub mod realistic;
pub mod scenario;
pub mod ssp;

// Speed and scale: benchmarks, fault campaigns and their envelope report.
pub mod bench;
pub mod campaign;
pub mod detection;
pub mod slurm;
pub mod total_loss;
