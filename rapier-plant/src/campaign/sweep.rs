//! The one loop of every campaign kind: all runs (or a shard's) in parallel, rows written in
//! index order.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;
use std::sync::mpsc;

use rayon::iter::{ParallelBridge, ParallelIterator};

use super::kind::Record;
use super::manifest::{read_manifest, write_manifest, RowsChecksum};
use super::report::write_report;
use super::{err, Campaign, CampaignError};
use fmi_import::Fmu;

/// `--shard K/N`: run indices i with i mod N = K − 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number K.
    pub index: usize,
    /// Number of shards N.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard `{s}`: allowed K/N with 1 <= K <= N, e.g. 3/8");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What [`sweep`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSummary {
    /// Runs done in this process.
    pub runs: usize,
    /// Of which survived.
    pub survived: usize,
    /// Of which met the kind's target ([`Campaign::passed_means`]).
    pub passed: usize,
    /// Whether the folder holds a whole campaign (envelope and heat maps written).
    pub complete: bool,
}

/// Runs the campaign (or one shard of it) on `threads` threads (`None`: all cores) and writes
/// `out`. `progress` shows a bar on stderr (drawn only when stderr is a terminal).
pub fn sweep(
    campaign: &Campaign,
    fmu: &Fmu,
    out: &Path,
    threads: Option<usize>,
    shard: Option<Shard>,
    progress: bool,
) -> Result<SweepSummary, CampaignError> {
    campaign.check_against(fmu)?;
    std::fs::create_dir_all(out)
        .map_err(|e| CampaignError(format!("cannot create `{}`: {e}", out.display())))?;
    let shard = shard.unwrap_or(Shard { index: 1, count: 1 });
    // The shard's run indices first + k·count, k < n: computed, not stored, so nothing here
    // grows with the campaign.
    let first = shard.index - 1;
    let n = campaign.len().saturating_sub(first).div_ceil(shard.count);
    let run_index = |k: usize| first + k * shard.count;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return err("--threads 0: allowed 1 or more");
        }
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| CampaignError(format!("cannot start the thread pool: {e}")))?;

    let bar = indicatif::ProgressBar::with_draw_target(
        Some(n as u64),
        if progress {
            indicatif::ProgressDrawTarget::stderr()
        } else {
            indicatif::ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:40}] {pos}/{len} runs, {elapsed_precise} elapsed, ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_prefix(campaign.name.clone());

    let csv_path = out.join("runs.csv");
    let tmp = cosim::files::temp_sibling(&csv_path);
    let file = std::fs::File::create(&tmp)
        .map_err(|e| CampaignError(format!("cannot write `{}`: {e}", tmp.display())))?;
    let mut writer = std::io::BufWriter::new(file);
    let io = |e: std::io::Error| CampaignError(format!("cannot write `{}`: {e}", tmp.display()));
    let mut checksum = RowsChecksum::default();
    let header = format!("{}\n", campaign.csv_header());
    checksum.update(header.as_bytes());
    writer.write_all(header.as_bytes()).map_err(io)?;

    let (tx, rx) = mpsc::channel::<(usize, Record)>();
    let (mut survived, mut kept) = (0, 0);
    std::thread::scope(|scope| -> Result<(), CampaignError> {
        scope.spawn(move || {
            pool.install(|| {
                // par_bridge takes runs in index order, so the reorder buffer below stays
                // about as small as the number of threads.
                (0..n)
                    .map(run_index)
                    .par_bridge()
                    .for_each_with(tx, |tx, i| {
                        let record = campaign.run(fmu, i);
                        // The receiver only goes away on a write error, which is reported there.
                        let _ = tx.send((i, record));
                    });
            });
        });
        let mut pending: BTreeMap<usize, Record> = BTreeMap::new();
        let mut next = 0; // position in the shard of the next row to write
        for (i, record) in rx {
            pending.insert(i, record);
            while next < n {
                let Some(record) = pending.remove(&run_index(next)) else {
                    break;
                };
                survived += record.survived as usize;
                kept += record.passed as usize;
                checksum.update(record.line.as_bytes());
                writer.write_all(record.line.as_bytes()).map_err(io)?;
                next += 1;
                bar.inc(1);
            }
        }
        if next != n {
            return err(format!("{} of {n} runs produced no row", n - next));
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    writer.flush().map_err(io)?;
    drop(writer);
    std::fs::rename(&tmp, &csv_path)
        .map_err(|e| CampaignError(format!("cannot write `{}`: {e}", csv_path.display())))?;
    let mut manifest = campaign.manifest(Some(shard));
    let complete = shard.count == 1;
    if !complete {
        manifest.shard_runs = Some(n);
        manifest.rows_checksum = Some(checksum.hex());
    }
    write_manifest(out, &manifest)?;
    if complete {
        // From the files as written, exactly as `merge` does, so both give the same report.
        write_report(out, &read_manifest(out)?, &csv_path)?;
    }
    Ok(SweepSummary {
        runs: n,
        survived,
        passed: kept,
        complete,
    })
}

/// Peak resident memory of this process so far, KiB (`VmHWM` of /proc/self/status; `None`
/// where there is no such file).
pub fn peak_resident_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_parsing_refuses_nonsense() {
        assert_eq!("2/5".parse::<Shard>(), Ok(Shard { index: 2, count: 5 }));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains("K/N"), "{e}");
        }
    }
}
