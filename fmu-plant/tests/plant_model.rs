//! QuadrotorPlant.fmu's model against the plant library it wraps, its FMU states, and its
//! refusals, through the variable table (by name, as an importer sees it).
//!
//! - Wrapping: the FMU stepped with a command sequence equals the library's `RapierPlant` (and
//!   `OdePlant` with `plant` = 1) stepped with the same sequence, bit for bit, on every output
//!   (an independent construction of the same plant: a wrong row, index or unit shows);
//! - Noise: with sensor noise the outputs equal the library's `SensorModel` on the library's
//!   state, draw for draw (one draw at initialization, one per step);
//! - FMU states: saved after 300 steps (in memory and serialized), the plant continued 300
//!   steps and restored continues identically to the bit — with ground contact in the world;
//! - Refusals: an invalid configuration is refused at fmi2ExitInitializationMode with the name
//!   of the field and the allowed range.
//! - Descriptions: the committed `modelDescription/QuadrotorPlant/modelDescription.xml`, its FMI 3.0
//!   counterpart and the FMI 3.0 interface contract are what the variable table generates (with
//!   the committed files' own dates): a table change without `cargo xtask model-description`
//!   fails here.

use fmi2_export::Model;
use quadrotor_plant::{
    FaultEvent, FaultKind, InitialState, OdePlant, Plant, PlantConfig, PlantState, RapierPlant,
    SensorModel, SensorNoise,
};

mod common;
use common::{get, outputs, set, M};

fn library_outputs(s: &PlantState) -> [f64; 20] {
    let mut o = [0.0; 20];
    o[..3].copy_from_slice(&s.position);
    o[3..6].copy_from_slice(&s.velocity);
    o[6..9].copy_from_slice(&s.euler);
    o[9..12].copy_from_slice(&s.body_rates);
    o[12..16].copy_from_slice(&s.rotor_speeds);
    o[16..20].copy_from_slice(&s.rotor_effectiveness);
    o
}

fn fmu_outputs(m: &M) -> [f64; 20] {
    outputs().map(|n| get(m, n))
}

/// The FMI layer's bulk path reads and writes the model's Real blocks instead of the rows: every
/// block element must be its row's value to the bit (a block copied at the wrong place or left
/// behind by one of the model's writers shows), and no block may be ignored by the layer.
fn assert_blocks_are_rows(m: &M, at: &str) {
    fmi2_export::instance::check_real_blocks::<M>().unwrap();
    assert_eq!(M::real_blocks().len(), 2, "commands and outputs");
    if let Err(e) = fmi2_export::instance::check_real_blocks_match_rows(m) {
        panic!("{at}: {e}");
    }
}

/// A command sequence that rolls, pitches and yaws the vehicle (not a hover).
fn command(i: usize, hover: f64) -> [f64; 4] {
    let t = i as f64 * 1e-3;
    let d = 20.0 * (3.0 * t).sin();
    [hover + d, hover - 0.5 * d, hover + 0.3 * d, hover - d + 5.0]
}

/// The scenario both sides are configured with: 1.5 m up, tilted, a speed fault on rotor 3 at
/// 0.1 s and a loss of rotor 1 at 0.4 s, yaw damping.
fn library_config() -> (PlantConfig, InitialState) {
    let config = PlantConfig {
        faults: vec![
            FaultEvent {
                time: 0.1,
                rotor: 3,
                kind: FaultKind::Speed,
                level: Some(0.6),
            },
            FaultEvent {
                time: 0.4,
                rotor: 1,
                kind: FaultKind::Loss,
                level: None,
            },
        ],
        yaw_damping: 0.01,
        ..PlantConfig::default()
    };
    let initial = InitialState {
        position: [0.2, -0.1, 1.5],
        euler: [0.1, -0.05, 0.3],
        body_rates: [0.2, 0.0, -0.1],
        ..InitialState::default()
    };
    (config, initial)
}

fn configured_fmu(plant_kind: i32) -> M {
    let mut m = M::new();
    for (n, v) in [
        ("fault[1].rotor", 3.0),
        ("fault[1].time", 0.1),
        ("fault[1].kind", 1.0),
        ("fault[1].level", 0.6),
        ("fault[2].rotor", 1.0),
        ("fault[2].time", 0.4),
        ("fault[2].kind", 3.0),
        ("yaw_damping", 0.01),
        ("initial.x", 0.2),
        ("initial.y", -0.1),
        ("initial.z", 1.5),
        ("initial.phi", 0.1),
        ("initial.theta", -0.05),
        ("initial.psi", 0.3),
        ("initial.p", 0.2),
        ("initial.r", -0.1),
        ("plant", plant_kind as f64),
    ] {
        set(&mut m, n, v);
    }
    m
}

fn step_fmu(m: &mut M, i: usize, hover: f64) {
    for (r, w) in command(i, hover).iter().enumerate() {
        set(m, &format!("omega_cmd[{}]", r + 1), *w);
    }
    m.do_step(i as f64 * 1e-3, 1e-3).unwrap();
}

fn compare_with_library(plant_kind: i32, library: &mut dyn Plant) {
    let mut m = configured_fmu(plant_kind);
    m.exit_initialization().unwrap();
    let hover = library.state().rotor_speeds[1];
    assert_eq!(
        fmu_outputs(&m),
        library_outputs(&library.state()),
        "initial outputs"
    );
    for i in 0..600 {
        step_fmu(&mut m, i, hover);
        library.set_rotor_commands(&command(i, hover));
        library.step(1e-3);
        let (a, b) = (fmu_outputs(&m), library_outputs(&library.state()));
        assert_eq!(a, b, "step {i}: FMU {a:?} vs library {b:?}");
        assert_blocks_are_rows(&m, &format!("step {i}"));
    }
    // The faults happened (rotor 1 lost, rotor 3 at 60 %), so the comparison covered them.
    assert_eq!(get(&m, "k_true[1]"), 0.0);
    assert_eq!(get(&m, "k_true[3]"), 0.6);
}

#[test]
fn rapier_fmu_equals_the_library_plant() {
    let (config, initial) = library_config();
    compare_with_library(0, &mut RapierPlant::new(&config, &initial).unwrap());
}

#[test]
fn rk4_fmu_equals_the_library_plant() {
    let (config, initial) = library_config();
    compare_with_library(1, &mut OdePlant::new(&config, &initial).unwrap());
}

#[test]
fn noise_is_the_library_sensor_model_draw_for_draw() {
    let (mut config, initial) = library_config();
    config.sensor_noise = SensorNoise {
        position: 0.01,
        velocity: 0.02,
        euler: 0.003,
        body_rates: 0.004,
        rotor_speeds: 5.0,
    };
    let mut m = configured_fmu(0);
    for (n, v) in [
        ("sensor_noise.position", 0.01),
        ("sensor_noise.velocity", 0.02),
        ("sensor_noise.euler", 0.003),
        ("sensor_noise.body_rates", 0.004),
        ("sensor_noise.rotor_speeds", 5.0),
        ("seed", 77.0),
    ] {
        set(&mut m, n, v);
    }
    m.exit_initialization().unwrap();
    let mut plant = RapierPlant::new(&config, &initial).unwrap();
    let mut sensors = SensorModel::new(&config.sensor_noise, 77);
    let hover = plant.state().rotor_speeds[1];
    let truth = plant.state();
    assert_eq!(
        fmu_outputs(&m)[..16],
        library_outputs(&sensors.measure(&truth))[..16]
    );
    for i in 0..100 {
        step_fmu(&mut m, i, hover);
        plant.set_rotor_commands(&command(i, hover));
        plant.step(1e-3);
        let truth = plant.state();
        let measured = sensors.measure(&truth);
        assert_eq!(
            fmu_outputs(&m)[..16],
            library_outputs(&measured)[..16],
            "step {i}"
        );
        // k_true is the truth, not a measurement.
        assert_eq!(fmu_outputs(&m)[16..], library_outputs(&truth)[16..]);
    }
    // And the noise is there: the measured altitude is not the true one.
    assert_ne!(get(&m, "z"), plant.state().position[2]);
}

#[test]
fn fmu_state_rolls_the_plant_back_to_the_bit() {
    let mut m = configured_fmu(0);
    // Start low with a ground plane, so the continuation includes contacts.
    set(&mut m, "ground", 1.0);
    set(&mut m, "initial.z", 0.3);
    set(&mut m, "initial.phi", 0.0);
    set(&mut m, "initial.theta", 0.0);
    set(&mut m, "sensor_noise.position", 0.001);
    m.exit_initialization().unwrap();
    let hover = get(&m, "omega_meas[2]");
    // Low thrust: it sinks onto the ground within the second half.
    let weak = 0.7 * hover;
    for i in 0..300 {
        step_fmu(&mut m, i, weak);
    }
    let in_memory = m.clone();
    let mut bytes = Vec::new();
    m.save(&mut bytes);
    let mut continued = Vec::new();
    for i in 300..900 {
        step_fmu(&mut m, i, weak);
        continued.push(fmu_outputs(&m));
    }
    assert_eq!(
        get(&m, "crashed"),
        1.0,
        "the continuation must reach the ground"
    );
    for mut restored in [in_memory, M::load(&bytes).unwrap()] {
        assert_blocks_are_rows(&restored, "restored");
        for (k, i) in (300..900).enumerate() {
            step_fmu(&mut restored, i, weak);
            assert_eq!(
                fmu_outputs(&restored),
                continued[k],
                "step {i} after restoring"
            );
        }
    }
}

#[test]
fn corrupted_state_bytes_are_refused() {
    let mut m = configured_fmu(0);
    m.exit_initialization().unwrap();
    let mut bytes = Vec::new();
    m.save(&mut bytes);
    assert!(M::load(&bytes[..bytes.len() / 2]).is_err());
    let mut longer = bytes.clone();
    longer.push(0);
    let e = M::load(&longer).err().unwrap();
    assert!(e.contains("trailing"), "{e}");
}

#[test]
fn invalid_configurations_name_the_field() {
    let cases: [(&[(&str, f64)], &str); 4] = [
        (
            &[("ground", 1.0), ("initial.z", 0.0)],
            "initial_state.position[2]",
        ),
        (
            &[("fault[2].rotor", 2.0), ("fault[2].time", f64::NAN)],
            "faults[0].time",
        ),
        (
            &[("motor.kind", 1.0), ("motor.time_constant", 0.0)],
            "motor.time_constant",
        ),
        (&[("mass", -1.0)], "params.mass"),
    ];
    for (settings, field) in cases {
        let mut m = M::new();
        for (n, v) in settings {
            set(&mut m, n, *v);
        }
        let e = m
            .exit_initialization()
            .err()
            .unwrap_or_else(|| panic!("{settings:?} accepted"));
        assert!(e.contains(field), "{settings:?}: {e}");
    }
}

#[test]
fn first_step_at_zero_command_is_a_free_fall_step() {
    // fmpy's SSP master sends 0.0 to every input before any value moved.
    let mut m = M::new();
    set(&mut m, "initial.z", 2.0);
    m.exit_initialization().unwrap();
    m.do_step(0.0, 1e-3).unwrap();
    let dz = get(&m, "z") - 2.0;
    let g = get(&m, "gravity");
    // Free fall over one step, g h²/2, to 1e-9 m (rapier's semi-implicit step gives g h², the
    // plant's half-step correction brings it to the exact value; both ≪ 1e-9 off).
    assert!((dz + 0.5 * g * 1e-6).abs() < 1e-9, "dz = {dz}");
    assert_eq!(get(&m, "omega_meas[1]"), 0.0);
}

/// `computation_delay_steps` = 3: the FMU stepped with the command sequence equals the library
/// plant stepped with the same sequence three steps late (the initial rotor speeds before the
/// first command arrives), bit for bit — the host's built-in master's delay, built here by
/// hand. An FMU state taken mid-run holds the commands in flight: restored, the run continues
/// to the bit.
#[test]
fn a_computation_delay_holds_each_command_for_that_many_steps() {
    const DELAY: usize = 3;
    let (config, initial) = library_config();
    let mut library = OdePlant::new(&config, &initial).unwrap();
    let mut m = configured_fmu(1);
    set(&mut m, "computation_delay_steps", DELAY as f64);
    m.exit_initialization().unwrap();
    let initial_speeds = library.state().rotor_speeds;
    let hover = initial_speeds[1];
    let mut saved = Vec::new();
    let mut after_save = Vec::new();
    for i in 0..400 {
        if i == 200 {
            m.save(&mut saved);
        }
        step_fmu(&mut m, i, hover);
        let acting = match i.checked_sub(DELAY) {
            Some(j) => command(j, hover),
            None => initial_speeds,
        };
        library.set_rotor_commands(&acting);
        library.step(1e-3);
        let (a, b) = (fmu_outputs(&m), library_outputs(&library.state()));
        assert_eq!(a, b, "step {i}: FMU {a:?} vs delayed library {b:?}");
        if i >= 200 {
            after_save.push(a);
        }
    }
    // Without the delay the same commands give another trajectory: the delay is applied.
    let mut undelayed = configured_fmu(1);
    undelayed.exit_initialization().unwrap();
    for i in 0..400 {
        step_fmu(&mut undelayed, i, hover);
    }
    assert_ne!(fmu_outputs(&undelayed), fmu_outputs(&m));

    let mut restored = M::load(&saved).unwrap();
    for (k, expected) in after_save.iter().enumerate() {
        step_fmu(&mut restored, 200 + k, hover);
        assert_eq!(
            &fmu_outputs(&restored),
            expected,
            "restored, step {}",
            200 + k
        );
    }
}

#[test]
fn committed_descriptions_and_interface_match_the_table() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let fmi2 = "modelDescription/QuadrotorPlant/modelDescription.xml";
    if let Err(e) =
        fmi2_export::describe::check_committed::<fmu_plant::QuadrotorPlantModel>(&root, fmi2)
    {
        panic!("{e}");
    }
}
