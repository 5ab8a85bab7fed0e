//! A run's results folder: `timeseries.csv`, `metrics.json`, `metrics.md` and the PNG plots.
//! Every file is written to a temporary name in the same folder and renamed into place, so a
//! reader never sees a half-written file.

use std::path::Path;

use cosim::files::{write_atomic, OutputError};

use crate::metrics::RunMetrics;
use cosim::contract::{INPUT_NAMES, REAL_OUTPUT_NAMES, SATURATED};
use cosim::scenario::Scenario;
use cosim::RunRecord;

/// Column names of `timeseries.csv` (the project's convention): the controller's own names
/// ([`cosim::contract`]) for the state it is given, its references and outputs, with the
/// measured rotor speeds `omega[i]` after the commanded ones.
pub fn csv_header() -> Vec<String> {
    let owned = |names: &[&str]| names.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    // Inputs 0..12: x … r; 16..20: ref.z … ref.psi. Outputs 0..4: omega_cmd; then u, s, k_est.
    let (state, references) = (&INPUT_NAMES[..12], &INPUT_NAMES[16..20]);
    let (commands, rest) = REAL_OUTPUT_NAMES.split_at(4);
    let mut h = vec!["t".to_string()];
    h.extend(owned(state));
    h.extend(owned(references));
    h.extend(owned(commands));
    h.extend((1..=4).map(|i| format!("omega[{i}]")));
    h.extend(owned(rest));
    h.push(SATURATED.into());
    h
}

/// The time series as CSV text (row i = state at t_i and the command computed from it).
pub fn timeseries_csv(record: &RunRecord) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(csv_header())?;
    for s in &record.samples {
        let st = &s.state;
        let o = &s.outputs;
        let mut row: Vec<String> = Vec::with_capacity(38);
        // `{}` prints the shortest text that reads back to the same f64: lossless.
        let mut push = |v: f64| row.push(format!("{v}"));
        push(s.t);
        st.position.iter().for_each(|&v| push(v));
        st.velocity.iter().for_each(|&v| push(v));
        st.euler.iter().for_each(|&v| push(v));
        st.body_rates.iter().for_each(|&v| push(v));
        s.reference.iter().for_each(|&v| push(v));
        o.omega_cmd.iter().for_each(|&v| push(v));
        st.rotor_speeds.iter().for_each(|&v| push(v));
        o.u.iter().for_each(|&v| push(v));
        o.s.iter().for_each(|&v| push(v));
        o.k_est.iter().for_each(|&v| push(v));
        row.push(if o.saturated { "1" } else { "0" }.into());
        w.write_record(&row)?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}

/// Writes the whole results folder `dir` for one run.
pub fn write_results(
    dir: &Path,
    scenario: &Scenario,
    record: &RunRecord,
    metrics: &RunMetrics,
) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| OutputError::new(dir, e))?;
    let csv =
        timeseries_csv(record).map_err(|e| OutputError::new(&dir.join("timeseries.csv"), e))?;
    write_atomic(&dir.join("timeseries.csv"), &csv)?;
    let json = serde_json::to_vec_pretty(metrics)
        .map_err(|e| OutputError::new(&dir.join("metrics.json"), e))?;
    write_atomic(&dir.join("metrics.json"), &json)?;
    let mut md = metrics.to_markdown();
    if !record.fmu_problems.is_empty() {
        md.push_str("\n## FMU messages (warning or worse)\n\n```\n");
        md.push_str(&record.fmu_problems);
        md.push_str("\n```\n");
    }
    write_atomic(&dir.join("metrics.md"), md.as_bytes())?;
    crate::plot::write_plots(dir, scenario, record)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_has_the_conventions_38_columns() {
        // 1 time + 12 state + 4 refs + 4 cmd + 4 actual + 4 U + 4 s + 4 k + 1 flag.
        let h = csv_header();
        assert_eq!(h.len(), 38);
        assert_eq!(h[17], "omega_cmd[1]");
        assert_eq!(h[21], "omega[1]");
        assert_eq!(h.last().unwrap(), "saturated");
    }

    #[test]
    fn atomic_write_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
