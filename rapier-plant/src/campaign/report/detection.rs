//! `detection.md` of a detection campaign.

use super::super::detection::{DetectionFile, DetectionRow};

fn ms(t: f64) -> String {
    if t.is_nan() {
        "—".into()
    } else {
        format!("{:.0}", t * 1e3)
    }
}

/// `detection.md`: detection time per loss level and rotor, worst over motors and mismatch;
/// false alarms.
pub(super) fn report(file: &DetectionFile, rows: &[DetectionRow]) -> String {
    let mut md = format!(
        "# {}: thrust-fault detection from the attitude residual\n\n",
        file.name.as_deref().unwrap_or("detection")
    );
    if let Some(d) = &file.description {
        md.push_str(&format!("{d}\n\n"));
    }
    let fault_rows: Vec<&DetectionRow> = rows.iter().filter(|r| r.rotor > 0).collect();
    md.push_str(
        "Detection time (ms after the fault; worst over motor lags and mismatches, `—`: not \
         detected in some run) per rotor; in brackets the worst time to the loss mode.\n\n\
         | loss % |",
    );
    let mut rotors: Vec<usize> = fault_rows.iter().map(|r| r.rotor).collect();
    rotors.sort();
    rotors.dedup();
    for r in &rotors {
        md.push_str(&format!(" rotor {r} |"));
    }
    md.push_str(" crashes | saturated, % of steps (mean / max) |\n|---|");
    for _ in &rotors {
        md.push_str("---|");
    }
    md.push_str("---|---|\n");
    let mut levels: Vec<f64> = fault_rows.iter().map(|r| r.loss_pct).collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    for l in &levels {
        md.push_str(&format!("| {l} |"));
        let at_level: Vec<&&DetectionRow> =
            fault_rows.iter().filter(|r| r.loss_pct == *l).collect();
        for r in &rotors {
            let g: Vec<&&&DetectionRow> = at_level.iter().filter(|x| x.rotor == *r).collect();
            let worst = |f: fn(&DetectionRow) -> f64| {
                g.iter()
                    .map(|x| f(x))
                    .try_fold(0.0f64, |a, t| (!t.is_nan()).then_some(a.max(t)))
                    .unwrap_or(f64::NAN)
            };
            let det = worst(|x| x.detection_time);
            let mode = worst(|x| x.mode_time);
            let any_mode = g.iter().any(|x| !x.mode_time.is_nan());
            if any_mode {
                md.push_str(&format!(" {} ({}) |", ms(det), ms(mode)));
            } else {
                md.push_str(&format!(" {} |", ms(det)));
            }
        }
        let crashes = at_level.iter().filter(|x| x.outcome != "completed").count();
        md.push_str(&format!(
            " {crashes}/{} | {} |\n",
            at_level.len(),
            super::saturation(at_level.iter().map(|x| x.saturated_fraction))
        ));
    }
    let nominal: Vec<&DetectionRow> = rows.iter().filter(|r| r.rotor == 0).collect();
    let fa_nominal = nominal.iter().filter(|r| r.false_alarm_samples > 0).count();
    let fa_fault = fault_rows
        .iter()
        .filter(|r| r.false_alarm_samples > 0)
        .count();
    let min_k = nominal
        .iter()
        .map(|r| r.min_healthy_k)
        .fold(1.0f64, f64::min);
    let crashed = nominal.iter().filter(|r| r.outcome != "completed").count();
    md.push_str(&format!(
        "\nFault-free runs of {} s: {} runs, {fa_nominal} with a false alarm, {crashed} crashed; \
         smallest effectiveness used for any rotor {min_k:.3}; saturated in {} % of the steps \
         (mean / max). Fault runs with a false alarm on a healthy rotor: {fa_fault} of {}.\n",
        file.nominal_duration,
        nominal.len(),
        super::saturation(nominal.iter().map(|r| r.saturated_fraction)),
        fault_rows.len()
    ));
    md
}
