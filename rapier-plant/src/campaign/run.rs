//! One run of the campaign, measured while it streams.

use super::common::{guarded, Saturation};
use super::rows::{RunOutcome, RunRow};
use super::spec::{FaultSweep, RunParams};
use super::vehicles::VehicleColumns;
use crate::metrics::response;
use cosim::{Outcome, Sample};
use fmi_import::Fmu;

/// Streaming measures of one run.
struct Meter {
    tolerance: [f64; 4],
    fault_time: f64,
    window_start: f64,
    step: f64,
    count: usize,
    sum_sq: [f64; 4],
    peak: [f64; 4],
    peak_all: [f64; 4],
    last_outside: [Option<f64>; 4],
    outside_now: [bool; 4],
    saturation: Saturation,
    max_speed: f64,
    last_t: f64,
}

impl Meter {
    fn new(tolerance: [f64; 4], fault_time: f64, transient: f64, step: f64) -> Self {
        Meter {
            tolerance,
            fault_time,
            window_start: fault_time + transient,
            step,
            count: 0,
            sum_sq: [0.0; 4],
            peak: [0.0; 4],
            peak_all: [0.0; 4],
            last_outside: [None; 4],
            outside_now: [false; 4],
            saturation: Saturation::default(),
            max_speed: 0.0,
            last_t: -1.0,
        }
    }

    fn add(&mut self, s: &Sample) {
        // Half a step of slack: sample times are i·h, the window edge need not be.
        let in_window = s.t >= self.window_start - 0.5 * self.step;
        let after_fault = s.t >= self.fault_time - 0.5 * self.step;
        for i in 0..4 {
            let mut e = response(s, i) - s.reference[i];
            if i == 3 {
                e = ftsta_control::wrap_to_pi(e);
            }
            let a = e.abs();
            self.peak_all[i] = self.peak_all[i].max(a);
            if in_window {
                self.sum_sq[i] += e * e;
                self.peak[i] = self.peak[i].max(a);
            }
            if after_fault {
                self.outside_now[i] = a > self.tolerance[i];
                if self.outside_now[i] {
                    self.last_outside[i] = Some(s.t);
                }
            }
        }
        if in_window {
            self.count += 1;
        }
        self.saturation.add(s);
        for w in s.state.rotor_speeds {
            self.max_speed = self.max_speed.max(w);
        }
        self.last_t = s.t;
    }
}

fn params_row(p: &RunParams) -> RunRow {
    RunRow {
        run: p.index,
        rotor: p.rotor,
        loss_pct: p.loss_percent,
        kind: p.kind,
        fault_time: p.fault_time,
        allocation: p.allocation,
        mass_scale: p.mass_scale,
        inertia_scale: p.inertia_scale,
        noise: p.noise,
        gains: p.gains,
        motor_tau: p.motor_time_constant,
        seed: p.seed,
        outcome: RunOutcome::Crashed,
        crash_time: None,
        reason: String::new(),
        tracking_kept: false,
        peak_z: None,
        peak_phi: None,
        peak_theta: None,
        peak_psi: None,
        rms_z: None,
        rms_phi: None,
        rms_theta: None,
        rms_psi: None,
        settling_z: None,
        settling_phi: None,
        settling_theta: None,
        settling_psi: None,
        saturated_time: 0.0,
        max_rotor_speed: 0.0,
        simulated_time: 0.0,
        vehicle: None,
    }
}

/// A reason on one line (FMU errors carry the FMU's log, one message per line), so every
/// row of runs.csv is one line of text.
fn one_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" / ")
}

/// Runs one member of the campaign and measures it. Never fails: whatever goes wrong
/// (a plant that cannot be built, an FMU error, a non-finite state, a panic) ends up as the
/// row's reason.
pub fn run_one(campaign: &FaultSweep, fmu: &Fmu, p: &RunParams) -> RunRow {
    let mut row = params_row(p);
    let sc = campaign.scenario(p);
    let h = sc.file.step;
    let mut meter = Meter::new(
        campaign.file.tracking.as_array(),
        p.fault_time,
        campaign.file.transient,
        h,
    );
    let end = guarded(|| {
        sc.file.plant.validate().map_err(|e| e.to_string())?;
        let mut plant =
            quadrotor_plant::build_plant(campaign.plant, &sc.file.plant, &sc.file.initial_state)
                .map_err(|e| e.to_string())?;
        cosim::run_streaming(
            fmu,
            plant.as_mut(),
            &sc,
            cosim::Watch::default(),
            &mut |s| meter.add(s),
        )
        .map(|end| end.outcome)
        .map_err(|e| format!("FMU error: {e}"))
    });
    let simulated = if meter.last_t >= 0.0 {
        meter.last_t + h
    } else {
        0.0
    };
    row.simulated_time = simulated;
    row.saturated_time = meter.saturation.saturated_steps() as f64 * h;
    row.max_rotor_speed = meter.max_speed;
    if let Some(v) = p.vehicle.and_then(|i| campaign.vehicle_variant(i)) {
        let ran = meter.last_t >= 0.0;
        let peak = |i: usize| ran.then_some(meter.peak_all[i]);
        row.vehicle = Some(VehicleColumns {
            vehicle: v.stem.clone(),
            motor_tau_scale: v.motor_tau_scale,
            profile: v.profile,
            peak_all_z: peak(0),
            peak_all_phi: peak(1),
            peak_all_theta: peak(2),
            peak_all_psi: peak(3),
        });
    }
    if meter.count > 0 {
        let n = meter.count as f64;
        let rms = meter.sum_sq.map(|s| (s / n).sqrt());
        [row.peak_z, row.peak_phi, row.peak_theta, row.peak_psi] = meter.peak.map(Some);
        [row.rms_z, row.rms_phi, row.rms_theta, row.rms_psi] = rms.map(Some);
    }
    match end {
        Ok(Outcome::Completed) => {
            row.outcome = RunOutcome::Survived;
            let settling: [Option<f64>; 4] = [0, 1, 2, 3].map(|i| {
                if meter.outside_now[i] {
                    None
                } else {
                    Some(meter.last_outside[i].map_or(0.0, |t| t + h - p.fault_time))
                }
            });
            [
                row.settling_z,
                row.settling_phi,
                row.settling_theta,
                row.settling_psi,
            ] = settling;
            let tol = campaign.file.tracking.as_array();
            row.tracking_kept = meter.count > 0 && (0..4).all(|i| meter.peak[i] <= tol[i]);
        }
        Ok(Outcome::Crashed { time, reason }) => {
            row.crash_time = Some(time);
            row.reason = one_line(&reason);
        }
        Err(reason) => {
            row.crash_time = Some(simulated);
            row.reason = one_line(&reason);
        }
    }
    row
}
