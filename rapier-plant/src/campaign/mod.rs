//! Fault campaigns, one engine for every kind: a campaign file's `kind` ([`kind`]) is `sweep`
//! (the default: rotor × loss level × fault kind × fault time × allocation mode, optionally ×
//! model mismatch × sensor noise × gains × motor lag × vehicle file × motor factor × profile, on a
//! base scenario; [`spec`], [`run`],
//! [`rows`]), `total-loss` (a rotor lost completely; [`total_loss`]) or `detection` (the thrust-
//! fault detector's detection times and false alarms; [`detection`]). Every kind is run in
//! parallel by one loop (`rapier-plant sweep`, or the aliases `total-loss` and `detection`),
//! sharded for job arrays (`--shard K/N`) and joined again (`rapier-plant merge`).
//!
//! Determinism: run `i` depends only on the campaign and `i` (its noise seed is derived from
//! the campaign seed and `i`), every run has its own plant and FMU instance, and rows are
//! written in run-index order, so the output is the same byte for byte whatever the thread
//! count or sharding. Memory stays flat: runs are taken in index order ([`rayon`]'s
//! `par_bridge`), each run is measured while it streams ([`cosim::run_streaming`]) and only
//! its row is kept, until it can be written in order.
//!
//! One FMU is unpacked and loaded once per process ([`Fmu`]); threads share it and each run
//! instantiates its own slave.
//!
//! Output folder: `runs.csv` (one row per run), `campaign.json` (what the rows are, so shards
//! can be checked and merged), and for a complete campaign the kind's report ([`report`]:
//! `envelope.md` and the heat maps `heatmap-<kind>-alloc<mode>[-<variant>].png` of a sweep,
//! `envelope.md` of a total-loss campaign, `detection.md` of a detection campaign).
//!
//! Modules: [`kind`] (the file of any kind), [`spec`] (a sweep's file and runs), [`rows`] (a
//! sweep's CSV row), [`run`] (one sweep run, measured while it streams), [`total_loss`] and
//! [`detection`] (those kinds' files, runs and rows; what the two share in `common`),
//! [`sweep`] (all runs in parallel, shards), [`vehicles`] (a sweep's vehicle axes),
//! [`manifest`] (`campaign.json`), [`merge`] (shards joined), [`report`] (the reports).

mod common;
pub mod detection;
pub mod kind;
pub mod manifest;
pub mod merge;
pub mod report;
pub mod rows;
pub mod run;
pub mod spec;
pub mod sweep;
pub mod total_loss;
pub mod vehicles;

pub use kind::{Campaign, Kind, KindName};
pub use manifest::Manifest;
pub use merge::merge;
pub use rows::{
    csv_line, for_each_row, read_rows, RunOutcome, RunRow, CSV_HEADER, CSV_HEADER_VEHICLES,
};
pub use run::run_one;
pub use spec::{CampaignFile, FaultSweep, Levels, MonteCarlo, RunParams, SweepSpec, Tolerance};
pub use sweep::{peak_resident_kib, sweep, Shard, SweepSummary};

/// A campaign that cannot be run or merged; the message names the field or file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct CampaignError(pub String);

fn err<T>(msg: impl Into<String>) -> Result<T, CampaignError> {
    Err(CampaignError(msg.into()))
}
