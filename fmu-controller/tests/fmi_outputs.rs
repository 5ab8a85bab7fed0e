//! The FMU computes exactly what the library computes (a second, direct path to the same
//! controller), its declared initial dependencies are the observed ones, instances are
//! independent across threads, and a panic never crosses the C boundary.

mod fmi_common;

use std::ffi::CString;

use fmi2_export::abi::*;
use fmi2_export::{instance, Causality, IntRange, Model, RealRange, Value, Variability, Variable};
use fmi_common::*;
use fmu_controller::model::FtStaController;
use ftsta_control::{AllocationMode, ControllerConfig, FlightController, SwitchingLaw};
use rand::SeedableRng;

/// Open loop through the FMU and through the library with the same samples and steps; the
/// comparison is exact (bitwise), as both run the same arithmetic on the same values.
fn compare_open_loop(config: ControllerConfig, setup: impl Fn(&Fmu), seed: u64, k_ext: bool) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut lib = FlightController::new(config).unwrap();
    let f = Fmu::new("open-loop", false);
    f.enter_init(0.0);
    setup(&f);
    // The library's sliding-mode controller alone: random rotor speeds can read as a lost
    // rotor, which would switch the FMU to its loss mode.
    assert_eq!(f.set_integer("total_loss.rotor", -1), fmi2OK);
    let first = sample_inputs(&mut rng, k_ext);
    f.set_inputs(&first);
    // Before the first step: the evaluation of the current inputs.
    let expected = library_outputs(&lib.evaluate(&library_inputs(&first)).unwrap());
    assert_eq!(f.outputs(), expected, "initialization mode");
    unsafe { assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK, "{}", f.dump()) };
    assert_eq!(f.outputs(), expected, "after initialization");
    let mut t = 0.0;
    for i in 0..400 {
        let x = if i == 0 {
            first.clone()
        } else {
            sample_inputs(&mut rng, k_ext)
        };
        let h = [0.001, 0.004, 0.0025][i % 3];
        f.set_inputs(&x);
        assert_eq!(f.do_step(t, h), fmi2OK);
        t += h;
        let expected = library_outputs(&lib.step(&library_inputs(&x), h).unwrap());
        assert_eq!(f.outputs(), expected, "step {i}");
    }
}

#[test]
fn outputs_equal_the_library_called_directly() {
    compare_open_loop(ControllerConfig::default(), |_| {}, 1, false);
}

#[test]
fn outputs_equal_the_library_with_other_laws_and_allocations() {
    let c = ControllerConfig {
        switching: SwitchingLaw::Sign,
        allocation: AllocationMode::Nominal,
        ..Default::default()
    };
    compare_open_loop(
        c,
        |f| {
            assert_eq!(f.set_integer("switching", 0), fmi2OK);
            assert_eq!(f.set_integer("allocation", 0), fmi2OK);
        },
        2,
        false,
    );
    let mut c = ControllerConfig {
        switching: SwitchingLaw::Continuous { n: 4, width: 0.3 },
        allocation: AllocationMode::External,
        ..Default::default()
    };
    c.params.mass = 0.5;
    compare_open_loop(
        c,
        |f| {
            assert_eq!(f.set_integer("switching", 1), fmi2OK);
            assert_eq!(f.set_integer("continuous_exponent", 4), fmi2OK);
            assert_eq!(f.set_real("boundary_layer", 0.3), fmi2OK);
            assert_eq!(f.set_integer("allocation", 2), fmi2OK);
            assert_eq!(f.set_real("mass", 0.5), fmi2OK);
        },
        3,
        true,
    );
}

#[test]
fn start_values_are_the_librarys_defaults() {
    let f = Fmu::new("starts", false);
    f.enter_init(0.0);
    let c = ControllerConfig::default();
    let p = c.params;
    for (name, v) in [
        ("mass", p.mass),
        ("arm_length", p.arm_length),
        ("rotor_inertia", p.rotor_inertia),
        ("inertia_x", p.inertia_x),
        ("inertia_y", p.inertia_y),
        ("inertia_z", p.inertia_z),
        ("thrust_coefficient", p.thrust_coefficient),
        ("drag_coefficient", p.drag_coefficient),
        ("omega_max", p.omega_max),
        ("gravity", p.gravity),
        ("gains.z.lambda", c.gains.z.lambda),
        ("gains.z.k", c.gains.z.k),
        ("gains.psi.k", c.gains.psi.k),
        ("estimator.time_constant", c.estimator.time_constant),
        ("k_ext[3]", 1.0),
        ("z", 0.0),
    ] {
        assert_eq!(f.get_real(name), v, "{name}");
    }
    assert_eq!(
        f.get_integer("switching"),
        fmu_controller::codes::switching_code(&c.switching)
    );
    assert_eq!(
        f.get_integer("allocation"),
        fmu_controller::codes::allocation_code(c.allocation)
    );
    assert_eq!(f.get_integer("continuous_exponent"), 2);
}

/// Which outputs change when `known` is perturbed, in initialization mode.
fn observed_dependents(base: &dyn Fn(&Fmu), known: &str) -> Vec<&'static str> {
    let f = Fmu::new("deps", false);
    f.enter_init(0.0);
    base(&f);
    let before = f.outputs();
    let var = &FtStaController::variables()[vr(known) as usize];
    let status = match &var.value {
        Value::Real { get, .. } => {
            let _ = get;
            let v = f.get_real(known);
            // A relative change large enough to move any output above rounding, small
            // enough to stay inside every range (all Real knowns are > 0.02 in magnitude or 0).
            let new = if v == 0.0 { 0.05 } else { v * 1.1 };
            f.set_real(known, new)
        }
        Value::Integer { .. } => {
            let v = f.get_integer(known);
            let new = match known {
                "continuous_exponent" => {
                    if v == 2 {
                        4
                    } else {
                        2
                    }
                }
                "outer_loop" | "attitude_input" => 1 - v,
                // Automatic → rotor 1 forced; rotor n forced → rotor n + 1 (mod 4).
                "total_loss.rotor" => v % 4 + 1,
                _ => (v + 1) % 3,
            };
            f.set_integer(known, new)
        }
        Value::Boolean { .. } => unreachable!("no Boolean knowns"),
    };
    assert_eq!(status, fmi2OK, "{known}: {}", f.dump());
    let after = f.outputs();
    output_names()
        .into_iter()
        .zip(before.iter().zip(&after))
        .filter(|(_, (a, b))| a != b)
        .map(|(n, _)| n)
        .collect()
}

#[test]
fn initial_dependencies_are_exactly_the_observed_ones() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    // Gentle operating points (small errors and rates, rotors near hover) so the allocator is
    // not saturated and every dependency can show.
    let names = input_names();
    let points: Vec<Vec<f64>> = (0..3)
        .map(|_| {
            let x = sample_inputs(&mut rng, true);
            names
                .iter()
                .zip(x)
                .map(|(n, v)| match *n {
                    n if n.starts_with("omega_meas") || n.starts_with("k_ext") => v,
                    "z" | "ref.z" => 1.0 + 0.02 * (v - 1.0),
                    _ => 0.02 * v,
                })
                .collect()
        })
        .collect();
    // Operating points: varied inputs under each allocation and switching law, and a
    // saturating one (large attitude error) so omega_max shows.
    type Base = Box<dyn Fn(&Fmu)>;
    let mut bases: Vec<Base> = Vec::new();
    for (i, p) in points.into_iter().enumerate() {
        let p2 = p.clone();
        bases.push(Box::new(move |f: &Fmu| f.set_inputs(&p)));
        bases.push(Box::new(move |f: &Fmu| {
            f.set_inputs(&p2);
            assert_eq!(f.set_integer("allocation", 2), fmi2OK);
            // Super-twisting (the default), then the continuous law inside its boundary layer,
            // then sign: each law's own parameters get a point where they act unsaturated.
            if i > 0 {
                assert_eq!(f.set_integer("switching", (2 - i) as i32), fmi2OK);
                assert_eq!(f.set_real("boundary_layer", 1e3), fmi2OK);
            }
        }));
    }
    // Saturating points: the prioritised desaturation couples every rotor with every other
    // (unsaturated, omega_i depends only on k_i and U on no k at all).
    for (reference, value) in [("ref.phi", 1.0), ("ref.psi", 1.0), ("ref.z", 5.0)] {
        bases.push(Box::new(move |f: &Fmu| {
            assert_eq!(f.set_real(reference, value), fmi2OK);
            assert_eq!(f.set_real("omega_meas[2]", 300.0), fmi2OK);
            assert_eq!(f.set_real("p", 0.3), fmi2OK);
        }));
        // Unequal effectiveness, and one weak rotor of each pair, so that each rotor's limit is
        // the binding one somewhere (that is where the other rotors' commands depend on its k).
        for k in [
            [0.9, 0.6, 0.8, 0.7],
            [1.0, 1.0, 1.0, 0.3],
            [1.0, 0.3, 1.0, 1.0],
            [0.3, 1.0, 1.0, 1.0],
            [1.0, 1.0, 0.3, 1.0],
        ] {
            bases.push(Box::new(move |f: &Fmu| {
                assert_eq!(f.set_real(reference, value), fmi2OK);
                assert_eq!(f.set_integer("allocation", 2), fmi2OK);
                assert_eq!(
                    f.set_reals(&["k_ext[1]", "k_ext[2]", "k_ext[3]", "k_ext[4]"], &k),
                    fmi2OK
                );
            }));
        }
    }
    // The position loop and the loss modes: points where each of their knowns acts (outer
    // loop 1; rotor 4 forced lost, without and with the position loop; a rotor just above the
    // automatic-entry threshold, which the ×1.1 perturbation of the threshold crosses).
    // (outer_loop, total_loss.rotor, x, r): small errors; a spin past the tilt schedule's cap
    // (r = −40 rad/s for rotor 4, 40 for rotor 1); a position error the tilt and acceleration
    // limits cut (x = 5 m).
    for (outer, forced, x, r) in [
        (1, 0, 0.1, 0.0),
        (0, 4, 0.1, -40.0),
        (1, 4, 0.1, -40.0),
        (1, 1, 0.1, 40.0),
        (1, 0, 5.0, 0.0),
        (1, 4, 5.0, -20.0),
    ] {
        bases.push(Box::new(move |f: &Fmu| {
            assert_eq!(f.set_real("ref.phi", 0.01), fmi2OK);
            assert_eq!(f.set_real("x", x), fmi2OK);
            assert_eq!(f.set_real("vy", -0.1), fmi2OK);
            assert_eq!(f.set_real("vz", 0.2), fmi2OK);
            assert_eq!(f.set_real("r", r), fmi2OK);
            assert_eq!(f.set_integer("outer_loop", outer), fmi2OK);
            assert_eq!(f.set_integer("total_loss.rotor", forced), fmi2OK);
        }));
    }
    bases.push(Box::new(|f: &Fmu| {
        assert_eq!(f.set_integer("allocation", 2), fmi2OK);
        assert_eq!(f.set_real("k_ext[4]", 0.105), fmi2OK);
    }));
    // The quaternion input: a generic attitude (every component nonzero, so each moves every
    // angle), small rates, rotors near hover.
    bases.push(Box::new(|f: &Fmu| {
        assert_eq!(f.set_integer("attitude_input", 1), fmi2OK);
        for (n, v) in [("q.w", 0.98), ("q.x", 0.05), ("q.y", -0.04), ("q.z", 0.3)] {
            assert_eq!(f.set_real(n, v), fmi2OK);
        }
        for (n, v) in [
            ("p", 0.01),
            ("q", -0.02),
            ("r", 0.03),
            ("z", 1.0),
            ("ref.z", 1.0),
        ] {
            assert_eq!(f.set_real(n, v), fmi2OK);
        }
        for i in 1..=4 {
            assert_eq!(f.set_real(&format!("omega_meas[{i}]"), 360.0), fmi2OK);
        }
    }));
    let table = FtStaController::variables();
    let knowns: Vec<&str> = table
        .iter()
        .filter(|v| v.causality != Causality::Output)
        .map(|v| v.name)
        .collect();
    let mut seen: Vec<(&str, Vec<&str>)> = output_names()
        .into_iter()
        .map(|o| (o, Vec::new()))
        .collect();
    for base in &bases {
        for known in &knowns {
            for out in observed_dependents(base.as_ref(), known) {
                let declared = table[vr(out) as usize].initial_dependencies;
                assert!(
                    declared.contains(known),
                    "{out} changes with {known}, undeclared"
                );
                let entry = seen.iter_mut().find(|(o, _)| *o == out).unwrap();
                entry.1.push(known);
            }
        }
    }
    for (out, observed) in seen {
        // U and the saturation flag are declared with the command's dependencies: which of them
        // show depends on which desaturation stage is active (thrust is kept first, so U1 rarely
        // sees the attitude side). A superfluous dependency is conservative; only the missing
        // ones (checked above for every output) would mislead an importer.
        // The rotor commands and the mode outputs likewise: in the loss modes the lost rotor's
        // command is 0 whatever the knowns, and which loss-mode gains show depends on the
        // spin, the limits active and the rotor forced at each operating point.
        if out.starts_with("u.")
            || out == "saturated"
            || out.starts_with("omega_cmd")
            || out == "mode"
            || out == "lost_rotor"
        {
            continue;
        }
        for d in table[vr(out) as usize].initial_dependencies {
            assert!(
                observed.contains(d),
                "{out} declared to depend on {d}, never observed"
            );
        }
    }
}

#[test]
fn instances_on_several_threads_are_independent() {
    fn run(seed: u64) -> Vec<Vec<f64>> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let f = Fmu::new(&format!("thread{seed}"), false);
        f.init(0.0);
        (0..2000)
            .map(|i| {
                f.set_inputs(&sample_inputs(&mut rng, false));
                assert_eq!(f.do_step(i as f64 * 0.001, 0.001), fmi2OK);
                f.outputs()
            })
            .collect()
    }
    let sequential: Vec<_> = (0..4).map(run).collect();
    let threads: Vec<_> = (0..4).map(|s| std::thread::spawn(move || run(s))).collect();
    for (s, t) in threads.into_iter().enumerate() {
        assert_eq!(t.join().unwrap(), sequential[s], "thread {s}");
    }
    assert_ne!(
        sequential[0], sequential[1],
        "different inputs must give different runs"
    );
}

/// A model whose step panics: the wrapper must turn it into fmi2Fatal.
#[derive(Clone)]
struct PanickingModel {
    x: f64,
}

static PANIC_TABLE: &[Variable<PanickingModel>] = &[Variable {
    name: "x",
    description: "an input",
    causality: Causality::Input,
    variability: Variability::Continuous,
    value: Value::Real {
        unit: "",
        range: RealRange::FINITE,
        get: |m| m.x,
        set: Some(|m, v| m.x = v),
    },
    initial_dependencies: &[],
}];

impl Model for PanickingModel {
    const MODEL_IDENTIFIER: &'static str = "Panics";
    const GUID: &'static str = "{00000000-0000-0000-0000-00000000beef}";
    const DESCRIPTION: &'static str = "test";
    const VERSION: &'static str = "0";
    const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 1.0, 0.1);
    fn variables() -> &'static [Variable<Self>] {
        PANIC_TABLE
    }
    fn new() -> Self {
        PanickingModel { x: 0.0 }
    }
    fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), String> {
        panic!("deliberate panic with a % sign")
    }
    fn save(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.x.to_le_bytes());
    }
    fn load(bytes: &[u8]) -> Result<Self, String> {
        Ok(PanickingModel {
            x: f64::from_le_bytes(bytes.try_into().map_err(|_| "len")?),
        })
    }
}

#[test]
fn a_panic_becomes_fatal_for_that_instance_only() {
    let _ = IntRange {
        min: 0,
        max: 0,
        even: false,
    };
    let log = Log::default();
    let cb = callbacks(&log);
    let name = CString::new("panics").unwrap();
    let guid = CString::new(PanickingModel::GUID).unwrap();
    let other = Fmu::new("bystander", false);
    other.init(0.0);
    unsafe {
        let c = instance::instantiate::<PanickingModel>(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(
            instance::setup_experiment::<PanickingModel>(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2OK
        );
        assert_eq!(
            instance::enter_initialization_mode::<PanickingModel>(c),
            fmi2OK
        );
        assert_eq!(
            instance::exit_initialization_mode::<PanickingModel>(c),
            fmi2OK
        );
        assert_eq!(
            instance::do_step::<PanickingModel>(c, 0.0, 0.1, 1),
            fmi2Fatal
        );
        {
            let records = log.records.lock().unwrap();
            assert!(
                records.iter().any(|r| r.status == fmi2Fatal
                    && r.category == "logStatusFatal"
                    && r.message.contains("deliberate panic with a % sign")),
                "{records:?}"
            );
        }
        // Fatal: nothing but fmi2FreeInstance is accepted any more.
        assert_eq!(instance::reset::<PanickingModel>(c), fmi2Error);
        assert_eq!(
            instance::do_step::<PanickingModel>(c, 0.1, 0.1, 1),
            fmi2Error
        );
        instance::free_instance::<PanickingModel>(c);
    }
    // Another instance in the same process is unaffected.
    assert_eq!(other.do_step(0.0, 0.01), fmi2OK);
}

#[test]
fn outputs_equal_the_library_with_the_thrust_fault_detector() {
    // Random rates and rotor speeds give large attitude residuals, so the detector flags rotors
    // and changes the allocation: the FMU must still compute exactly what the library does.
    let mut c = ControllerConfig::default();
    c.detector.enabled = true;
    c.detector.threshold = 0.2;
    compare_open_loop(
        c,
        |f| {
            assert_eq!(f.set_integer("detector.enable", 1), fmi2OK);
            assert_eq!(f.set_real("detector.threshold", 0.2), fmi2OK);
        },
        4,
        false,
    );
}

/// The unit quaternion [w, x, y, z] of ZYX Euler angles (eq. (1)): q = q_z(ψ)·q_y(θ)·q_x(φ),
/// written out here independently of the FMU's inverse conversion.
fn quaternion_of(phi: f64, theta: f64, psi: f64) -> [f64; 4] {
    let (sf, cf) = (0.5 * phi).sin_cos();
    let (st, ct) = (0.5 * theta).sin_cos();
    let (sp, cp) = (0.5 * psi).sin_cos();
    [
        cp * ct * cf + sp * st * sf,
        cp * ct * sf - sp * st * cf,
        cp * st * cf + sp * ct * sf,
        sp * ct * cf - cp * st * sf,
    ]
}

#[test]
fn quaternion_attitude_input_flies_as_the_euler_angles_do() {
    // Pairs of fresh instances on the same random samples: one told the Euler angles, the other
    // (attitude_input = 1) the quaternion of the same rotation, scaled by 3 to check the
    // normalisation, with nonsense Euler inputs it must ignore; compared after one step (over
    // many steps of random samples, rounding-level differences flip the integrals' hold
    // branches and the two runs drift apart for reasons that have nothing to do with the
    // attitude). The round trip through the quaternion costs a few ulps of angle; through the
    // gains and the allocator's inverse that is ≪ 1e-9 relative, so 1e-9 relative plus 1e-9
    // absolute is rounding; rotor commands are square roots of ω² (~1e6 rad²/s², rounding
    // ~1e-10), which near a command of 0 turns into up to √1e-10 = 1e-5 rad/s absolute.
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let names = input_names();
    let at = |n: &str| names.iter().position(|x| *x == n).unwrap();
    for i in 0..100 {
        let x = sample_inputs(&mut rng, false);
        let q = quaternion_of(x[at("phi")], x[at("theta")], x[at("psi")]).map(|v| 3.0 * v);
        let mut y = x.clone();
        for (n, v) in ["q.w", "q.x", "q.y", "q.z"].iter().zip(q) {
            y[at(n)] = v;
        }
        for n in ["phi", "theta", "psi"] {
            y[at(n)] = 1.0e3;
        }
        let euler_fmu = Fmu::new("euler", false);
        let quat_fmu = Fmu::new("quaternion", false);
        for (f, inputs) in [(&euler_fmu, &x), (&quat_fmu, &y)] {
            f.enter_init(0.0);
            assert_eq!(f.set_integer("total_loss.rotor", -1), fmi2OK);
            if std::ptr::eq(f, &quat_fmu) {
                assert_eq!(f.set_integer("attitude_input", 1), fmi2OK);
            }
            f.set_inputs(inputs);
            unsafe { assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK, "{}", f.dump()) };
            assert_eq!(f.do_step(0.0, 0.001), fmi2OK);
        }
        for ((n, a), b) in output_names()
            .iter()
            .zip(euler_fmu.outputs())
            .zip(quat_fmu.outputs())
        {
            let abs = if n.starts_with("omega_cmd") {
                1e-5
            } else {
                1e-9
            };
            assert!(
                (a - b).abs() <= 1e-9 * a.abs() + abs,
                "sample {i}, {n}: {a} vs {b}"
            );
        }
        if i == 99 {
            // A zero quaternion is not a rotation: refused, naming the inputs.
            for n in ["q.w", "q.x", "q.y", "q.z"] {
                assert_eq!(quat_fmu.set_real(n, 0.0), fmi2OK);
            }
            assert_ne!(quat_fmu.do_step(0.001, 0.001), fmi2OK);
            assert!(
                quat_fmu.dump().contains("q.w, q.x, q.y, q.z"),
                "{}",
                quat_fmu.dump()
            );
        }
    }
}
