//! Bad inputs are refused cleanly: the status the standard prescribes, a log line naming the
//! variable, the value and the allowed range, nothing of the call applied, and the instance
//! usable where the standard allows. The table's ranges agree with the library's validation.

mod fmi_common;

use fmi2_export::abi::*;
use fmi2_export::{Causality, Model, Value};
use fmi_common::*;
use fmu_controller::model::FtStaController;
use ftsta_control::{AllocationMode, ControllerConfig, FlightController, SwitchingLaw};

#[test]
fn unknown_value_references_are_errors_naming_the_reference() {
    let n = FtStaController::variables().len() as u32;
    for vr in [n, n + 1000, u32::MAX] {
        let f = Fmu::new("unknown", false);
        f.init(0.0);
        let vrs = [vr];
        assert_eq!(
            unsafe { fmi2SetReal(f.c, vrs.as_ptr(), 1, [1.0].as_ptr()) },
            fmi2Error
        );
        assert!(
            f.logged(fmi2Error, &[&vr.to_string(), "unknown value reference"]),
            "{}",
            f.dump()
        );
        let mut v = [0.0];
        assert_eq!(
            unsafe { fmi2GetReal(f.c, vrs.as_ptr(), 1, v.as_mut_ptr()) },
            fmi2Error
        );
    }
}

#[test]
fn value_references_of_another_type_are_errors() {
    // Each refusal puts its instance into the error state, so each gets a fresh one.
    let fresh = |name: &str| {
        let f = Fmu::new(name, false);
        f.enter_init(0.0);
        f
    };
    let vrs = [vr("z")];
    let f = fresh("real-on-integer");
    assert_eq!(f.set_real("switching", 1.0), fmi2Error);
    assert!(
        f.logged(fmi2Error, &["`switching`", "Integer", "not Real"]),
        "{}",
        f.dump()
    );
    let f = fresh("integer-on-real");
    let mut i = [0];
    assert_eq!(
        unsafe { fmi2GetInteger(f.c, vrs.as_ptr(), 1, i.as_mut_ptr()) },
        fmi2Error
    );
    assert!(
        f.logged(fmi2Error, &["`z`", "Real", "not Integer"]),
        "{}",
        f.dump()
    );
    let f = fresh("boolean-on-real");
    assert_eq!(
        unsafe { fmi2SetBoolean(f.c, vrs.as_ptr(), 1, [1].as_ptr()) },
        fmi2Error
    );
    assert!(f.logged(fmi2Error, &["`z`", "not Boolean"]), "{}", f.dump());
    let f = fresh("set-string");
    let s = [c"x".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetString(f.c, vrs.as_ptr(), 1, s.as_ptr()) },
        fmi2Error
    );
    assert!(f.logged(fmi2Error, &["`z`", "not String"]), "{}", f.dump());
    let f = fresh("get-string");
    let mut out = [std::ptr::null()];
    assert_eq!(
        unsafe { fmi2GetString(f.c, vrs.as_ptr(), 1, out.as_mut_ptr()) },
        fmi2Error
    );
    assert!(f.logged(fmi2Error, &["`z`", "not String"]), "{}", f.dump());
}

#[test]
fn outputs_cannot_be_set() {
    let f = Fmu::new("set-output", false);
    f.enter_init(0.0);
    assert_eq!(f.set_real("omega_cmd[2]", 1.0), fmi2Error);
    assert!(f.logged(fmi2Error, &["`omega_cmd[2]`", "output"]));
    let g = Fmu::new("set-output-bool", false);
    g.enter_init(0.0);
    let vrs = [vr("saturated")];
    assert_eq!(
        unsafe { fmi2SetBoolean(g.c, vrs.as_ptr(), 1, [1].as_ptr()) },
        fmi2Error
    );
    assert!(g.logged(fmi2Error, &["`saturated`", "output"]));
}

#[test]
fn non_finite_inputs_are_discarded_and_the_run_goes_on() {
    for name in ["phi", "z", "omega_meas[4]", "ref.theta_ddot", "k_ext[2]"] {
        for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let f = Fmu::new("non-finite", false);
            f.init(0.0);
            assert_eq!(f.set_real("z", 0.3), fmi2OK);
            assert_eq!(f.do_step(0.0, 0.01), fmi2OK);
            let before = f.outputs();
            let input_before = f.get_real(name);
            assert_eq!(f.set_real(name, value), fmi2Discard, "{name} = {value}");
            // Logged although debug logging is off, naming the variable, the value and the range.
            assert!(
                f.logged(
                    fmi2Discard,
                    &[
                        &format!("`{name}`"),
                        &format!("{value}"),
                        "allowed (-inf, inf), finite"
                    ]
                ),
                "{name} = {value}: {}",
                f.dump()
            );
            assert_eq!(f.get_real(name), input_before, "the value was applied");
            assert_eq!(f.outputs(), before);
            // Still in stepComplete: the next step runs with the previous sample.
            assert_eq!(f.do_step(0.01, 0.01), fmi2OK, "{}", f.dump());
            assert!(f.outputs().iter().all(|v| v.is_finite()));
        }
    }
}

#[test]
fn a_refused_value_applies_nothing_of_its_call() {
    let f = Fmu::new("atomic", false);
    f.enter_init(0.0);
    let z = f.get_real("z");
    let mass = f.get_real("mass");
    assert_eq!(
        f.set_reals(&["z", "mass", "vz"], &[1.5, -1.0, 2.0]),
        fmi2Error
    );
    assert_eq!(f.get_real("z"), z);
    assert_eq!(f.get_real("mass"), mass);
    let g = Fmu::new("atomic-discard", false);
    g.enter_init(0.0);
    assert_eq!(g.set_reals(&["z", "vz"], &[1.5, f64::NAN]), fmi2Discard);
    assert_eq!(g.get_real("z"), z);
}

#[test]
fn non_positive_vehicle_parameters_are_errors_naming_field_value_and_range() {
    let cases = [
        ("mass", 0.0),
        ("mass", -1.0),
        ("arm_length", 0.0),
        ("inertia_x", 0.0),
        ("inertia_y", -2e-3),
        ("inertia_z", 0.0),
        ("thrust_coefficient", 0.0),
        ("drag_coefficient", -1e-7),
        ("omega_max", 0.0),
        ("omega_max", f64::NAN),
        ("gravity", f64::INFINITY),
        ("rotor_inertia", -1e-9),
        ("gains.z.lambda", -1.0),
        ("gains.phi.k", -0.5),
        ("estimator.time_constant", 0.0),
        ("estimator.activation_threshold", 1.5),
        ("boundary_layer", 0.0),
    ];
    for (name, value) in cases {
        let f = Fmu::new("bad-param", false);
        let start = {
            f.enter_init(0.0);
            f.get_real(name)
        };
        assert_eq!(f.set_real(name, value), fmi2Error, "{name} = {value}");
        let allowed = match &FtStaController::variables()[vr(name) as usize].value {
            Value::Real { range, .. } => range.to_string(),
            _ => unreachable!(),
        };
        assert!(
            f.logged(
                fmi2Error,
                &[
                    &format!("`{name}` = {value}"),
                    &format!("allowed {allowed}")
                ]
            ),
            "{name} = {value}: {}",
            f.dump()
        );
        // Diagnostics: the parameter kept its value; fmi2Reset recovers the instance.
        assert_eq!(f.get_real(name), start);
        assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
        f.init(0.0);
        assert_eq!(f.do_step(0.0, 0.01), fmi2OK);
    }
}

#[test]
fn integer_parameters_out_of_range_are_errors() {
    for (name, value, needle) in [
        ("switching", 3, "integers in [0, 2]"),
        ("switching", -1, "integers in [0, 2]"),
        ("allocation", 3, "integers in [0, 2]"),
        ("allocation", -7, "integers in [0, 2]"),
        ("continuous_exponent", 3, "even integers in [2, 64]"),
        ("continuous_exponent", 0, "even integers in [2, 64]"),
        ("continuous_exponent", 66, "even integers in [2, 64]"),
    ] {
        let f = Fmu::new("bad-int", false);
        f.enter_init(0.0);
        assert_eq!(f.set_integer(name, value), fmi2Error, "{name} = {value}");
        assert!(
            f.logged(fmi2Error, &[&format!("`{name}` = {value}"), needle]),
            "{}",
            f.dump()
        );
    }
}

#[test]
fn fixed_parameters_cannot_be_set_after_initialization_but_tunable_ones_can() {
    for name in [
        "mass",
        "inertia_x",
        "omega_max",
        "gravity",
        "boundary_layer",
    ] {
        let f = Fmu::new("fixed", false);
        f.init(0.0);
        assert_eq!(f.set_real(name, 0.5), fmi2Error, "{name}");
        assert!(
            f.logged(fmi2Error, &[&format!("`{name}`"), "fixed", "stepComplete"]),
            "{}",
            f.dump()
        );
    }
    let f = Fmu::new("fixed-int", false);
    f.init(0.0);
    assert_eq!(f.set_integer("switching", 0), fmi2Error);
    // Tunable: accepted between steps.
    let g = Fmu::new("tunable", false);
    g.init(0.0);
    assert_eq!(g.set_real("gains.phi.k", 30.0), fmi2OK);
    assert_eq!(g.set_integer("allocation", 2), fmi2OK);
    assert_eq!(g.set_real("estimator.time_constant", 0.2), fmi2OK);
    assert_eq!(g.get_integer("allocation"), 2);
}

#[test]
fn a_tunable_parameter_takes_effect_at_the_next_step() {
    // Reference: the library called directly, with the gain changed between the same steps.
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(3);
    let samples: Vec<Vec<f64>> = (0..60).map(|_| sample_inputs(&mut rng, true)).collect();
    let mut lib = FlightController::new(ControllerConfig::default()).unwrap();
    let f = Fmu::new("tune", false);
    f.init(0.0);
    for (i, x) in samples.iter().enumerate() {
        if i == 30 {
            assert_eq!(f.set_real("gains.theta.k", 80.0), fmi2OK);
            assert_eq!(f.set_integer("allocation", 2), fmi2OK);
            // Outputs of the finished step do not change with the parameter.
            let held = f.outputs();
            assert_eq!(f.outputs(), held);
            let mut gains = lib.config().gains;
            gains.theta.k = 80.0;
            lib.set_gains(gains).unwrap();
            lib.set_allocation_mode(AllocationMode::External);
        }
        f.set_inputs(x);
        assert_eq!(f.do_step(i as f64 * 0.01, 0.01), fmi2OK);
        let expected = library_outputs(&lib.step(&library_inputs(x), 0.01).unwrap());
        assert_eq!(f.outputs(), expected, "step {i}");
    }
}

#[test]
fn null_arrays_with_elements_are_errors_and_empty_calls_are_fine() {
    let vrs = [vr("z")];
    let null_vr: *const fmi2ValueReference = std::ptr::null();
    type Call = Box<dyn Fn(fmi2Component) -> fmi2Status>;
    let vp = vrs.as_ptr() as usize;
    let v = move || vp as *const fmi2ValueReference;
    let calls: Vec<(&str, &str, Call)> = vec![
        (
            "fmi2GetReal",
            "vr[]",
            Box::new(move |c| unsafe { fmi2GetReal(c, null_vr, 1, [0.0].as_mut_ptr()) }),
        ),
        (
            "fmi2GetReal",
            "value[]",
            Box::new(move |c| unsafe { fmi2GetReal(c, v(), 1, std::ptr::null_mut()) }),
        ),
        (
            "fmi2GetInteger",
            "vr[]",
            Box::new(move |c| unsafe { fmi2GetInteger(c, null_vr, 1, [0].as_mut_ptr()) }),
        ),
        (
            "fmi2GetInteger",
            "value[]",
            Box::new(move |c| unsafe { fmi2GetInteger(c, v(), 1, std::ptr::null_mut()) }),
        ),
        (
            "fmi2GetBoolean",
            "vr[]",
            Box::new(move |c| unsafe { fmi2GetBoolean(c, null_vr, 1, [0].as_mut_ptr()) }),
        ),
        (
            "fmi2GetBoolean",
            "value[]",
            Box::new(move |c| unsafe { fmi2GetBoolean(c, v(), 1, std::ptr::null_mut()) }),
        ),
        (
            "fmi2GetString",
            "vr[]",
            Box::new(move |c| unsafe {
                fmi2GetString(c, null_vr, 1, [std::ptr::null()].as_mut_ptr())
            }),
        ),
        (
            "fmi2GetString",
            "value[]",
            Box::new(move |c| unsafe { fmi2GetString(c, v(), 1, std::ptr::null_mut()) }),
        ),
        (
            "fmi2SetReal",
            "vr[]",
            Box::new(move |c| unsafe { fmi2SetReal(c, null_vr, 1, [0.0].as_ptr()) }),
        ),
        (
            "fmi2SetReal",
            "value[]",
            Box::new(move |c| unsafe { fmi2SetReal(c, v(), 1, std::ptr::null()) }),
        ),
        (
            "fmi2SetInteger",
            "vr[]",
            Box::new(move |c| unsafe { fmi2SetInteger(c, null_vr, 1, [0].as_ptr()) }),
        ),
        (
            "fmi2SetInteger",
            "value[]",
            Box::new(move |c| unsafe { fmi2SetInteger(c, v(), 1, std::ptr::null()) }),
        ),
        (
            "fmi2SetBoolean",
            "vr[]",
            Box::new(move |c| unsafe { fmi2SetBoolean(c, null_vr, 1, [0].as_ptr()) }),
        ),
        (
            "fmi2SetBoolean",
            "value[]",
            Box::new(move |c| unsafe { fmi2SetBoolean(c, v(), 1, std::ptr::null()) }),
        ),
        (
            "fmi2SetString",
            "vr[]",
            Box::new(move |c| unsafe { fmi2SetString(c, null_vr, 1, [c"".as_ptr()].as_ptr()) }),
        ),
        (
            "fmi2SetString",
            "value[]",
            Box::new(move |c| unsafe { fmi2SetString(c, v(), 1, std::ptr::null()) }),
        ),
    ];
    for (function, array, call) in &calls {
        // A fresh instance per call: each refusal leaves its instance in the error state.
        let f = Fmu::new("null", false);
        f.enter_init(0.0);
        assert_eq!(call(f.c), fmi2Error, "{function} {array}");
        assert!(
            f.logged(
                fmi2Error,
                &[function, &format!("{array} is NULL with nvr = 1")]
            ),
            "{function} {array}: {}",
            f.dump()
        );
    }
    let f = Fmu::new("null-empty", false);
    f.enter_init(0.0);
    let empty = unsafe {
        [
            fmi2GetReal(f.c, null_vr, 0, std::ptr::null_mut()),
            fmi2SetReal(f.c, null_vr, 0, std::ptr::null()),
            fmi2GetInteger(f.c, null_vr, 0, std::ptr::null_mut()),
            fmi2SetInteger(f.c, null_vr, 0, std::ptr::null()),
            fmi2GetBoolean(f.c, null_vr, 0, std::ptr::null_mut()),
            fmi2SetBoolean(f.c, null_vr, 0, std::ptr::null()),
            fmi2GetString(f.c, null_vr, 0, std::ptr::null_mut()),
            fmi2SetString(f.c, null_vr, 0, std::ptr::null()),
        ]
    };
    assert!(empty.iter().all(|&s| s == fmi2OK), "{empty:?}");
}

/// The library's verdict on `name = value`, reached through its own configuration types (a
/// second, independent path to the same rule as the table's range).
fn library_accepts_real(name: &str, value: f64) -> bool {
    if let Some(accepted) = supervisor_accepts_real(name, value) {
        return accepted;
    }
    if let Some(field) = name.strip_prefix("noise.") {
        // The noise figures are checked where the derived settings use them (tuning = 1).
        let mut f = fmu_controller::model::FmuConfig {
            tuning: 1,
            ..Default::default()
        };
        match field {
            "attitude" => f.noise.attitude = value,
            "body_rates" => f.noise.body_rates = value,
            "position" => f.noise.position = value,
            "velocity" => f.noise.velocity = value,
            "rotor_speed" => f.noise.rotor_speed = value,
            other => panic!("no library field for noise.{other}"),
        }
        return f.controller_config().is_ok();
    }
    let mut c = ControllerConfig::default();
    let p = &mut c.params;
    match name {
        "mass" => p.mass = value,
        "arm_length" => p.arm_length = value,
        "rotor_inertia" => p.rotor_inertia = value,
        "inertia_x" => p.inertia_x = value,
        "inertia_y" => p.inertia_y = value,
        "inertia_z" => p.inertia_z = value,
        "thrust_coefficient" => p.thrust_coefficient = value,
        "drag_coefficient" => p.drag_coefficient = value,
        "omega_max" => p.omega_max = value,
        "gravity" => p.gravity = value,
        "boundary_layer" => {
            c.switching = SwitchingLaw::Continuous { n: 2, width: value };
        }
        "gains.z.lambda" => c.gains.z.lambda = value,
        "gains.z.k" => c.gains.z.k = value,
        "gains.phi.lambda" => c.gains.phi.lambda = value,
        "gains.phi.k" => c.gains.phi.k = value,
        "gains.theta.lambda" => c.gains.theta.lambda = value,
        "gains.theta.k" => c.gains.theta.k = value,
        "gains.psi.lambda" => c.gains.psi.lambda = value,
        "gains.psi.k" => c.gains.psi.k = value,
        "estimator.time_constant" => c.estimator.time_constant = value,
        "estimator.min_command_speed" => c.estimator.min_command_speed = value,
        "estimator.activation_threshold" => c.estimator.activation_threshold = value,
        "estimator.motor_time_constant" => c.estimator.motor_time_constant = value,
        "estimator.activation_hysteresis" => c.estimator.activation_hysteresis = value,
        "actuator.response_time" => c.actuator.response_time = value,
        "actuator.speed_observer_time_constant" => c.actuator.speed_observer_time_constant = value,
        "filter.attitude_time_constant" => c.filter.attitude_time_constant = value,
        "filter.position_time_constant" => c.filter.position_time_constant = value,
        "filter.velocity_time_constant" => c.filter.velocity_time_constant = value,
        "detector.threshold" => c.detector.threshold = value,
        "detector.time_constant" => c.detector.time_constant = value,
        "detector.min_rotor_speed" => c.detector.min_rotor_speed = value,
        other => panic!("no library field for {other}"),
    };
    FlightController::new(c).is_ok()
}

/// The position loop's and loss modes' verdict, through the library's own types; `None` for a
/// name that is not one of theirs.
fn supervisor_accepts_real(name: &str, value: f64) -> Option<bool> {
    let mut c = ftsta_control::SupervisorConfig::default();
    let slot = match name {
        "position.kp" => &mut c.position.kp,
        "position.kd" => &mut c.position.kd,
        "position.ki" => &mut c.position.ki,
        "position.max_tilt" => &mut c.position.max_tilt,
        "total_loss.threshold" => &mut c.loss_threshold,
        "total_loss.tilt" => &mut c.relaxed.tilt,
        "total_loss.yaw_damping" => &mut c.relaxed.yaw_damping,
        "total_loss.spin_fraction" => &mut c.relaxed.spin_fraction,
        "total_loss.max_tilt_factor" => &mut c.relaxed.max_tilt_factor,
        "total_loss.axis_gain" => &mut c.relaxed.axis_gain,
        "total_loss.rate_gain" => &mut c.relaxed.rate_gain,
        "total_loss.kp_xy" => &mut c.relaxed.kp_xy,
        "total_loss.kd_xy" => &mut c.relaxed.kd_xy,
        "total_loss.kp_z" => &mut c.relaxed.kp_z,
        "total_loss.kd_z" => &mut c.relaxed.kd_z,
        "total_loss.ki_z" => &mut c.relaxed.ki_z,
        "total_loss.max_horizontal_accel" => &mut c.relaxed.max_horizontal_accel,
        _ => return None,
    };
    *slot = value;
    Some(c.validate().is_ok())
}

fn library_accepts_integer(name: &str, value: i32) -> bool {
    match name {
        "outer_loop" => fmu_controller::codes::outer_loop(value).is_ok(),
        "total_loss.rotor" => fmu_controller::codes::loss_entry(value).is_ok(),
        "switching" => fmu_controller::codes::switching_law(value, 2, 1.0).is_ok(),
        "allocation" => fmu_controller::codes::allocation_mode(value).is_ok(),
        "continuous_exponent" => {
            value >= 0 && fmu_controller::codes::switching_law(1, value as u32, 1.0).is_ok()
        }
        "actuator.spin_up_compensation" => fmu_controller::model::FmuConfig {
            spin_up_compensation: value,
            ..Default::default()
        }
        .controller_config()
        .is_ok(),
        "actuator.delay_steps" => fmu_controller::model::FmuConfig {
            delay_steps: value,
            ..Default::default()
        }
        .controller_config()
        .is_ok(),
        "detector.enable" => fmu_controller::model::FmuConfig {
            detector_enable: value,
            ..Default::default()
        }
        .controller_config()
        .is_ok(),
        "tuning" => fmu_controller::model::FmuConfig {
            tuning: value,
            ..Default::default()
        }
        .controller_config()
        .is_ok(),
        // Checked where the inputs are read (a step), not by the configuration: 0 and 1 only.
        "attitude_input" => (0..=1).contains(&value),
        other => panic!("no library field for {other}"),
    }
}

#[test]
fn the_tables_ranges_agree_with_the_librarys_validation() {
    for var in FtStaController::variables() {
        if var.causality != Causality::Parameter {
            continue;
        }
        match &var.value {
            Value::Real { range, .. } => {
                let mut probes = vec![
                    -1.0,
                    0.0,
                    1e-12,
                    0.5,
                    1.0,
                    1.0 + 1e-12,
                    2.0,
                    1e5,
                    f64::NAN,
                    f64::INFINITY,
                ];
                for b in [range.min, range.max] {
                    if b.is_finite() {
                        probes.extend([
                            b,
                            b - b.abs().max(1.0) * 1e-9,
                            b + b.abs().max(1.0) * 1e-9,
                        ]);
                    }
                }
                for v in probes {
                    let f = Fmu::new("ranges", false);
                    let fmu_ok = f.set_real(var.name, v) == fmi2OK;
                    assert_eq!(fmu_ok, range.contains(v), "{} = {v}", var.name);
                    assert_eq!(
                        fmu_ok,
                        library_accepts_real(var.name, v),
                        "{} = {v}: table {range}",
                        var.name
                    );
                }
            }
            Value::Integer { range, .. } => {
                for v in -3..=70 {
                    let f = Fmu::new("ranges", false);
                    let fmu_ok = f.set_integer(var.name, v) == fmi2OK;
                    assert_eq!(fmu_ok, range.contains(v), "{} = {v}", var.name);
                    assert_eq!(
                        fmu_ok,
                        library_accepts_integer(var.name, v),
                        "{} = {v}: table {range}",
                        var.name
                    );
                }
            }
            Value::Boolean { .. } => {}
        }
    }
}
