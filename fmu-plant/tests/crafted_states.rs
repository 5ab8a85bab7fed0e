//! Crafted FMU states of QuadrotorPlant.fmu: model data a hostile importer writes behind a valid
//! frame (the export layer's header and CRC are not the defence here, the model's loader is).
//!
//! Two kinds of blob:
//! - the layout in which the plant used to save its whole simulation (rapier's world with its
//!   own integration parameters, islands and body indices, the rotor bank with its own limits
//!   and schedule, the sensor model with its own noise): such a blob made a restored plant hang,
//!   freeze, panic or fly on NaN. It must now be refused, whatever it holds;
//! - the current layout (parameters, inputs, outputs and the plant's dynamic state only), with
//!   one value changed: refused with an error that names the field, or, if admitted, stepping
//!   on with finite outputs.
//!
//! Every load and step runs under a watchdog (10 s for what takes well under a millisecond), so
//! a plant that would hang fails the test instead of hanging it.

use std::time::Duration;

use ciborium::Value as Cbor;
use fmi2_export::{Model, Value};
use quadrotor_plant::{PlantConfig, SensorModel, SensorNoise};

mod common;
use common::{get, outputs, row, set, M};

/// A plant 1.5 m up with a thrust fault on rotor 4 at 0.05 s, stepped 100 times at 1 ms with
/// the rotors at hover speed, so the fault has happened and every part of the state is in use.
fn flown(plant_kind: i32) -> M {
    let mut m = M::new();
    for (n, v) in [
        ("initial.z", 1.5),
        ("fault[1].rotor", 4.0),
        ("fault[1].time", 0.05),
        ("fault[1].kind", 0.0),
        ("fault[1].level", 0.4),
        ("sensor_noise.position", 0.001),
        ("plant", plant_kind as f64),
    ] {
        set(&mut m, n, v);
    }
    m.exit_initialization().unwrap();
    let hover = get(&m, "omega_meas[1]").max(1.0);
    for i in 0..100 {
        for r in 1..=4 {
            set(&mut m, &format!("omega_cmd[{r}]"), hover);
        }
        m.do_step(i as f64 * 1e-3, 1e-3).unwrap();
    }
    m
}

fn saved(m: &M) -> Cbor {
    let mut bytes = Vec::new();
    m.save(&mut bytes);
    ciborium::from_reader(&bytes[..]).unwrap()
}

fn encode(v: &Cbor) -> Vec<u8> {
    let mut out = Vec::new();
    ciborium::into_writer(v, &mut out).unwrap();
    out
}

/// Runs `f` on a thread of `stack` bytes and gives up after 10 s: a hang fails the test.
fn watched<T: Send + 'static>(stack: usize, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .stack_size(stack)
        .spawn(move || {
            let _ = tx.send(f());
        })
        .unwrap();
    rx.recv_timeout(Duration::from_secs(10))
        .expect("the plant did not return within 10 s (or its thread died)")
}

/// Loads `bytes` and, if admitted, steps 20 times at 1 ms with the rotors off: Err with the
/// loader's message, or Ok with the outputs after the steps (each step's error ends it).
fn load_and_step(bytes: Vec<u8>) -> Result<Vec<[f64; 20]>, String> {
    watched(8 << 20, move || {
        let mut m = M::load(&bytes)?;
        fmi2_export::state::check_table_ranges(&m)?;
        let mut trace = Vec::new();
        for i in 0..20 {
            for r in 1..=4 {
                set(&mut m, &format!("omega_cmd[{r}]"), 0.0);
            }
            m.do_step(0.1 + i as f64 * 1e-3, 1e-3)?;
            let out = outputs().map(|n| get(&m, n));
            assert!(
                out.iter().all(|v| v.is_finite()),
                "a step returned OK with non-finite outputs {out:?}"
            );
            trace.push(out);
        }
        Ok(trace)
    })
}

/// The map entry `key` of `v`.
fn entry<'a>(v: &'a mut Cbor, key: &str) -> &'a mut Cbor {
    let Cbor::Map(m) = v else {
        panic!("not a map where `{key}` was expected: {v:?}")
    };
    &mut m
        .iter_mut()
        .find(|(k, _)| k.as_text() == Some(key))
        .unwrap_or_else(|| panic!("no key `{key}`"))
        .1
}

/// The value at the dotted `path` (map keys, or array indices).
fn at<'a>(mut v: &'a mut Cbor, path: &str) -> &'a mut Cbor {
    for part in path.split('.') {
        v = match part.parse::<usize>() {
            Ok(i) => match v {
                Cbor::Array(a) => &mut a[i],
                _ => panic!("not an array at `{part}` of `{path}`"),
            },
            Err(_) => entry(v, part),
        };
    }
    v
}

fn insert(v: &mut Cbor, key: &str, value: Cbor) {
    let Cbor::Map(m) = v else { panic!("not a map") };
    m.push((Cbor::Text(key.into()), value));
}

/// The fields of the rapier plant as the old layout saved it (rapier's own serialization of
/// its world, the body with its rotor bank), reduced to those the attacks below edit: the plant
/// no longer serializes rapier's types, and the loader refuses the layout at its first key,
/// whatever the world holds.
fn old_rapier_plant_layout() -> Cbor {
    let text = |k: &str| Cbor::Text(k.into());
    let vector = |z: f64| Cbor::Array(vec![Cbor::Float(0.0), Cbor::Float(0.0), Cbor::Float(z)]);
    Cbor::Map(vec![
        (
            text("world"),
            Cbor::Map(vec![
                (text("gravity"), vector(-9.81)),
                (
                    text("integration_parameters"),
                    Cbor::Map(vec![(
                        text("num_internal_stabilization_iterations"),
                        Cbor::Integer(1.into()),
                    )]),
                ),
            ]),
        ),
        (
            text("body"),
            Cbor::Map(vec![
                (text("handle"), Cbor::Integer(0.into())),
                (text("gravity"), vector(-9.81)),
                (
                    text("rotors"),
                    Cbor::Map(vec![
                        (
                            text("params"),
                            Cbor::Map(vec![(text("omega_max"), Cbor::Float(1047.2))]),
                        ),
                        (text("next_event"), Cbor::Integer(0.into())),
                    ]),
                ),
            ]),
        ),
        (text("substeps"), Cbor::Integer(1.into())),
    ])
}

/// The blob in the layout the plant used to write: its own rapier world, rotor bank and sensor
/// model under `sim`, each open to `edit` (world, rotor bank, sensor model as CBOR values).
fn whole_simulation_blob(edit: impl FnOnce(&mut Cbor, &mut Cbor)) -> Vec<u8> {
    let model = flown(0);
    let mut v = saved(&model);
    let config = PlantConfig {
        sensor_noise: SensorNoise {
            position: 0.001,
            ..SensorNoise::default()
        },
        ..PlantConfig::default()
    };
    let mut plant = old_rapier_plant_layout();
    let mut sensors = Cbor::serialized(&SensorModel::new(&config.sensor_noise, 0)).unwrap();
    edit(&mut plant, &mut sensors);
    let sim = at(&mut v, "sim");
    *sim = Cbor::Map(vec![
        (
            Cbor::Text("integrator".into()),
            Cbor::Map(vec![(Cbor::Text("Rapier".into()), plant)]),
        ),
        (Cbor::Text("sensors".into()), sensors),
    ]);
    encode(&v)
}

#[test]
fn a_blob_with_its_own_rapier_world_is_refused() {
    // Rows "substeps = 2^40 / rapier's stabilization iterations = 2^63: DoStep never returns",
    // "substeps = 0: the plant freezes", "islands / body indices out of range: panic",
    // "gravity +9.81 in the body and world", "rotor bank omega_max = 1e6 or -1",
    // "fault schedule naming rotor 0 or 5", "sensor noise NaN" of the old layout.
    type Edit = fn(&mut Cbor, &mut Cbor);
    let edits: [(&str, Edit); 10] = [
        ("substeps = 2^40", |p, _| {
            *at(p, "substeps") = Cbor::Integer((1u64 << 40).into())
        }),
        ("substeps = 0", |p, _| {
            *at(p, "substeps") = Cbor::Integer(0.into())
        }),
        ("stabilization iterations = 2^63", |p, _| {
            *at(
                p,
                "world.integration_parameters.num_internal_stabilization_iterations",
            ) = Cbor::Integer((1u64 << 63).into())
        }),
        ("world gravity +9.81", |p, _| {
            *at(p, "world.gravity.2") = Cbor::Float(9.81)
        }),
        ("body gravity +9.81", |p, _| {
            *at(p, "body.gravity.2") = Cbor::Float(9.81)
        }),
        ("rotor omega_max 1e6", |p, _| {
            *at(p, "body.rotors.params.omega_max") = Cbor::Float(1e6)
        }),
        ("rotor omega_max -1", |p, _| {
            *at(p, "body.rotors.params.omega_max") = Cbor::Float(-1.0)
        }),
        ("next fault event 5", |p, _| {
            *at(p, "body.rotors.next_event") = Cbor::Integer(5.into())
        }),
        ("body handle 7", |p, _| {
            *at(p, "body.handle") = Cbor::Integer(7.into())
        }),
        ("sensor noise NaN", |_, s| {
            *at(s, "noise.position") = Cbor::Float(f64::NAN)
        }),
    ];
    for (what, edit) in edits {
        let blob = whole_simulation_blob(|p, s| {
            // The paths are those of the old layout; one that no longer exists is a test bug.
            edit(p, s)
        });
        let e = load_and_step(blob)
            .err()
            .unwrap_or_else(|| panic!("{what}: a blob with its own simulation was admitted"));
        assert!(e.contains("integrator"), "{what}: {e}");
    }
}

#[test]
fn a_simulation_field_beside_the_dynamic_state_is_refused() {
    // The same attacks in the current layout: the dynamic state has no room for settings, so
    // a key carrying one is an unknown field, refused by name.
    for (path, key, value) in [
        (
            "sim.plant.Rapier",
            "substeps",
            Cbor::Integer((1u64 << 40).into()),
        ),
        ("sim.plant.Rapier", "world", Cbor::Map(vec![])),
        ("sim.plant.Rapier.rotors", "omega_max", Cbor::Float(1e6)),
        ("sim.plant.Rapier.rotors", "schedule", Cbor::Array(vec![])),
        ("sim", "sensors", Cbor::Map(vec![])),
        ("", "extra", Cbor::Null),
    ] {
        let mut v = saved(&flown(0));
        let target = if path.is_empty() {
            &mut v
        } else {
            at(&mut v, path)
        };
        insert(target, key, value);
        let e = load_and_step(encode(&v)).unwrap_err();
        assert!(
            e.contains(key) && e.contains("unknown field"),
            "{path}.{key}: {e}"
        );
    }
}

#[test]
fn dynamic_state_out_of_range_is_refused_naming_the_field() {
    // Rows "rotor speeds beyond omega_max" (omega_meas 5000 with omega_max 1047.2), "fault
    // progress beyond the schedule" (the old index-out-of-bounds panic), "non-unit quaternion",
    // "NaN kinematics", "times inconsistent".
    let cases: [(i32, &str, Cbor, &str); 20] = [
        (
            0,
            "sim.plant.Rapier.rotors.speed.1",
            Cbor::Float(5000.0),
            "state.rotors.speed[1]",
        ),
        (
            0,
            "sim.plant.Rapier.rotors.command.0",
            Cbor::Float(-1.0),
            "state.rotors.command[0]",
        ),
        (
            0,
            "sim.plant.Rapier.rotors.held.3",
            Cbor::Float(f64::NAN),
            "state.rotors.held[3]",
        ),
        (
            0,
            "sim.plant.Rapier.rotors.next_event",
            Cbor::Integer(5.into()),
            "state.rotors.next_event",
        ),
        (
            0,
            "sim.plant.Rapier.rotors.next_event",
            Cbor::Integer(0.into()),
            "state.rotors.next_event",
        ),
        (
            0,
            "sim.plant.Rapier.rotors.condition.0",
            Cbor::Text("Loss".into()),
            "state.rotors.condition[0]",
        ),
        (
            0,
            "sim.plant.Rapier.rotation.0",
            Cbor::Float(0.5),
            "state.rotation",
        ),
        (
            0,
            "sim.plant.Rapier.position.2",
            Cbor::Float(f64::INFINITY),
            "state.position[2]",
        ),
        (
            0,
            "sim.plant.Rapier.linvel.0",
            Cbor::Float(f64::NAN),
            "state.linvel[0]",
        ),
        (0, "sim.plant.Rapier.time", Cbor::Float(-1.0), "state.time"),
        (
            0,
            "sim.plant.Rapier.last_dt",
            Cbor::Float(10.0),
            "state.last_dt",
        ),
        (
            0,
            "sim.plant.Rapier.crashed_at",
            Cbor::Float(99.0),
            "state.crashed_at",
        ),
        (
            1,
            "sim.plant.Ode.rotors.speed.2",
            Cbor::Float(1e6),
            "state.rotors.speed[2]",
        ),
        (
            1,
            "sim.plant.Ode.quaternion.1",
            Cbor::Float(2.0),
            "state.quaternion",
        ),
        (
            1,
            "sim.plant.Ode.rotors.next_event",
            Cbor::Integer(9.into()),
            "state.rotors.next_event",
        ),
        (
            0,
            "outputs.measured.rotor_speeds.1",
            Cbor::Float(5000.0),
            "rotor_speeds[1]",
        ),
        // Parts of the saved measurement that are no output were admitted unchecked (found by
        // the CBOR-aware state fuzzing of fmi-fuzz): NaN or any value in them loaded.
        (
            0,
            "outputs.measured.quaternion.0",
            Cbor::Float(f64::NAN),
            "measured quaternion",
        ),
        (
            1,
            "outputs.measured.quaternion.3",
            Cbor::Float(-1.0),
            "measured quaternion",
        ),
        (
            0,
            "outputs.measured.rotor_effectiveness.2",
            Cbor::Float(f64::INFINITY),
            "measured rotor_effectiveness[2]",
        ),
        (
            1,
            "outputs.measured.rotor_effectiveness.0",
            Cbor::Float(0.0),
            "measured rotor_effectiveness[0]",
        ),
    ];
    for (kind, path, value, field) in cases {
        let mut v = saved(&flown(kind));
        *at(&mut v, path) = value;
        let e = load_and_step(encode(&v)).unwrap_err();
        assert!(e.contains(field), "{path}: {e}");
    }
}

#[test]
fn a_fault_on_rotor_0_or_5_in_the_parameters_is_refused() {
    // Row "fault schedule naming rotor 0 or 5 → panic on the next step", both plants: the
    // schedule is rebuilt from the parameters, whose rotor is checked (0 = unused slot).
    for kind in [0, 1] {
        for rotor in [5, -1, i32::MAX] {
            let mut v = saved(&flown(kind));
            *at(&mut v, "params.faults.1.rotor") = Cbor::Integer(rotor.into());
            let e = load_and_step(encode(&v)).unwrap_err();
            assert!(
                e.contains("faults[") && e.contains("rotor"),
                "{kind}, {rotor}: {e}"
            );
        }
    }
}

#[test]
fn sensor_noise_and_gravity_in_the_parameters_are_checked() {
    // Row "sensor noise NaN; gravity +9.81": in the current layout they exist only as
    // parameters, validated on load (and the plant's gravity is built from them).
    for (path, value, field) in [
        (
            "params.config.sensor_noise.velocity",
            Cbor::Float(f64::NAN),
            "sensor_noise.velocity",
        ),
        (
            "params.config.params.gravity",
            Cbor::Float(-9.81),
            "gravity",
        ),
        (
            "params.config.params.omega_max",
            Cbor::Float(-1.0),
            "omega_max",
        ),
        (
            "params.config.substeps",
            Cbor::Integer(0.into()),
            "substeps",
        ),
    ] {
        let mut v = saved(&flown(0));
        *at(&mut v, path) = value;
        let e = load_and_step(encode(&v)).unwrap_err();
        assert!(e.contains(field), "{path}: {e}");
    }
}

#[test]
fn a_restored_plant_continues_to_the_bit_and_falls_with_its_rotors_off() {
    // The fix must not cost the round trip: a restored plant (rebuilt from its parameters)
    // continues exactly as the original, both integrators; and with the rotors off it falls
    // (the old "substeps = 0" blob froze it): over 20 ms without thrust Δvz = −g·t = −0.196
    // m/s, checked to 10 % (vz carries no noise here; the attitude stays within a few degrees).
    for kind in [0, 1] {
        let original = flown(kind);
        let mut bytes = Vec::new();
        original.save(&mut bytes);
        let restored = load_and_step(bytes.clone()).unwrap();
        let mut m = original.clone();
        let mut continued = Vec::new();
        for i in 0..20 {
            for r in 1..=4 {
                set(&mut m, &format!("omega_cmd[{r}]"), 0.0);
            }
            m.do_step(0.1 + i as f64 * 1e-3, 1e-3).unwrap();
            continued.push(outputs().map(|n| get(&m, n)));
        }
        assert_eq!(restored, continued, "plant {kind}");
        // Noise-free truth of the fall: the measured z carries 1 mm noise, so read vz.
        let vz0 = get(&original, "vz");
        let vz1 = restored[19][5];
        let dv = vz1 - vz0;
        let expected = -9.81 * 0.02;
        assert!(
            (dv - expected).abs() < 0.1 * expected.abs(),
            "plant {kind}: Δvz = {dv}"
        );
    }
}

/// `depth` CBOR maps nested one in the other, as raw bytes (built iteratively: a recursive
/// builder or `ciborium::Value` would need the stack this test denies the loader).
fn nested_maps(depth: usize) -> Vec<u8> {
    let mut out = Vec::new();
    for _ in 0..depth {
        // map(1), key text(1) "k"
        out.extend_from_slice(&[0xa1, 0x61, b'k']);
    }
    out.push(0xa0);
    out
}

/// `depth` maps nested one in the other, as a CBOR value.
fn nested_value(depth: usize) -> Cbor {
    let mut v = Cbor::Map(vec![]);
    for _ in 0..depth {
        v = Cbor::Map(vec![(Cbor::Text("k".into()), v)]);
    }
    v
}

#[test]
fn deeply_nested_cbor_is_refused_on_a_small_stack() {
    // Row "300 nested CBOR maps under an unknown key, deserialized on a 128 KiB thread:
    // SIGSEGV". Where a parser follows nesting it does not need: inside the internally tagged
    // motor model (serde buffers all of its content before reading the tag), in place of known
    // fields, under unknown keys, and as the whole blob (300 and 100,000 deep).
    let mut blobs = Vec::new();
    for (path, key) in [
        ("params.config.motor", "unknown"),
        ("params.config", "motor"),
        ("params.config", "disturbance"),
        ("sim.plant.Rapier", "rotors"),
        ("", "unknown"),
    ] {
        let mut v = saved(&flown(0));
        let target = if path.is_empty() {
            &mut v
        } else {
            at(&mut v, path)
        };
        let Cbor::Map(m) = target else {
            panic!("not a map")
        };
        m.retain(|(k, _)| k.as_text() != Some(key));
        m.insert(0, (Cbor::Text(key.into()), nested_value(300)));
        blobs.push((format!("{path}.{key}"), encode(&v)));
    }
    blobs.push(("300 deep".into(), nested_maps(300)));
    blobs.push(("100000 deep".into(), nested_maps(100_000)));
    for (what, blob) in blobs {
        let e = watched(128 << 10, move || M::load(&blob).err()).expect("refused");
        assert!(e.contains("cannot be read"), "{what}: {e}");
    }
}

#[test]
fn huge_noise_is_out_of_range_and_a_non_finite_output_is_an_error_naming_it() {
    // Row "sensor_noise.* = 1e308 (inside its declared range): every output ±inf, status
    // OK": the range now ends where no draw overflows, and a plant driven to a non-finite
    // output anyway (the setter called directly, past the range check) fails the step with an
    // error that names the output.
    for name in [
        "sensor_noise.position",
        "sensor_noise.velocity",
        "sensor_noise.euler",
        "sensor_noise.body_rates",
        "sensor_noise.rotor_speeds",
    ] {
        let Value::Real { range, .. } = &row(name).value else {
            panic!("{name} is not Real")
        };
        assert!(!range.contains(1e308), "{name}: range {range} admits 1e308");
        // The largest noise in range, times a draw far beyond any sampled (|z| = 40), is finite.
        assert!((range.max * 40.0).is_finite());
    }
    let mut m = M::new();
    set(&mut m, "sensor_noise.position", f64::MAX);
    m.exit_initialization()
        .map(|_| {
            let mut e = None;
            for i in 0..3 {
                if let Err(x) = m.do_step(i as f64 * 1e-3, 1e-3) {
                    e = Some(x);
                    break;
                }
            }
            let e = e.expect("three steps with inf positions returned OK");
            assert!(e.contains("output `") && e.contains("not finite"), "{e}");
        })
        .unwrap_or_else(|e| assert!(e.contains("output `x`") || e.contains("output `"), "{e}"));
}

#[test]
fn a_state_with_noisy_angles_round_trips() {
    // The measured quaternion is checked against the one the noisy Euler angles give: the check
    // must admit what the plant itself saved, both integrators.
    for kind in [0, 1] {
        let mut m = M::new();
        for (n, v) in [
            ("initial.z", 1.5),
            ("sensor_noise.euler", 0.01),
            ("plant", kind as f64),
        ] {
            set(&mut m, n, v);
        }
        m.exit_initialization().unwrap();
        for i in 0..10 {
            m.do_step(i as f64 * 1e-3, 1e-3).unwrap();
        }
        let mut bytes = Vec::new();
        m.save(&mut bytes);
        load_and_step(bytes).unwrap_or_else(|e| panic!("plant {kind}: {e}"));
    }
}
