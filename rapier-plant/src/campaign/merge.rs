//! Shard folders joined into the files a single run writes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::manifest::{read_manifest, write_manifest};
use super::report::write_report;
use super::{err, CampaignError, Manifest, CSV_HEADER};
use cosim::files::write_atomic;

/// Joins shard folders (outputs of `sweep --shard K/N`, or whole campaigns) into `out`: the
/// same runs.csv, campaign.json, envelope.md and heat maps a single run writes. Refuses
/// folders of different campaigns, duplicate runs and missing runs.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<usize, CampaignError> {
    if dirs.is_empty() {
        return err("merge: give at least one folder");
    }
    let mut manifest: Option<Manifest> = None;
    let mut lines: BTreeMap<usize, (String, PathBuf)> = BTreeMap::new();
    for dir in dirs {
        let m = read_manifest(dir)?;
        if let Some(first) = &manifest {
            if first.definition_hash != m.definition_hash || first.total_runs != m.total_runs {
                return err(format!(
                    "`{}` belongs to another campaign (definition {} with {} runs, not {} with {})",
                    dir.display(),
                    m.definition_hash,
                    m.total_runs,
                    first.definition_hash,
                    first.total_runs
                ));
            }
        } else {
            manifest = Some(m);
        }
        let path = dir.join("runs.csv");
        // Rows are copied as written (not re-formatted), so the merge is exact.
        let text = std::fs::read_to_string(&path)
            .map_err(|e| CampaignError(format!("{}: {e}", path.display())))?;
        let mut it = text.lines();
        if it.next() != Some(CSV_HEADER) {
            return err(format!("{}: not a campaign runs.csv", path.display()));
        }
        for (n, line) in it.enumerate() {
            let run: usize = line
                .split(',')
                .next()
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| {
                    CampaignError(format!("{} line {}: no run index", path.display(), n + 2))
                })?;
            if let Some((_, other)) = lines.get(&run) {
                return err(format!(
                    "run {run} is in both `{}` and `{}`",
                    other.display(),
                    path.display()
                ));
            }
            lines.insert(run, (format!("{line}\n"), path.clone()));
        }
    }
    let mut manifest = manifest.expect("at least one folder");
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
    let mut csv_text = String::with_capacity(lines.len() * 300);
    csv_text.push_str(CSV_HEADER);
    csv_text.push('\n');
    for (line, _) in lines.values() {
        csv_text.push_str(line);
    }
    let csv_path = out.join("runs.csv");
    write_atomic(&csv_path, csv_text.as_bytes()).map_err(|e| CampaignError(e.to_string()))?;
    manifest.shard = None;
    write_manifest(out, &manifest)?;
    write_report(out, &manifest, &csv_path)?;
    Ok(lines.len())
}
