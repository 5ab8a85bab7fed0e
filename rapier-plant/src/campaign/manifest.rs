//! `campaign.json`: what a folder of rows holds.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::detection::DetectionFile;
use super::spec::SweepDetails;
use super::total_loss::TotalLossFile;
use super::CampaignError;
use cosim::files::write_atomic;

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
    /// What the kind's report needs.
    #[serde(flatten)]
    pub details: Details,
    /// Rows in this folder's runs.csv, written for a shard so an interrupted or truncated
    /// shard is recognised (`None` for a whole campaign).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard_runs: Option<usize>,
    /// [`RowsChecksum`] of this folder's runs.csv (every byte, header included), written for a
    /// shard.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rows_checksum: Option<String>,
}

/// The part of `campaign.json` that depends on the campaign's kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Details {
    /// A sweep: the settings its envelope report states.
    Sweep(SweepDetails),
    /// A total-loss campaign: its file as written.
    TotalLoss {
        /// The campaign file.
        total_loss: TotalLossFile,
    },
    /// A detection campaign: its file as written.
    Detection {
        /// The campaign file.
        detection: DetectionFile,
    },
}

impl Details {
    /// Whether the rows of runs.csv start with their run index (only a sweep's do; the other
    /// kinds' rows are identified by their position in the shard).
    pub fn rows_carry_index(&self) -> bool {
        matches!(self, Details::Sweep(_))
    }

    /// The header line of the kind's runs.csv.
    pub fn csv_header(&self) -> &'static str {
        match self {
            Details::Sweep(d) if d.vehicles.is_some() => super::CSV_HEADER_VEHICLES,
            Details::Sweep(_) => super::CSV_HEADER,
            Details::TotalLoss { .. } => super::total_loss::TOTAL_LOSS_HEADER,
            Details::Detection { .. } => super::detection::DETECTION_HEADER,
        }
    }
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
    let rows = record_spans(&bytes).map_err(|e| bad(format!("{}: {e}", path.display())))?;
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
    if m.details.rows_carry_index() {
        for (n, span) in rows.iter().enumerate() {
            match leading_index(&bytes[span.clone()]) {
                Some(i) if i < m.total_runs && i % shard.count == shard.index - 1 => {}
                _ => {
                    return Err(bad(format!(
                        "runs.csv line {}: not a run of shard {label}",
                        n + 2
                    )))
                }
            }
        }
    }
    Ok(m)
}

/// The byte ranges of the records of a runs.csv after its header, each with its line end (a
/// quoted field may hold a line break, so records are found by a CSV reader, not by lines).
pub(crate) fn record_spans(bytes: &[u8]) -> Result<Vec<std::ops::Range<usize>>, String> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(bytes);
    let mut record = csv::ByteRecord::new();
    let mut spans = Vec::new();
    let mut header = true;
    loop {
        let start = r.position().byte() as usize;
        if !r.read_byte_record(&mut record).map_err(|e| e.to_string())? {
            break;
        }
        let end = r.position().byte() as usize;
        if !std::mem::take(&mut header) {
            spans.push(start..end);
        }
    }
    Ok(spans)
}

/// The run index a sweep row starts with.
pub(crate) fn leading_index(record: &[u8]) -> Option<usize> {
    let field = record.split(|&b| b == b',').next()?;
    std::str::from_utf8(field).ok()?.trim_end().parse().ok()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_are_found_by_csv_rules_not_by_lines() {
        // A quoted reason with a line break and a comma is one record; the last record has no
        // line end. Expected spans counted by hand.
        let text = b"a,b\n1,\"x\ny, z\"\n2,w";
        let spans = record_spans(text).unwrap();
        assert_eq!(spans, vec![4..15, 15..18]);
        assert_eq!(&text[spans[0].clone()], b"1,\"x\ny, z\"\n");
        assert_eq!(leading_index(&text[spans[1].clone()]), Some(2));
    }
}
