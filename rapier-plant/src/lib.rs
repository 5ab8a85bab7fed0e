//! The command line's library: metrics of a run, result folders and plots, the paper's
//! realistic-vehicle report, benchmarks and fault campaigns, over the simulation library
//! [`cosim`] (scenarios, the master, SSP) and FMU import [`fmi_import`]. The command line is
//! `rapier-plant`.
#![doc = include_str!("../../docs/workspace.md")]

pub mod metrics;
pub mod output;
pub mod plot;
pub mod realistic;

// Speed and scale: benchmarks, fault campaigns and their envelope report.
pub mod bench;
pub mod campaign;
pub mod slurm;
