//! The measured outcome of one run and its line of `runs.csv`.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::vehicles::{VehicleColumns, VEHICLE_COLUMNS};
use super::{err, CampaignError};
use cosim::contract::Allocation;
use quadrotor_plant::FaultKind;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunOutcome {
    /// Ran the whole duration.
    Survived,
    /// Ended early (ground contact, non-finite state, FMU error, panic).
    Crashed,
}

/// The measured outcome of one run: one CSV row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Run index.
    pub run: usize,
    /// Faulty rotor.
    pub rotor: usize,
    /// Loss of thrust effectiveness, %.
    pub loss_pct: f64,
    /// Fault kind.
    pub kind: FaultKind,
    /// Fault time, s.
    pub fault_time: f64,
    /// `allocation` parameter.
    pub allocation: Allocation,
    /// True mass / model mass.
    pub mass_scale: f64,
    /// True inertia / model inertia.
    pub inertia_scale: f64,
    /// Sensor-noise variant.
    pub noise: usize,
    /// Parameter-override variant.
    pub gains: usize,
    /// The plant's motor time constant, s (empty: the base scenario's motors).
    pub motor_tau: Option<f64>,
    /// Sensor-noise seed.
    pub seed: u64,
    /// Whether it ran the whole duration.
    pub outcome: RunOutcome,
    /// When it crashed, s.
    pub crash_time: Option<f64>,
    /// Why it crashed (ground contact, non-finite state, FMU error, …).
    pub reason: String,
    /// Survived and every channel's |error| stayed within the tolerance after the transient.
    pub tracking_kept: bool,
    /// Peak |error| after the transient: z (m).
    pub peak_z: Option<f64>,
    /// φ (rad).
    pub peak_phi: Option<f64>,
    /// θ (rad).
    pub peak_theta: Option<f64>,
    /// ψ (rad).
    pub peak_psi: Option<f64>,
    /// RMS error after the transient: z (m).
    pub rms_z: Option<f64>,
    /// φ (rad).
    pub rms_phi: Option<f64>,
    /// θ (rad).
    pub rms_theta: Option<f64>,
    /// ψ (rad).
    pub rms_psi: Option<f64>,
    /// Settling after the fault, s: time from the fault until |error| stays within the
    /// tolerance for good (empty: never within the run): z.
    pub settling_z: Option<f64>,
    /// φ.
    pub settling_phi: Option<f64>,
    /// θ.
    pub settling_theta: Option<f64>,
    /// ψ.
    pub settling_psi: Option<f64>,
    /// Time with the FMU's `saturated` output true, s.
    pub saturated_time: f64,
    /// Largest actual rotor speed, rad/s.
    pub max_rotor_speed: f64,
    /// Simulated time covered, s.
    pub simulated_time: f64,
    /// The vehicle columns, in a campaign that sweeps vehicles (written after the others).
    #[serde(skip)]
    pub vehicle: Option<VehicleColumns>,
}

impl RunRow {
    /// Peak errors z, φ, θ, ψ.
    pub fn peaks(&self) -> [Option<f64>; 4] {
        [self.peak_z, self.peak_phi, self.peak_theta, self.peak_psi]
    }
    /// Whether the run ran its whole duration.
    pub fn survived(&self) -> bool {
        self.outcome == RunOutcome::Survived
    }
    /// Fraction of the run's steps with the FMU's `saturated` output true (0 for a run that
    /// covered no time).
    pub fn saturated_fraction(&self) -> f64 {
        if self.simulated_time > 0.0 {
            self.saturated_time / self.simulated_time
        } else {
            0.0
        }
    }
}

/// The CSV header of `runs.csv`.
pub const CSV_HEADER: &str = "run,rotor,loss_pct,kind,fault_time,allocation,mass_scale,inertia_scale,noise,gains,motor_tau,seed,outcome,crash_time,reason,tracking_kept,peak_z,peak_phi,peak_theta,peak_psi,rms_z,rms_phi,rms_theta,rms_psi,settling_z,settling_phi,settling_theta,settling_psi,saturated_time,max_rotor_speed,simulated_time";

/// The CSV header of a vehicle sweep's `runs.csv`: [`CSV_HEADER`] and [`VEHICLE_COLUMNS`].
pub const CSV_HEADER_VEHICLES: &str = "run,rotor,loss_pct,kind,fault_time,allocation,mass_scale,inertia_scale,noise,gains,motor_tau,seed,outcome,crash_time,reason,tracking_kept,peak_z,peak_phi,peak_theta,peak_psi,rms_z,rms_phi,rms_theta,rms_psi,settling_z,settling_phi,settling_theta,settling_psi,saturated_time,max_rotor_speed,simulated_time,vehicle,motor_tau_scale,profile,peak_all_z,peak_all_phi,peak_all_theta,peak_all_psi";

/// A CSV record of a serialisable row (shortest round-trip numbers, quoting as needed), with
/// its line end.
pub(super) fn record<R: Serialize>(row: &R) -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    // Plain numbers, strings and options always serialise into memory.
    w.serialize(row).expect("a campaign row serialises");
    String::from_utf8(w.into_inner().expect("in-memory writer")).expect("UTF-8 CSV")
}

/// One CSV line (with its newline). Numbers in Rust's shortest round-trip form, so reading the
/// file back gives the same values (merge and report depend on that).
pub fn csv_line(row: &RunRow) -> String {
    let mut line = record(row);
    if let Some(v) = &row.vehicle {
        line.pop();
        line.push(',');
        line.push_str(&record(v));
    }
    line
}

/// Reads `runs.csv` rows.
pub fn read_rows(path: &Path) -> Result<Vec<RunRow>, CampaignError> {
    let mut rows = Vec::new();
    for_each_row(path, |r| rows.push(r))?;
    Ok(rows)
}

/// Streams the rows of `runs.csv` through `f` one at a time (memory independent of the row
/// count); returns how many there were.
pub fn for_each_row(path: &Path, mut f: impl FnMut(RunRow)) -> Result<usize, CampaignError> {
    let mut r = csv::Reader::from_path(path)
        .map_err(|e| CampaignError(format!("{}: {e}", path.display())))?;
    let header = r
        .headers()
        .map_err(|e| CampaignError(format!("{}: {e}", path.display())))?
        .iter()
        .collect::<Vec<_>>()
        .join(",");
    let with_vehicles = match header.as_str() {
        CSV_HEADER => false,
        CSV_HEADER_VEHICLES => true,
        _ => {
            return err(format!(
                "{}: not a campaign runs.csv (header differs from this version's)",
                path.display()
            ))
        }
    };
    let common: csv::StringRecord = CSV_HEADER.split(',').collect();
    let extra: csv::StringRecord = VEHICLE_COLUMNS.split(',').collect();
    let mut n = 0;
    for (i, rec) in r.records().enumerate() {
        let at = |e: csv::Error| CampaignError(format!("{} row {}: {e}", path.display(), i + 2));
        let rec = rec.map_err(at)?;
        let row: RunRow = if with_vehicles {
            let head: csv::StringRecord = rec.iter().take(common.len()).collect();
            let tail: csv::StringRecord = rec.iter().skip(common.len()).collect();
            let mut row: RunRow = head.deserialize(Some(&common)).map_err(at)?;
            row.vehicle = Some(tail.deserialize(Some(&extra)).map_err(at)?);
            row
        } else {
            rec.deserialize(Some(&common)).map_err(at)?
        };
        f(row);
        n += 1;
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vehicle_header_is_the_common_one_and_the_extra_columns() {
        assert_eq!(
            CSV_HEADER_VEHICLES,
            format!("{CSV_HEADER},{VEHICLE_COLUMNS}")
        );
    }
}
