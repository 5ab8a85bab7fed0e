//! `campaign.json`: what a folder of rows holds.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{CampaignError, Tolerance};
use cosim::files::write_atomic;
use quadrotor_plant::envelope::Limits;

/// `campaign.json`: what a folder of rows holds, for merging and for the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Campaign name.
    pub name: String,
    /// Campaign description.
    pub description: Option<String>,
    /// Fingerprint of the definition; shards of one campaign share it.
    pub definition_hash: String,
    /// Runs in the whole campaign.
    pub total_runs: usize,
    /// `K/N` for a shard, `None` for a whole campaign.
    pub shard: Option<String>,
    /// Plant used.
    pub plant: String,
    /// Simulated time per run, s.
    pub duration: f64,
    /// Communication step, s.
    pub step: f64,
    /// Transient after the fault excluded from the errors, s.
    pub transient: f64,
    /// "Tracking kept" tolerances.
    pub tolerance: Tolerance,
    /// The references z, φ, θ, ψ, in words.
    pub references: Vec<String>,
    /// Number of sensor-noise variants.
    pub noise_variants: usize,
    /// Parameter-override variants.
    pub gains_variants: Vec<BTreeMap<String, f64>>,
    /// The Monte Carlo settings, for a Monte Carlo campaign.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub monte_carlo: Option<super::spec::MonteCarlo>,
    /// The physical limits of the scenario (see [`envelope::limits`]).
    pub limits: Limits,
}

pub(crate) fn write_manifest(out: &Path, m: &Manifest) -> Result<(), CampaignError> {
    let mut text = serde_json::to_string_pretty(m)
        .map_err(|e| CampaignError(format!("campaign.json: {e}")))?;
    text.push('\n');
    write_atomic(&out.join("campaign.json"), text.as_bytes())
        .map_err(|e| CampaignError(e.to_string()))
}

pub(crate) fn read_manifest(dir: &Path) -> Result<Manifest, CampaignError> {
    let path = dir.join("campaign.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        CampaignError(format!(
            "{}: {e} (is `{}` the output of `rapier-plant sweep`?)",
            path.display(),
            dir.display()
        ))
    })?;
    serde_json::from_str(&text).map_err(|e| CampaignError(format!("{}: {e}", path.display())))
}
