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
    /// Rows in this folder's runs.csv, written for a shard so an interrupted or truncated
    /// shard is recognised (`None` for a whole campaign).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard_runs: Option<usize>,
    /// [`RowsChecksum`] of this folder's runs.csv (every byte, header included), written for a
    /// shard.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rows_checksum: Option<String>,
}

/// FNV-1a (64 bit) over the bytes of a runs.csv, fed as it is written: it tells a shard whose
/// rows were cut short or replaced from the one its campaign.json describes (a check against
/// accidents, not a security measure).
#[derive(Debug, Clone, Copy)]
pub struct RowsChecksum(u64);

impl Default for RowsChecksum {
    fn default() -> Self {
        RowsChecksum(0xcbf2_9ce4_8422_2325)
    }
}

impl RowsChecksum {
    /// Adds `bytes` to the sum.
    pub fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The sum as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// The shard `K/N` a manifest names (`None` for a whole campaign).
pub fn shard_of(m: &Manifest) -> Option<super::Shard> {
    m.shard.as_deref().and_then(|s| s.parse().ok())
}

/// Reads a folder's campaign.json and, for a shard, checks its runs.csv against it: the row
/// count and checksum it recorded, the number of runs shard K/N of the campaign has, and that
/// every row is one of the shard's runs. The error names the folder, the shard and the reason.
pub fn verify_folder(dir: &Path) -> Result<Manifest, CampaignError> {
    let m = read_manifest(dir)?;
    let Some(label) = m.shard.clone() else {
        return Ok(m);
    };
    let bad = |why: String| {
        CampaignError(format!(
            "`{}` (shard {label}) is incomplete: {why}",
            dir.display()
        ))
    };
    let shard: super::Shard = label
        .parse()
        .map_err(|e: String| bad(format!("campaign.json: {e}")))?;
    let (Some(recorded_runs), Some(recorded_sum)) = (m.shard_runs, m.rows_checksum.as_deref())
    else {
        return Err(bad(
            "campaign.json records no row count or checksum (written by an older rapier-plant, or the shard did not finish)".into(),
        ));
    };
    let path = dir.join("runs.csv");
    let bytes = std::fs::read(&path).map_err(|e| bad(format!("{}: {e}", path.display())))?;
    let mut sum = RowsChecksum::default();
    sum.update(&bytes);
    let text = String::from_utf8_lossy(&bytes);
    let rows: Vec<&str> = text.lines().skip(1).collect();
    let expected = m
        .total_runs
        .saturating_sub(shard.index - 1)
        .div_ceil(shard.count);
    if rows.len() != recorded_runs {
        return Err(bad(format!(
            "runs.csv holds {} rows, campaign.json records {recorded_runs}",
            rows.len()
        )));
    }
    if sum.hex() != recorded_sum {
        return Err(bad(format!(
            "runs.csv has checksum {}, campaign.json records {recorded_sum} (the rows changed after the shard finished)",
            sum.hex()
        )));
    }
    if recorded_runs != expected {
        return Err(bad(format!(
            "{recorded_runs} rows, shard {label} of {} runs has {expected}",
            m.total_runs
        )));
    }
    for (n, line) in rows.iter().enumerate() {
        let run: Option<usize> = line.split(',').next().and_then(|s| s.parse().ok());
        match run {
            Some(i) if i < m.total_runs && i % shard.count == shard.index - 1 => {}
            _ => {
                return Err(bad(format!(
                    "runs.csv line {}: not a run of shard {label}",
                    n + 2
                )))
            }
        }
    }
    Ok(m)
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
