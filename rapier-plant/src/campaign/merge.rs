//! Shard folders joined into the files a single run writes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::manifest::{leading_index, record_spans, shard_of, verify_folder, write_manifest};
use super::report::write_report;
use super::{err, CampaignError, Manifest};
use cosim::files::write_atomic;

/// Joins shard folders (outputs of `sweep --shard K/N`, or whole campaigns, of any kind) into
/// `out`: the same runs.csv, campaign.json and report a single run writes. Refuses
/// folders of different campaigns, incomplete shards (rows that do not match the count and
/// checksum their campaign.json records), a shard given twice, duplicate runs and missing runs,
/// naming the folder and shard.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<usize, CampaignError> {
    if dirs.is_empty() {
        return err("merge: give at least one folder");
    }
    let mut manifest: Option<Manifest> = None;
    let mut lines: BTreeMap<usize, (Vec<u8>, PathBuf)> = BTreeMap::new();
    let mut shards: BTreeMap<(usize, usize), &PathBuf> = BTreeMap::new();
    for dir in dirs {
        let m = verify_folder(dir)?;
        let label = m.shard.as_deref().unwrap_or("whole campaign");
        if let Some(shard) = shard_of(&m) {
            if let Some(other) = shards.insert((shard.count, shard.index), dir) {
                return err(format!(
                    "shard {shard} is given twice: `{}` and `{}`",
                    other.display(),
                    dir.display()
                ));
            }
        }
        if let Some(first) = &manifest {
            if first.definition_hash != m.definition_hash || first.total_runs != m.total_runs {
                return err(format!(
                    "`{}` ({label}) belongs to another campaign (definition {} with {} runs, not {} with {})",
                    dir.display(),
                    m.definition_hash,
                    m.total_runs,
                    first.definition_hash,
                    first.total_runs
                ));
            }
        } else {
            manifest = Some(m.clone());
        }
        let path = dir.join("runs.csv");
        // Rows are copied as written (not re-formatted), so the merge is exact.
        let bytes =
            std::fs::read(&path).map_err(|e| CampaignError(format!("{}: {e}", path.display())))?;
        let header = m.details.csv_header();
        if !bytes.starts_with(header.as_bytes())
            || !matches!(bytes.get(header.len()), Some(b'\n') | Some(b'\r'))
        {
            return err(format!("{}: not a campaign runs.csv", path.display()));
        }
        let spans =
            record_spans(&bytes).map_err(|e| CampaignError(format!("{}: {e}", path.display())))?;
        // A row's run: the index it starts with (sweep) or its place in the shard.
        let (first, stride) = shard_of(&m).map_or((0, 1), |s| (s.index - 1, s.count));
        for (n, span) in spans.into_iter().enumerate() {
            let record = &bytes[span];
            let run = if m.details.rows_carry_index() {
                leading_index(record).ok_or_else(|| {
                    CampaignError(format!("{} line {}: no run index", path.display(), n + 2))
                })?
            } else {
                first + n * stride
            };
            if let Some((_, other)) = lines.get(&run) {
                return err(format!(
                    "run {run} is in both `{}` and `{}`",
                    other.display(),
                    path.display()
                ));
            }
            lines.insert(run, (record.to_vec(), path.clone()));
        }
    }
    let mut manifest = manifest.expect("at least one folder");
    // Shards of one count: name the missing shards, which says more than their runs.
    if let Some(&(count, _)) = shards.keys().next() {
        let one_count = shards.keys().all(|&(n, _)| n == count);
        if one_count && shards.len() == dirs.len() && shards.len() < count {
            let absent: Vec<String> = (1..=count)
                .filter(|k| !shards.contains_key(&(count, *k)))
                .map(|k| format!("{k}/{count}"))
                .collect();
            let (noun, verb) = if absent.len() == 1 {
                ("shard", "is")
            } else {
                ("shards", "are")
            };
            return err(format!(
                "{noun} {} {verb} missing: merge every shard",
                absent.join(", ")
            ));
        }
    }
    let missing: Vec<usize> = (0..manifest.total_runs)
        .filter(|i| !lines.contains_key(i))
        .collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return err(format!(
            "{} of {} runs are missing (runs {}{}): merge every shard",
            missing.len(),
            manifest.total_runs,
            shown.join(", "),
            if missing.len() > 10 { ", …" } else { "" }
        ));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| CampaignError(format!("cannot create `{}`: {e}", out.display())))?;
    let mut csv_bytes = Vec::with_capacity(lines.len() * 300);
    csv_bytes.extend_from_slice(manifest.details.csv_header().as_bytes());
    csv_bytes.push(b'\n');
    for (record, _) in lines.values() {
        csv_bytes.extend_from_slice(record);
        // The last row of a folder may lack its line end.
        if !record.ends_with(b"\n") {
            csv_bytes.push(b'\n');
        }
    }
    let csv_path = out.join("runs.csv");
    write_atomic(&csv_path, &csv_bytes).map_err(|e| CampaignError(e.to_string()))?;
    manifest.shard = None;
    manifest.shard_runs = None;
    manifest.rows_checksum = None;
    write_manifest(out, &manifest)?;
    write_report(out, &manifest, &csv_path)?;
    Ok(lines.len())
}
