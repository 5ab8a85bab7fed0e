//! The actuator-aware shaping against a motor simulated here: first-order rotors
//! (`ω ← ρu + (ω − ρu)·e^(−h/τ)`, the exact solution for a held command) and the yaw torque they
//! put on the airframe, drag `−Σ c_i·K_m·ω̄_i²` plus spin-up `−J_R·Σ c_i·Δω_i/h`.

use ftsta_control::actuator::{advance, prepare, ActuatorConfig, ActuatorState};
use ftsta_control::{RotorGeometry, VehicleParams};

const H: f64 = 1e-3;
const TAU: f64 = 0.025;

/// Runs `steps` samples with the allocator asking for `allocated` all along; returns the speed
/// history and the yaw torque over each step.
fn simulate(
    config: &ActuatorConfig,
    allocated: [f64; 4],
    steps: usize,
) -> (Vec<[f64; 4]>, Vec<f64>) {
    let params = VehicleParams::default();
    let geometry = RotorGeometry::from_params(&params);
    let mut state = ActuatorState::default();
    let hover = params.hover_speed_squared().sqrt();
    let mut speed = [hover; 4];
    let mut acting = [hover; 4];
    let (mut speeds, mut torques) = (Vec::new(), Vec::new());
    let a = (-H / TAU).exp();
    for _ in 0..steps {
        // The shaping of (L3), clipped rotor by rotor to [0, Ω_max].
        let shaping = prepare(
            config, &params, &geometry, &mut state, &allocated, &[1.0; 4], &speed, TAU, H,
        );
        let (cmd, limited) = if shaping.active {
            let wanted = shaping.lag_compensate(&allocated);
            let cmd = wanted.map(|u| u.clamp(0.0, params.omega_max));
            (cmd, cmd != wanted)
        } else {
            (allocated, false)
        };
        advance(config, &mut state, &shaping, &cmd, limited, TAU, H);
        let applied = if config.delay_steps >= 1 { acting } else { cmd };
        acting = cmd;
        let mut yaw = 0.0;
        for i in 0..4 {
            let w0 = speed[i];
            let w1 = applied[i] + (w0 - applied[i]) * a;
            let mean = applied[i] + (w0 - applied[i]) * TAU / H * (1.0 - a);
            let c = geometry.rotors[i].spin.sign();
            yaw -=
                c * (params.drag_coefficient * mean * mean + params.rotor_inertia * (w1 - w0) / H);
            speed[i] = w1;
        }
        speeds.push(speed);
        torques.push(yaw);
    }
    (speeds, torques)
}

#[test]
fn collective_step_is_followed_with_the_response_time() {
    let t_c = 0.006;
    let config = ActuatorConfig {
        response_time: t_c,
        ..ActuatorConfig::default()
    };
    let hover = VehicleParams::default().hover_speed_squared().sqrt();
    let target = hover + 50.0;
    let (speeds, _) = simulate(&config, [target; 4], 100);
    // After T_c the gap is e^(−1) of the 50 rad/s step: the discrete loop contracts by
    // 1 − (τ/T_c)(1 − e^(−h/τ)) per step (0.8347 vs e^(−h/T_c) = 0.8465), so after 6 steps the
    // gap is 0.338 of the step instead of 0.368; 10 % of the step covers that and any lag of τ
    // (uncompensated: 0.79 of the step left after 6 ms) fails by far.
    let gap = (target - speeds[5][0]) / 50.0;
    assert!((gap - (-1.0f64).exp()).abs() < 0.1, "gap after T_c = {gap}");
    // At steady state the command is the allocator's: the speed settles on the target.
    assert!((speeds[99][0] - target).abs() < 0.01, "{:?}", speeds[99]);
    let off = simulate(&ActuatorConfig::default(), [target; 4], 6).0;
    assert!(
        (target - off[5][0]) / 50.0 > 0.7,
        "the default must not compensate"
    );
}

#[test]
fn spin_up_compensation_delivers_the_yaw_torque_at_once() {
    let params = VehicleParams::default();
    let geometry = RotorGeometry::from_params(&params);
    let hover = params.hover_speed_squared().sqrt();
    // Yaw-mode step of the allocator's speeds: counter-clockwise rotors +10 rad/s, clockwise
    // −10 rad/s (total thrust kept to first order).
    let allocated: [f64; 4] =
        std::array::from_fn(|i| hover + 10.0 * geometry.rotors[i].spin.sign());
    let final_torque: f64 = -(0..4)
        .map(|i| geometry.rotors[i].spin.sign() * params.drag_coefficient * allocated[i].powi(2))
        .sum::<f64>()
        + -(0..4)
            .map(|i| -geometry.rotors[i].spin.sign() * params.drag_coefficient * hover * hover)
            .sum::<f64>();
    let with = ActuatorConfig {
        response_time: 0.006,
        spin_up_compensation: true,
        ..ActuatorConfig::default()
    };
    let without = ActuatorConfig {
        spin_up_compensation: false,
        ..with
    };
    let (_, t_with) = simulate(&with, allocated, 300);
    let (_, t_without) = simulate(&without, allocated, 300);
    let change = |t: f64| t - 0.0; // hover yaw torque is 0 by symmetry
                                   // Compensated: within 10 % of the final torque change from the first step on (the
                                   // linearisation about the mean speed: 10 rad/s on 361 rad/s changes T_z by ~3 %, and the
                                   // discrete first step is a few % off the continuous lead/lag cancellation).
    for (k, t) in t_with.iter().enumerate() {
        let r = change(*t) / final_torque;
        assert!((r - 1.0).abs() < 0.1, "step {k}: torque / final = {r}");
    }
    // Same gain on the yaw mode as on the others: the first step's torque is several times the
    // final one (spin-up lead × compensation gain).
    let first = change(t_without[0]) / final_torque;
    println!(
        "compensated first step {:.3}, uncompensated {first:.2}",
        t_with[0] / final_torque
    );
    assert!(
        first > 3.0,
        "uncompensated first-step torque / final = {first}"
    );
}
