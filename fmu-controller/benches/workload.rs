//! A replayable per-step workload shared by the benchmarks and the no-allocation test: the
//! paper's references (0.5·sin(0.5 t) rad on φ, θ, ψ; 2 + sin(0.5 t) m on z) sampled at 1 kHz,
//! a measured state on the reference (as in tracking: the sliding variables stay at zero, so the
//! super-twisting integrals stay bounded however long the replay and the allocator takes its
//! usual exact four-rotor path; an error that jumps every step instead would ask for rotor
//! saturation every step, which is not flight), and measured rotor speeds answering the previous command with rotor 4 at √0.4 of it
//! (the paper's 60 % loss as a speed fault, which the estimator sees). The commands come from a
//! controller stepped while the table is built, so the table is what that controller would see;
//! replayed from a reset controller it reproduces the same trajectory step for step.
#![allow(dead_code)]

use ftsta_control::{ControllerConfig, ControllerInputs, FlightController};

/// Communication step, s.
pub const STEP: f64 = 1e-3;
/// Samples in one pass of the table (2 s of flight: the estimator converges within it).
pub const SAMPLES: usize = 2000;
/// Thrust effectiveness of rotor 4 in the workload.
pub const K4: f64 = 0.4;

/// The inputs of one pass, in time order.
pub fn inputs() -> Vec<ControllerInputs> {
    let mut ctl = FlightController::new(ControllerConfig::default()).expect("default config");
    let hover = ftsta_control::VehicleParams::default()
        .hover_speed_squared()
        .sqrt();
    let mut last_cmd = [hover; 4];
    let mut table = Vec::with_capacity(SAMPLES);
    let (w, amp, offset) = (0.5, [1.0, 0.5, 0.5, 0.5], [2.0, 0.0, 0.0, 0.0]);
    for i in 0..SAMPLES {
        let t = i as f64 * STEP;
        let mut inp = ControllerInputs::default();
        let (s, c) = (w * t).sin_cos();
        for ch in 0..4 {
            inp.reference.value[ch] = offset[ch] + amp[ch] * s;
            inp.reference.rate[ch] = amp[ch] * w * c;
            inp.reference.accel[ch] = -amp[ch] * w * w * s;
        }
        let r = &inp.reference;
        inp.measurements.position = [0.0, 0.0, r.value[0]];
        inp.measurements.velocity = [0.0, 0.0, r.rate[0]];
        inp.measurements.euler = [r.value[1], r.value[2], r.value[3]];
        // Body rates of the reference Euler-angle rates (ZYX), what a gyro reads on it.
        let (phi, th) = (r.value[1], r.value[2]);
        let (phid, thd, psid) = (r.rate[1], r.rate[2], r.rate[3]);
        inp.measurements.body_rates = [
            phid - th.sin() * psid,
            phi.cos() * thd + phi.sin() * th.cos() * psid,
            -phi.sin() * thd + phi.cos() * th.cos() * psid,
        ];
        let mut speeds = last_cmd;
        speeds[3] *= K4.sqrt();
        inp.measurements.rotor_speeds = speeds;
        let out = ctl.step(&inp, STEP).expect("finite workload");
        last_cmd = out.omega_cmd;
        table.push(inp);
    }
    table
}

/// The FMU's 32 inputs of one sample, in the order of `INPUT_NAMES`.
pub fn as_fmu_inputs(inp: &ControllerInputs) -> [f64; 32] {
    let m = &inp.measurements;
    let r = &inp.reference;
    let mut v = [0.0; 32];
    v[0..3].copy_from_slice(&m.position);
    v[3..6].copy_from_slice(&m.velocity);
    v[6..9].copy_from_slice(&m.euler);
    v[9..12].copy_from_slice(&m.body_rates);
    v[12..16].copy_from_slice(&m.rotor_speeds);
    v[16..20].copy_from_slice(&r.value);
    v[20..24].copy_from_slice(&r.rate);
    v[24..28].copy_from_slice(&r.accel);
    v[28..32].copy_from_slice(&inp.k_ext);
    v
}

/// Value references of the first `N` Real variables of `causality`, in table order (the order of
/// [`as_fmu_inputs`] for the inputs), taken from the one variable table.
fn real_value_references<const N: usize>(causality: fmi2_export::Causality) -> [u32; N] {
    use fmi2_export::{Model, VarType};
    let vrs: Vec<u32> = fmu_controller::model::FtStaController::variables()
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == causality && v.value.var_type() == VarType::Real)
        .map(|(i, _)| i as u32)
        // The paper's contract comes first; rows appended later (position references) are
        // not part of this workload.
        .take(N)
        .collect();
    vrs.try_into().unwrap_or_else(|v: Vec<u32>| {
        panic!("expected {N} Real variables, the table has {}", v.len())
    })
}

/// [`inputs`] as the FMU's input vectors ([`as_fmu_inputs`]), one per step.
pub fn fmu_inputs() -> Vec<[f64; 32]> {
    inputs().iter().map(as_fmu_inputs).collect()
}

/// Value references of the 32 inputs, in the order of [`as_fmu_inputs`].
pub fn input_value_references() -> [u32; 32] {
    real_value_references(fmi2_export::Causality::Input)
}

/// Value references of the 16 Real outputs read per step.
pub fn output_value_references() -> [u32; 16] {
    real_value_references(fmi2_export::Causality::Output)
}

/// Value reference of `name` in the FMU's variable table (value reference = index).
pub fn value_reference(name: &str) -> u32 {
    use fmi2_export::Model;
    fmu_controller::model::FtStaController::variables()
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("`{name}` is not a variable of the FMU")) as u32
}
