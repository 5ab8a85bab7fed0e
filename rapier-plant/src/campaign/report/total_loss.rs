//! `envelope.md` of a total-loss campaign.

use super::super::total_loss::{TotalLossFile, TotalLossRow};

/// `envelope.md` of a total-loss campaign: survival table, detection times, largest tolerated
/// detection delay per rotor.
pub(super) fn report(file: &TotalLossFile, rows: &[TotalLossRow]) -> String {
    let mut md = String::new();
    let name = file.name.clone().unwrap_or_else(|| "total-loss".into());
    md.push_str(&format!(
        "# {name}: flight after the total loss of one rotor\n\n"
    ));
    if let Some(d) = &file.description {
        md.push_str(&format!("{d}\n\n"));
    }
    let passed = rows.iter().filter(|r| r.pass).count();
    let survived = rows.iter().filter(|r| r.outcome == "completed").count();
    md.push_str(&format!(
        "{} runs: {survived} without a crash, {passed} meeting every target (altitude within 0.3 m \
         from 3 s after the loss; horizontal excursion ≤ 2 m and ≤ 0.5 m from 8 s after; rotor \
         commands in [0, Ω_max] in relaxed hover).\n\n",
        rows.len()
    ));
    md.push_str("| rotor | detection | runs | no crash | all targets | worst altitude error (m) | worst excursion (m) | worst late excursion (m) | largest spin (rad/s) | saturated, % of steps (mean / max) |\n|---|---|---|---|---|---|---|---|---|---|\n");
    let mut keys: Vec<(usize, String)> = rows
        .iter()
        .map(|r| (r.rotor, r.detection.clone()))
        .collect();
    keys.dedup();
    keys.sort_by(|a, b| {
        a.0.cmp(&b.0)
            .then(sort_key(&a.1).total_cmp(&sort_key(&b.1)))
    });
    keys.dedup();
    for (rotor, det) in &keys {
        let g: Vec<&TotalLossRow> = rows
            .iter()
            .filter(|r| r.rotor == *rotor && &r.detection == det)
            .collect();
        let worst = |f: fn(&TotalLossRow) -> f64| g.iter().map(|r| f(r)).fold(0.0, f64::max);
        md.push_str(&format!(
            "| {rotor} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.1} | {} |\n",
            if det == "speeds" {
                "rotor speeds (allocation 1)".to_string()
            } else {
                format!("k_ext after {det} s")
            },
            g.len(),
            g.iter().filter(|r| r.outcome == "completed").count(),
            g.iter().filter(|r| r.pass).count(),
            worst(|r| r.altitude_error),
            worst(|r| r.max_excursion),
            worst(|r| r.late_excursion),
            worst(|r| r.max_spin),
            super::saturation(g.iter().map(|r| r.saturated_fraction)),
        ));
    }
    md.push_str("\n## Largest tolerated detection delay per rotor\n\nThe largest k_ext delay at which every run of that rotor (all motor lags, yaw dampings, outer loops and plants) meets every target, with all smaller delays also passing.\n\n| rotor | largest tolerated delay (s) |\n|---|---|\n");
    let mut rotors: Vec<usize> = rows.iter().map(|r| r.rotor).collect();
    rotors.sort_unstable();
    rotors.dedup();
    for rotor in rotors {
        let mut delays: Vec<f64> = rows
            .iter()
            .filter(|r| r.rotor == rotor && r.detection != "speeds")
            .filter_map(|r| r.detection.parse().ok())
            .collect();
        delays.sort_by(f64::total_cmp);
        delays.dedup();
        let mut best = None;
        for d in delays {
            let all = rows
                .iter()
                .filter(|r| r.rotor == rotor && r.detection.parse::<f64>().ok() == Some(d))
                .all(|r| r.pass);
            if all {
                best = Some(d);
            } else {
                break;
            }
        }
        md.push_str(&format!(
            "| {rotor} | {} |\n",
            best.map_or("none of those swept".to_string(), |d| format!("{d}"))
        ));
    }
    let speed_rows: Vec<&TotalLossRow> = rows.iter().filter(|r| r.detection == "speeds").collect();
    if !speed_rows.is_empty() {
        let times: Vec<f64> = speed_rows
            .iter()
            .map(|r| r.detection_time)
            .filter(|t| t.is_finite())
            .collect();
        let max = times.iter().cloned().fold(0.0, f64::max);
        md.push_str(&format!(
            "\n## Detection from the rotor speeds\n\n{} of {} runs detected; slowest detection {:.1} ms after the loss.\n",
            times.len(),
            speed_rows.len(),
            1e3 * max
        ));
    }
    md
}

fn sort_key(det: &str) -> f64 {
    if det == "speeds" {
        -1.0
    } else {
        det.parse().unwrap_or(f64::INFINITY)
    }
}
