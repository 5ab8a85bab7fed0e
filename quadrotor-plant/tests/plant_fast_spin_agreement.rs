//! The rapier plant against the RK4 plant when the vehicle spins fast after losing a rotor
//! (30–300 rad/s about body z): same rotor commands, rotor 4 lost, yaw damping on; the two
//! integrators must stay together in body rates, attitude and position.

use quadrotor_plant::{
    FaultEvent, FaultKind, InitialState, OdePlant, Plant, PlantConfig, RapierPlant,
};

/// Largest differences (body rates rad/s, attitude rad as quaternion distance, position m) over
/// `duration` s at 1 kHz from spin `r0` with rotor speeds `speeds` held.
fn compare(r0: f64, q0: f64, speeds: [f64; 4], duration: f64) -> (f64, f64, f64) {
    let config = PlantConfig {
        yaw_damping: 2.75e-3,
        faults: vec![FaultEvent {
            time: 0.0,
            rotor: 4,
            kind: FaultKind::Loss,
            level: None,
        }],
        ..PlantConfig::default()
    };
    let initial = InitialState {
        position: [0.0, 0.0, 2.0],
        body_rates: [0.0, q0, r0],
        ..InitialState::default()
    };
    let mut a = RapierPlant::new(&config, &initial).unwrap();
    let mut b = OdePlant::new(&config, &initial).unwrap();
    a.set_rotor_commands(&speeds);
    b.set_rotor_commands(&speeds);
    let (mut dw, mut dq, mut dp) = (0.0f64, 0.0f64, 0.0f64);
    let n = (duration / 1e-3).round() as usize;
    for _ in 0..n {
        a.step(1e-3);
        b.step(1e-3);
        let (sa, sb) = (a.state(), b.state());
        for i in 0..3 {
            dw = dw.max((sa.body_rates[i] - sb.body_rates[i]).abs());
            dp = dp.max((sa.position[i] - sb.position[i]).abs());
        }
        // 1 − |⟨qa, qb⟩| is half the squared rotation angle between them (small angles).
        let dot: f64 = (0..4).map(|i| sa.quaternion[i] * sb.quaternion[i]).sum();
        dq = dq.max((2.0 * (1.0 - dot.abs()).max(0.0)).sqrt() * 2.0);
    }
    (dw, dq, dp)
}

#[test]
fn rapier_and_rk4_agree_in_the_relaxed_hover_spin() {
    // The steady spin with rotor 4 lost at γ = 2.75e-3 N·m·s (r ≈ −26 rad/s, q ≈ 4.6 rad/s,
    // rotors 455/341/455 rad/s, from the control library's equilibrium): open loop for 1 s.
    let (dw, dq, dp) = compare(-26.2, 4.62, [455.2, 341.2, 455.2, 0.0], 1.0);
    // Both are second order or better at 1 kHz; after 26 rad of spin the leapfrog plant's
    // phase error is ~(ω h)²/12 per step ≈ 6e-5, summed ≈ 1e-3 rad: 1e-2 rad/s and 1e-2 rad
    // leave an order of magnitude; the position (open loop, drifting) within 1 cm.
    assert!(dw < 1e-2, "body rates differ by {dw} rad/s");
    assert!(dq < 1e-2, "attitudes differ by {dq} rad");
    assert!(dp < 1e-2, "positions differ by {dp} m");
}

#[test]
fn rapier_and_rk4_agree_at_300_rad_s() {
    // A spin of 300 rad/s (ten times the relaxed-hover one) with three rotors at hover speed:
    // 0.3 s is 90 rad of rotation. Phase error grows with (ω h)²: ~8e-3 rad per 1000 steps at
    // 300 rad/s; 5e-2 rad and 0.2 rad/s bound it with margin, still far below one revolution.
    let (dw, dq, dp) = compare(300.0, 0.0, [361.5, 361.5, 361.5, 0.0], 0.3);
    assert!(dw < 0.2, "body rates differ by {dw} rad/s");
    assert!(dq < 5e-2, "attitudes differ by {dq} rad");
    assert!(dp < 1e-2, "positions differ by {dp} m");
}
