//! The physical limit of the envelope report against independent numbers: the closed form at
//! hover (k ≥ 1/(T/W)), and along the paper's references the controller library's own
//! equivalent control (a second derivation of the required wrench) fed with the same perfect
//! tracking state.

use std::path::{Path, PathBuf};

use cosim::scenario::Scenario;
use ftsta_control::{AllocationMode, ControllerConfig, ControllerInputs, FlightController};
use quadrotor_plant::envelope::{limits, required_effective_thrusts};

fn repo() -> PathBuf {
    cosim::paths::workspace_root()
}

#[test]
fn hover_limit_is_one_over_thrust_to_weight() {
    let text = "duration = 1.0\n[initial_state]\nposition = [0.0, 0.0, 2.0]\n";
    let sc = Scenario::parse(text, Path::new("hover.toml")).unwrap();
    let p = sc.file.plant.params;
    let l = limits(&p, sc.reference_trajectory());
    // Closed form: hover needs f_i = m g / (4 K_f) from every rotor, so k ≥ m g/(4 K_f Ω_max²).
    // Same few products, 1e-12 relative is rounding.
    let k = p.mass * p.gravity / (4.0 * p.thrust_coefficient * p.omega_max.powi(2));
    for r in 0..4 {
        assert!(
            (l.trajectory_min_effectiveness[r] - k).abs() < 1e-12 * k,
            "{r}: {l:?}"
        );
    }
    assert!((l.hover_min_effectiveness - k).abs() < 1e-12 * k);
    // Table 1: T/W = 8.39, so ≈ 88.08 %; 0.01 % is the rounding of 8.39.
    assert!(
        (l.hover_max_loss_pct - 88.08).abs() < 0.01,
        "{}",
        l.hover_max_loss_pct
    );
}

#[test]
fn trajectory_needs_match_the_controllers_equivalent_control() {
    let sc = Scenario::load(&repo().join("scenarios/paper-fault.toml")).unwrap();
    let p = sc.file.plant.params;
    let config = ControllerConfig {
        allocation: AllocationMode::Nominal,
        ..ControllerConfig::default()
    };
    let ctl = FlightController::new(config).unwrap();
    for &t in &[
        0.0,
        1.3,
        std::f64::consts::PI,
        5.0,
        3.0 * std::f64::consts::PI,
    ] {
        let r = sc.references_at(t);
        let f = required_effective_thrusts(&p, &r.map(|c| [c.value, c.rate, c.accel]));
        let (phi, th) = (r[1].value, r[2].value);
        let (phid, thd, psid) = (r[1].rate, r[2].rate, r[3].rate);
        let mut inp = ControllerInputs::default();
        inp.measurements.position = [0.0, 0.0, r[0].value];
        inp.measurements.velocity = [0.0, 0.0, r[0].rate];
        inp.measurements.euler = [phi, th, r[3].value];
        // Body rates of the Euler-angle rates (ZYX), so the controller sees zero error.
        inp.measurements.body_rates = [
            phid - th.sin() * psid,
            phi.cos() * thd + phi.sin() * th.cos() * psid,
            -phi.sin() * thd + phi.cos() * th.cos() * psid,
        ];
        inp.measurements.rotor_speeds = f.map(|x| x.sqrt());
        for (i, ri) in r.iter().enumerate() {
            inp.reference.value[i] = ri.value;
            inp.reference.rate[i] = ri.rate;
            inp.reference.accel[i] = ri.accel;
        }
        let out = ctl.evaluate(&inp).unwrap();
        assert!(
            !out.saturated,
            "t = {t}: the need is within the rotor limits"
        );
        // With zero sliding variables and integrals the command is the equivalent control's
        // exact allocation of the same wrench, derived twice (here from Euler's equations with
        // the reference's body rates, there from the controller's Euler-rate form). Measured
        // agreement 3.4e-9 relative at worst (t = 1.3 s, rotor 2: 7e-10 N·m of roll torque);
        // 1e-8 is far below what the limit figures (0.01 %-points) or the 5 % grid resolve,
        // and a wrong sign or a missing term (gyroscopic ~1e-3 of the torques) fails it.
        for (i, &fi) in f.iter().enumerate() {
            let w2 = out.omega_cmd[i].powi(2);
            assert!(
                (w2 - fi).abs() < 1e-8 * fi,
                "t = {t}, rotor {}: {w2} vs {fi}",
                i + 1
            );
        }
    }
    // The scenario's limit lies between the hover limit and the grid's last kept level.
    let l = limits(&p, sc.reference_trajectory());
    for r in 0..4 {
        assert!(l.trajectory_max_loss_pct[r] < l.hover_max_loss_pct);
        assert!(l.trajectory_max_loss_pct[r] > 80.0, "{l:?}");
    }
}
