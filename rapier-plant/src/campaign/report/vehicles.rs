//! `envelope.md` of a sweep over vehicle files: per vehicle × motor factor × profile, the
//! physical limits (computed by [`quadrotor_plant::envelope`] for the true vehicle) next to the
//! largest losses at which the runs track and survive.

use super::super::spec::SweepDetails;
use super::super::vehicles::VehicleVariant;
use super::super::{Manifest, RunRow};
use super::{all_pass_up_to, contiguous_max, pct, saturation};
use crate::metrics::paper_values;
use crate::realistic::SETTLED_TARGET_PCT;
use cosim::scenario::{PaperTable, CHANNELS};

/// Points of loss the targets allow between a limit and the largest loss reached.
const TARGET_MARGIN_PCT: f64 = 5.0;

/// The run's variant, by the columns it carries.
fn of_variant(r: &RunRow, v: &VehicleVariant) -> bool {
    r.vehicle.as_ref().is_some_and(|c| {
        c.vehicle == v.stem && c.motor_tau_scale == v.motor_tau_scale && c.profile == v.profile
    })
}

/// Survived, peak |error| over the whole run below the bound on every channel (% of the
/// amplitude) and below [`SETTLED_TARGET_PCT`] after the transient.
fn within_table3(r: &RunRow, amplitudes: &[f64; 4], bound_pct: &[f64; 4]) -> bool {
    let Some(c) = &r.vehicle else { return false };
    let (all, settled) = (c.peaks(), r.peaks());
    r.survived()
        && (0..4).all(|i| match (all[i], settled[i]) {
            (Some(a), Some(s)) => {
                100.0 * a / amplitudes[i] < bound_pct[i]
                    && 100.0 * s / amplitudes[i] < SETTLED_TARGET_PCT
            }
            _ => false,
        })
}

/// Survived with z, φ and θ within the tracking tolerances after the transient (yaw may go).
fn survived_tracking_z_phi_theta(r: &RunRow, tol: &[f64; 4]) -> bool {
    let p = r.peaks();
    r.survived() && (0..3).all(|i| p[i].is_some_and(|x| x <= tol[i]))
}

fn met(reached: Option<f64>, limit: f64) -> &'static str {
    match reached {
        Some(x) if x >= limit - TARGET_MARGIN_PCT => "met",
        _ => "**not met**",
    }
}

/// The report.
pub(super) fn report(m: &Manifest, d: &SweepDetails, rows: &[RunRow]) -> String {
    let v = d.vehicles.as_ref().expect("a vehicle sweep's details");
    let tol = d.tolerance.as_array();
    let paper: [f64; 4] = paper_values(PaperTable::Table3).map(|c| c.1);
    let amp = &v.amplitudes;
    let mut md = format!("# Fault envelope per vehicle: {}\n\n", m.name);
    if let Some(d) = &m.description {
        md.push_str(&format!("{d}\n\n"));
    }
    let survived = rows.iter().filter(|r| r.survived()).count();
    md.push_str(&format!(
        "- {} runs on the `{}` plant, {} s each at a {} s step; {} survived; saturated (a rotor \
         speed limit hit or an axis given up) in {} % of the steps (mean / max over the runs).\n",
        rows.len(),
        d.plant,
        d.duration,
        d.step,
        survived,
        saturation(rows.iter().map(|r| r.saturated_fraction()))
    ));
    md.push_str(&format!(
        "- References: z {}; φ {}; θ {}; ψ {}. Error percentages are of the amplitudes {} m, \
         {} / {} / {} rad.\n",
        d.references.first().map_or("", String::as_str),
        d.references.get(1).map_or("", String::as_str),
        d.references.get(2).map_or("", String::as_str),
        d.references.get(3).map_or("", String::as_str),
        amp[0],
        amp[1],
        amp[2],
        amp[3],
    ));
    md.push_str(&format!(
        "- **Within Table 3**: survived, peak |error| over the whole run below the paper's \
         Table 3 overshoot on every channel (the paper's figures, z / φ / θ / ψ: {} %) and \
         below {SETTLED_TARGET_PCT} % of the amplitude from {} s after the fault on. \
         **Tracking kept**: survived and |error| ≤ {} m / {} / {} / {} rad (z / φ / θ / ψ) from \
         {} s after the fault on. **Survived, z/φ/θ**: no crash and z, φ, θ within those \
         tolerances (ψ free). **Survived**: no crash (ground contact, non-finite state, FMU \
         error).\n",
        paper.map(|x| format!("{x}")).join(" / "),
        d.transient,
        tol[0],
        tol[1],
        tol[2],
        tol[3],
        d.transient
    ));
    md.push_str(
        "- A loss \"up to\" is the largest grid level at which every swept rotor passes, at \
         that level and every lower one. The limits are of the true vehicle (the plant's: the \
         realistic profile's is heavier than the model): the hover limit 100·(1 − 1/(T/W)), the \
         four-axis limit the smallest over the swept rotors of the largest loss at which the \
         rotor's required thrust along the references stays within Ω_max (perfect tracking).\n",
    );
    if v.total_loss_at_hover_limit {
        md.push_str(
            "- The total-loss mode's entry threshold is each vehicle's hover limit (k = \
             1/(T/W) of the model), so beyond it that mode (three rotors, yaw given up) flies.\n",
        );
    }
    md.push_str(&format!(
        "- Targets: tracking (within Table 3) up to within {TARGET_MARGIN_PCT} points of the \
         four-axis limit; survival with z/φ/θ tracking up to within {TARGET_MARGIN_PCT} points \
         of the hover limit.\n\n"
    ));
    md.push_str(
        "| vehicle | motor τ up / down (ms) | profile | T/W | four-axis limit (%) | hover limit (%) \
         | within Table 3 up to (%) | tracking kept up to (%) | survived, z/φ/θ, up to (%) \
         | survived up to (%) | saturated, % of steps (mean / max) | tracking target | \
         survival target |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    let mut per_rotor = String::new();
    for var in &v.variants {
        let cell: Vec<&RunRow> = rows.iter().filter(|r| of_variant(r, var)).collect();
        let rotors = {
            let mut r = super::distinct(cell.iter().map(|r| r.rotor));
            r.sort();
            r
        };
        let l = &var.limits;
        let four_axis = rotors
            .iter()
            .map(|&r| l.trajectory_max_loss_pct[r - 1])
            .fold(f64::INFINITY, f64::min);
        let table3 = all_pass_up_to(&cell, |r| within_table3(r, amp, &paper));
        let kept = all_pass_up_to(&cell, |r| r.tracking_kept);
        let zpt = all_pass_up_to(&cell, |r| survived_tracking_z_phi_theta(r, &tol));
        let alive = all_pass_up_to(&cell, |r| r.survived());
        md.push_str(&format!(
            "| {} | {} / {} | {} | {:.2} | {:.2} | {:.2} | {} | {} | {} | {} | {} | {} | {} |\n",
            var.name,
            var.motor_tau[0] * 1e3,
            var.motor_tau[1] * 1e3,
            var.profile,
            l.thrust_to_weight,
            four_axis,
            l.hover_max_loss_pct,
            pct(table3),
            pct(kept),
            pct(zpt),
            pct(alive),
            saturation(cell.iter().map(|r| r.saturated_fraction())),
            met(table3, four_axis),
            met(zpt, l.hover_max_loss_pct),
        ));
        for &rotor in &rotors {
            let rr: Vec<&RunRow> = cell.iter().copied().filter(|r| r.rotor == rotor).collect();
            per_rotor.push_str(&format!(
                "| {} | {} | {} | {rotor} | {:.2} | {} | {} | {} | {} | {} |\n",
                var.name,
                var.motor_tau[0] * 1e3,
                var.profile,
                l.trajectory_max_loss_pct[rotor - 1],
                pct(contiguous_max(&rr, |r| within_table3(r, amp, &paper))),
                pct(contiguous_max(&rr, |r| r.tracking_kept)),
                pct(contiguous_max(&rr, |r| survived_tracking_z_phi_theta(
                    r, &tol
                ))),
                pct(contiguous_max(&rr, |r| r.survived())),
                saturation(rr.iter().map(|r| r.saturated_fraction())),
            ));
        }
    }
    md.push_str(
        "\n## Per rotor\n\n\
         | vehicle | motor τ up (ms) | profile | rotor | four-axis limit (%) | within Table 3 up \
         to (%) | tracking kept up to (%) | survived, z/φ/θ, up to (%) | survived up to (%) | \
         saturated, % of steps (mean / max) |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    md.push_str(&per_rotor);
    md.push('\n');
    super::early_end_reasons(&mut md, rows);
    md.push_str(&format!(
        "Per-run figures (peak |error| after the transient and over the whole run, RMS, \
         settling, time saturated, largest rotor speed; channels {}) are in `runs.csv`.\n",
        CHANNELS.join(", ")
    ));
    md
}
