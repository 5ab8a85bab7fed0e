//! The controller library in the loop with a plant, without the FMU: the quickest way to study
//! gains or faults from Rust. Runs the paper's references (0.5·sin(0.5 t) rad on roll, pitch and
//! yaw, 1.0·sin(0.5 t) m on altitude) for 10 s at 1 kHz and prints the peak and RMS tracking
//! error per channel.
//!
//! `cargo run --release -p quadrotor-plant --example library_loop -- [ode|rapier] [k4] [alloc 0|1|2]
//!  [lambda_z k_z lambda_att k_att lambda_psi k_psi tau motor_tau estimator_motor_tau]`

use ftsta_control::{
    AllocationMode, ChannelGains, ControllerConfig, ControllerInputs, FlightController, Gains,
};
use quadrotor_plant::{build_plant, FaultEvent, FaultKind, InitialState, PlantConfig, PlantKind};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize, default: f64| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(default);
    let kind = match args.first().map(String::as_str) {
        Some("rapier") => PlantKind::Rapier,
        _ => PlantKind::Ode,
    };
    let k4 = num(1, 1.0);
    let mut config = ControllerConfig {
        allocation: match num(2, 1.0) as i32 {
            0 => AllocationMode::Nominal,
            2 => AllocationMode::External,
            _ => AllocationMode::Estimated,
        },
        ..ControllerConfig::default()
    };
    let d = config.gains;
    let att = |l, k| ChannelGains { lambda: l, k };
    config.gains = Gains {
        z: att(num(3, d.z.lambda), num(4, d.z.k)),
        phi: att(num(5, d.phi.lambda), num(6, d.phi.k)),
        theta: att(num(5, d.theta.lambda), num(6, d.theta.k)),
        psi: att(num(7, d.psi.lambda), num(8, d.psi.k)),
    };
    config.estimator.time_constant = num(9, config.estimator.time_constant);

    let mut plant_config = PlantConfig::default();
    let motor_tau = num(10, 0.0);
    if motor_tau > 0.0 {
        plant_config.motor = quadrotor_plant::MotorModel::first_order(motor_tau);
    }
    config.estimator.motor_time_constant = num(11, 0.0);
    let mut ctl = FlightController::new(config).expect("valid configuration");
    if k4 < 1.0 {
        plant_config.faults.push(FaultEvent {
            time: 0.0,
            rotor: 4,
            kind: FaultKind::Speed,
            level: Some(k4),
        });
    }
    let mut plant = build_plant(kind, &plant_config, &InitialState::default()).expect("plant");
    let (h, steps) = (1e-3, 10_000);
    let amp = [1.0, 0.5, 0.5, 0.5];
    let w = 0.5;
    let (mut peak, mut sq) = ([0.0f64; 4], [0.0f64; 4]);
    let mut saturated = 0;
    for i in 0..steps {
        let t = i as f64 * h;
        let st = plant.state();
        let mut inputs = ControllerInputs::default();
        inputs.measurements.position = st.position;
        inputs.measurements.velocity = st.velocity;
        inputs.measurements.euler = st.euler;
        inputs.measurements.body_rates = st.body_rates;
        inputs.measurements.rotor_speeds = st.rotor_speeds;
        inputs.k_ext = st.rotor_effectiveness;
        for (c, &a) in amp.iter().enumerate() {
            inputs.reference.value[c] = a * (w * t).sin();
            inputs.reference.rate[c] = a * w * (w * t).cos();
            inputs.reference.accel[c] = -a * w * w * (w * t).sin();
        }
        let values = [st.position[2], st.euler[0], st.euler[1], st.euler[2]];
        for c in 0..4 {
            let e: f64 = values[c] - inputs.reference.value[c];
            peak[c] = peak[c].max(e.abs());
            sq[c] += e * e;
        }
        let out = ctl.step(&inputs, h).expect("finite inputs");
        saturated += out.saturated as usize;
        plant.set_rotor_commands(&out.omega_cmd);
        plant.step(h);
    }
    let names = ["z", "phi", "theta", "psi"];
    for c in 0..4 {
        println!(
            "{:>6}: peak |e| {:.3} % of amplitude, rms {:.2e}",
            names[c],
            100.0 * peak[c] / amp[c],
            (sq[c] / steps as f64).sqrt()
        );
    }
    println!(
        "saturated steps: {saturated}, final k_est {:?}",
        ctl.state().estimator.k_hat
    );
}
