//! Closed-loop checks of the position loop and the relaxed-hover mode against a rigid body
//! written out here (quaternion + Euler's equations, RK4; rotors of eq. (6) typed in), not the
//! crate's model: hold a position with four rotors, lose rotor 4, detect it from the rotor
//! speeds, spin up and hold altitude and position, and settle on the computed equilibrium.

use ftsta_control::allocation::AllocationMode;
use ftsta_control::position::{HorizontalReference, OuterLoop};
use ftsta_control::relaxed_hover::{equilibrium, RelaxedHoverConfig};
use ftsta_control::supervisor::{FlightMode, Supervisor, SupervisorConfig, SupervisorState};
use ftsta_control::{ControllerConfig, ControllerInputs, FlightController, VehicleParams};

/// Rigid body: position, velocity (world, z up), unit quaternion body → world, body rates.
#[derive(Clone, Copy)]
struct Body {
    p: [f64; 3],
    v: [f64; 3],
    q: [f64; 4],
    w: [f64; 3],
}

/// Body → world rotation of the quaternion `[w, x, y, z]`, from nalgebra (a third-party
/// implementation, not the crate's).
fn rot(q: [f64; 4]) -> [[f64; 3]; 3] {
    let [w, x, y, z] = q;
    let r = nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, x, y, z))
        .to_rotation_matrix();
    std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)]))
}

fn euler(q: [f64; 4]) -> [f64; 3] {
    let r = rot(q);
    [
        r[2][1].atan2(r[2][2]),
        -r[2][0].clamp(-1.0, 1.0).asin(),
        r[1][0].atan2(r[0][0]),
    ]
}

fn derivative(p: &VehicleParams, b: &Body, w_rot: &[f64; 4], gamma: f64, force: [f64; 3]) -> Body {
    let l = p.arm_length;
    let t = w_rot.map(|x| p.thrust_coefficient * x * x);
    let spin = [1.0, -1.0, 1.0, -1.0];
    let tau = [
        -l * t[1] + l * t[3],
        l * t[0] - l * t[2],
        (0..4)
            .map(|i| -spin[i] * p.drag_coefficient * w_rot[i] * w_rot[i])
            .sum::<f64>(),
    ];
    let h: f64 = (0..4).map(|i| spin[i] * p.rotor_inertia * w_rot[i]).sum();
    let r = rot(b.q);
    let f: f64 = t.iter().sum();
    let a = [0, 1, 2]
        .map(|i| r[i][2] * f / p.mass + force[i] / p.mass - if i == 2 { p.gravity } else { 0.0 });
    let [wx, wy, wz] = b.w;
    let (ix, iy, iz) = (p.inertia_x, p.inertia_y, p.inertia_z);
    let wd = [
        (tau[0] - (iz - iy) * wy * wz - h * wy) / ix,
        (tau[1] - (ix - iz) * wz * wx + h * wx) / iy,
        (tau[2] - (iy - ix) * wx * wy - gamma * wz) / iz,
    ];
    let [qw, qx, qy, qz] = b.q;
    let qd = [
        0.5 * (-qx * wx - qy * wy - qz * wz),
        0.5 * (qw * wx + qy * wz - qz * wy),
        0.5 * (qw * wy - qx * wz + qz * wx),
        0.5 * (qw * wz + qx * wy - qy * wx),
    ];
    Body {
        p: b.v,
        v: a,
        q: qd,
        w: wd,
    }
}

fn add(b: &Body, d: &Body, s: f64) -> Body {
    Body {
        p: [0, 1, 2].map(|i| b.p[i] + s * d.p[i]),
        v: [0, 1, 2].map(|i| b.v[i] + s * d.v[i]),
        q: [0, 1, 2, 3].map(|i| b.q[i] + s * d.q[i]),
        w: [0, 1, 2].map(|i| b.w[i] + s * d.w[i]),
    }
}

fn rk4(p: &VehicleParams, b: &Body, w_rot: &[f64; 4], gamma: f64, force: [f64; 3], h: f64) -> Body {
    let k1 = derivative(p, b, w_rot, gamma, force);
    let k2 = derivative(p, &add(b, &k1, h / 2.0), w_rot, gamma, force);
    let k3 = derivative(p, &add(b, &k2, h / 2.0), w_rot, gamma, force);
    let k4 = derivative(p, &add(b, &k3, h), w_rot, gamma, force);
    let mut n = add(
        &add(&add(&add(b, &k1, h / 6.0), &k2, h / 3.0), &k3, h / 3.0),
        &k4,
        h / 6.0,
    );
    let norm = n.q.iter().map(|x| x * x).sum::<f64>().sqrt();
    n.q = n.q.map(|x| x / norm);
    n
}

struct Trace {
    t: Vec<f64>,
    body: Vec<Body>,
    mode: Vec<FlightMode>,
    cmd: Vec<[f64; 4]>,
}

/// Flies `duration` s at 1 kHz holding (x, y, z) = (0, 0, 2) m with the position loop;
/// `lost` (index) loses all thrust from `fault_time` on; ideal motors; constant world force.
fn fly(lost: Option<usize>, fault_time: f64, gamma: f64, force: [f64; 3], duration: f64) -> Trace {
    fly_detected(lost, fault_time, gamma, force, duration, None, false, 0.0)
}

impl Trace {
    /// The index of the first sample not in normal flight; panics if there is none.
    fn first_fault_mode(&self) -> usize {
        self.mode
            .iter()
            .position(|&m| m != FlightMode::Normal)
            .expect("mode entered")
    }
}

/// As [`fly`]; with `k_ext_delay` = Some(d) the loss is not read from the rotor speeds but
/// handed over as k_ext = 0 (allocation 2) d seconds after the fault; `with_opposite` loses the
/// opposite rotor too; `assumed_yaw_damping` is the γ the loss mode assumes
/// (`total_loss.yaw_damping`, default 0).
#[allow(clippy::too_many_arguments)]
fn fly_detected(
    lost: Option<usize>,
    fault_time: f64,
    gamma: f64,
    force: [f64; 3],
    duration: f64,
    k_ext_delay: Option<f64>,
    with_opposite: bool,
    assumed_yaw_damping: f64,
) -> Trace {
    let p = VehicleParams::default();
    let mut config = ControllerConfig::default();
    if k_ext_delay.is_some() {
        config.allocation = AllocationMode::External;
    }
    let mut ctl = FlightController::new(config).unwrap();
    let sup = Supervisor::new(
        SupervisorConfig {
            outer_loop: OuterLoop::Position,
            relaxed: RelaxedHoverConfig {
                yaw_damping: assumed_yaw_damping,
                ..RelaxedHoverConfig::default()
            },
            ..SupervisorConfig::default()
        },
        &p,
    )
    .unwrap();
    let mut st = SupervisorState::default();
    let hover = p.hover_speed_squared().sqrt();
    let mut body = Body {
        p: [0.0, 0.0, 2.0],
        v: [0.0; 3],
        q: [1.0, 0.0, 0.0, 0.0],
        w: [0.0; 3],
    };
    let mut speeds = [hover; 4];
    let h = 1e-3;
    let n = (duration / h).round() as usize;
    let mut trace = Trace {
        t: vec![],
        body: vec![],
        mode: vec![],
        cmd: vec![],
    };
    for i in 0..n {
        let t = i as f64 * h;
        let mut inputs = ControllerInputs::default();
        inputs.measurements.position = body.p;
        inputs.measurements.velocity = body.v;
        inputs.measurements.euler = euler(body.q);
        inputs.measurements.body_rates = body.w;
        inputs.measurements.rotor_speeds = speeds;
        inputs.reference.value[0] = 2.0;
        if let (Some(j), Some(d)) = (lost, k_ext_delay) {
            if t + 1e-9 >= fault_time + d {
                inputs.k_ext[j] = 0.0;
            }
        }
        let (out, extra) = sup
            .step(
                &mut ctl,
                &inputs,
                &HorizontalReference::default(),
                &mut st,
                h,
            )
            .unwrap();
        speeds = out.omega_cmd;
        if let Some(j) = lost {
            if t + 1e-9 >= fault_time {
                speeds[j] = 0.0;
                if with_opposite {
                    speeds[(j + 2) % 4] = 0.0;
                }
            }
        }
        trace.t.push(t);
        trace.body.push(body);
        trace.mode.push(extra.mode);
        trace.cmd.push(out.omega_cmd);
        body = rk4(&p, &body, &speeds, gamma, force, h);
        assert!(body.p.iter().all(|x| x.is_finite()));
    }
    trace
}

#[test]
fn position_loop_holds_against_a_steady_push() {
    // 0.2 N sideways (5 % of the weight) from t = 0: the integral takes it out.
    let tr = fly(None, 0.0, 0.0, [0.2, -0.1, 0.0], 12.0);
    let last = tr.body.last().unwrap();
    // The loop's ω_n = 2 rad/s with a 1/s³ integral settles within ~8 s; 5 cm after 12 s is
    // a steady error the integral has removed (without it: F/(m k_p) = 0.13 m).
    assert!(last.p[0].hypot(last.p[1]) < 0.05, "{:?}", last.p);
    assert!((last.p[2] - 2.0).abs() < 0.01, "{:?}", last.p);
    assert!(tr.mode.iter().all(|&m| m == FlightMode::Normal));
}

#[test]
fn rotor_4_lost_in_position_hold_spins_up_and_holds_on_the_computed_equilibrium() {
    let gamma = 2.75e-3;
    let tr = fly(Some(3), 1.0, gamma, [0.0; 3], 9.0);
    // Detected from the rotor speeds within 50 ms.
    let entered = tr.t[tr.first_fault_mode()];
    assert!((1.0..=1.05).contains(&entered), "entered at {entered}");
    let mut max_excursion: f64 = 0.0;
    for (t, b) in tr.t.iter().zip(&tr.body) {
        max_excursion = max_excursion.max(b.p[0].hypot(b.p[1]));
        if *t > 4.0 {
            assert!((b.p[2] - 2.0).abs() < 0.3, "t {t}: z {}", b.p[2]);
        }
    }
    assert!(max_excursion < 2.0, "{max_excursion}");
    let last = tr.body.last().unwrap();
    assert!(last.p[0].hypot(last.p[1]) < 0.5, "{:?}", last.p);
    assert_eq!(*tr.mode.last().unwrap(), FlightMode::RelaxedHover);
    // Spin: the closed loop settles where the tilt schedule puts it; the controller's model of
    // γ is 0, so its schedule tilts the axis by the ratio of the spins (within the 1.5 cap) and
    // the steady spin is the equilibrium at that tilt and the true γ.
    let r = last.w[2];
    assert!(r < 0.0);
    let tilt = (last.w[0].hypot(last.w[1])).atan2(r.abs());
    let eq = equilibrium(&VehicleParams::default(), 3, tilt, gamma).unwrap();
    // 2 %: the loop's small residual rate errors and the orbit of the centre of mass.
    assert!(
        ((r - eq.body_rates[2]) / eq.body_rates[2]).abs() < 0.02,
        "r {r} vs {:?}",
        eq
    );
    for cmd in tr.cmd.iter().skip(3000) {
        assert!(cmd.iter().all(|&w| (0.0..=1047.2).contains(&w)));
    }
}

#[test]
fn rotor_4_lost_and_reported_50_ms_late_is_recovered() {
    // During the 50 ms the four-rotor law, unaware, rolls the vehicle towards the lost rotor
    // (≈ 5 rad/s about the axis the opposite rotor can only push further); the loss mode must
    // brake that through the gyroscopic term. Targets of the total-loss campaign: altitude
    // within 0.3 m from 3 s after the loss, excursion ≤ 2 m, ≤ 0.5 m from 8 s after.
    let (tf, gamma) = (1.0, 2.75e-3);
    let tr = fly_detected(Some(3), tf, gamma, [0.0; 3], 10.0, Some(0.05), false, 0.0);
    let entered = tr.t[tr.first_fault_mode()];
    assert!(
        (entered - (tf + 0.05)).abs() < 1.5e-3,
        "entered at {entered}"
    );
    for (t, b) in tr.t.iter().zip(&tr.body) {
        let d = b.p[0].hypot(b.p[1]);
        assert!(d < 2.0, "t {t}: excursion {d}");
        if *t > tf + 3.0 {
            assert!((b.p[2] - 2.0).abs() < 0.3, "t {t}: z {}", b.p[2]);
        }
        if *t > tf + 8.0 {
            assert!(d < 0.5, "t {t}: excursion {d}");
        }
    }
}

#[test]
fn rotor_1_lost_and_reported_200_ms_late_is_recovered() {
    // 200 ms of the unaware four-rotor law leave the vehicle rolling fast towards rotor 1, far
    // beyond what the gyroscopic braking stops at once; the a-rate target, limited continuously
    // to what the one-sided b-torque can hold (crate docs (R4)), must not chatter between the
    // axis loop and the braking rate. Targets of the total-loss campaign: airborne, altitude
    // within 0.3 m from 3 s after the loss, excursion ≤ 2 m, ≤ 0.5 m from 8 s after. (With the
    // switching target of the earlier law the excursion reached 5.9 m.)
    let (tf, gamma) = (0.5, 2.75e-3);
    let tr = fly_detected(Some(0), tf, gamma, [0.0; 3], 10.0, Some(0.2), false, gamma);
    let entered = tr.t[tr.first_fault_mode()];
    assert!(
        (entered - (tf + 0.2)).abs() < 1.5e-3,
        "entered at {entered}"
    );
    let mut worst: f64 = 0.0;
    for (t, b) in tr.t.iter().zip(&tr.body) {
        assert!(b.p[2] > 0.0, "t {t}: on the ground, z {}", b.p[2]);
        let d = b.p[0].hypot(b.p[1]);
        worst = worst.max(d);
        if *t > tf + 3.0 {
            assert!((b.p[2] - 2.0).abs() < 0.3, "t {t}: z {}", b.p[2]);
        }
        if *t > tf + 8.0 {
            assert!(d < 0.5, "t {t}: excursion {d}");
        }
    }
    assert!(worst < 2.0, "excursion {worst} m");
}

#[test]
fn two_opposing_rotors_lost_enter_the_two_rotor_mode_and_hold_altitude_and_position() {
    // Rotors 1 and 3 stop at 1 s; detected from the rotor speeds; ideal motors (this rigid body),
    // so the mode's command lag is on. Checked against the targets of this case: entry within
    // 50 ms, altitude within 0.5 m from 3 s after the loss, within 1 m of the hold point from
    // 8 s after, and the spin in the live pair's reaction direction (+z for clockwise 2, 4), of
    // the order of the equilibrium κ m g/γ (the tilt schedule leans the axis, which changes
    // the balance: within 25 %).
    let (tf, gamma) = (1.0, 2.75e-3);
    let tr = fly_detected(Some(0), tf, gamma, [0.0; 3], 10.0, None, true, 0.0);
    let i = tr.first_fault_mode();
    assert!(tr.t[i] - tf <= 0.05, "entered at {}", tr.t[i]);
    assert!(tr.mode[i..].iter().all(|&m| m == FlightMode::TwoRotorSpin));
    for (t, b) in tr.t.iter().zip(&tr.body) {
        if *t > tf + 3.0 {
            assert!((b.p[2] - 2.0).abs() < 0.5, "t {t}: z {}", b.p[2]);
        }
        if *t > tf + 8.0 {
            let d = b.p[0].hypot(b.p[1]);
            assert!(d < 1.0, "t {t}: excursion {d}");
        }
    }
    let p = VehicleParams::default();
    let r_eq = p.drag_coefficient / p.thrust_coefficient * p.mass * p.gravity / gamma;
    let r = tr.body.last().unwrap().w[2];
    assert!(r > 0.0 && (r / r_eq - 1.0).abs() < 0.25, "r {r} vs {r_eq}");
}
