//! Conformance and hardening of the FMI layer at the C boundary: stopTime and tolerance,
//! step ends that overflow, crafted serialized states (with a correct CRC), FMU states owned
//! by their instance, values of a restored state checked against the table, NULL memory
//! callbacks, and a logger that calls back into the FMU.

mod fmi_common;

use std::ffi::{c_char, c_void};
use std::sync::Mutex;

use fmi2_export::abi::*;
use fmi2_export::Model;
use fmi_common::*;
use fmu_controller::model::FtStaController;

fn stepping(name: &str, stop: Option<f64>) -> Fmu {
    let f = Fmu::new(name, false);
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(
                f.c,
                fmi2False,
                0.0,
                0.0,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0)
            ),
            fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK, "{}", f.dump());
    }
    f
}

/// Offset of the payload-length field, from the documented layout (magic 8, version 4,
/// GUID length 2 + GUID).
fn length_at(blob: &[u8]) -> usize {
    14 + u16::from_le_bytes([blob[12], blob[13]]) as usize
}

/// `blob` with its payload cut to `n` bytes, the length field set to `n` and the CRC fixed.
fn short_payload(blob: &[u8], n: usize) -> Vec<u8> {
    let at = length_at(blob);
    let mut b = blob[..at].to_vec();
    b.extend_from_slice(&(n as u64).to_le_bytes());
    b.extend_from_slice(&blob[at + 8..at + 8 + n]);
    let crc = crc32(&b);
    b.extend_from_slice(&crc.to_le_bytes());
    b
}

/// `blob` with the payload-length field set to `n` and the CRC fixed.
fn with_length_field(blob: &[u8], n: u64) -> Vec<u8> {
    let at = length_at(blob);
    let mut b = blob.to_vec();
    b[at..at + 8].copy_from_slice(&n.to_le_bytes());
    let end = b.len() - 4;
    let crc = crc32(&b[..end]);
    b[end..].copy_from_slice(&crc.to_le_bytes());
    b
}

#[test]
fn a_step_past_the_defined_stop_time_is_refused_naming_both_times() {
    let f = stepping("stop", Some(0.01));
    assert_eq!(f.do_step(0.0, 0.005), fmi2OK);
    assert_eq!(f.do_step(0.005, 0.005), fmi2OK, "{}", f.dump());
    let status = f.do_step(0.01, 0.005);
    assert_eq!(status, fmi2Error, "a step to 0.015 s past stopTime 0.01 s");
    assert!(
        f.logged(fmi2Error, &["0.015", "stopTime = 0.01"]),
        "{}",
        f.dump()
    );

    // Within rounding: three summed steps of 0.1 s end at 0.30000000000000004 s, 4e-17 s past
    // a stopTime of 0.3 s, far inside the relative tolerance 1e-9.
    let g = stepping("stop-rounding", Some(0.3));
    let mut t = 0.0;
    for _ in 0..3 {
        assert_eq!(g.do_step(t, 0.1), fmi2OK, "{}", g.dump());
        t += 0.1;
    }
    // Without a stop time the same long step is fine.
    let h = stepping("no-stop", None);
    assert_eq!(h.do_step(0.0, 1e6), fmi2OK, "{}", h.dump());
}

#[test]
fn a_defined_tolerance_must_be_positive_and_finite() {
    for bad in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
        let f = Fmu::new("tolerance", false);
        let status = unsafe { fmi2SetupExperiment(f.c, fmi2True, bad, 0.0, fmi2False, 0.0) };
        assert_eq!(status, fmi2Error, "tolerance {bad}");
        assert!(
            f.logged(fmi2Error, &["tolerance", "(0, inf)"]),
            "{}",
            f.dump()
        );
    }
    let f = Fmu::new("tolerance-ok", false);
    let status = unsafe { fmi2SetupExperiment(f.c, fmi2True, 1e-6, 0.0, fmi2False, 0.0) };
    assert_eq!(status, fmi2OK);
    // Not defined: the value is not looked at.
    let g = Fmu::new("tolerance-undefined", false);
    let status = unsafe { fmi2SetupExperiment(g.c, fmi2False, f64::NAN, 0.0, fmi2False, 0.0) };
    assert_eq!(status, fmi2OK);
}

#[test]
fn a_step_whose_end_overflows_is_refused_before_anything_changes() {
    let f = Fmu::new("overflow", false);
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(f.c, fmi2False, 0.0, 1.5e308, fmi2False, 0.0),
            fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK);
    }
    let before = f.outputs();
    // 1.5e308 + 1e308 = inf: the model would step fine, the clock would not.
    assert_eq!(f.do_step(1.5e308, 1e308), fmi2Error);
    assert!(f.logged(fmi2Error, &["overflows"]), "{}", f.dump());
    assert_eq!(f.outputs(), before, "nothing may change on a refused step");
}

#[test]
fn crafted_states_with_a_correct_crc_are_refused_not_fatal() {
    let f = stepping("crafted", None);
    f.set_inputs(&vec![0.1; input_names().len()]);
    assert_eq!(f.do_step(0.0, 0.001), fmi2OK);
    let s = get_state(&f);
    let blob = serialize(&f, s);
    let payload = blob.len() - length_at(&blob) - 8 - 4;
    let before = f.outputs();
    // Payloads shorter than the fixed fields (the case that sliced past the body), and every
    // other cut of the model's bytes, each with the length and the CRC made consistent.
    for n in (0..=40).chain([payload / 2, payload - 1]) {
        let g = stepping("crafted-target", None);
        let (status, state) = deserialize(&g, &short_payload(&blob, n));
        assert_eq!(status, fmi2Error, "payload cut to {n} bytes: {}", g.dump());
        assert!(state.is_null(), "no state handed out for a refused blob");
        assert!(
            !g.logged(fmi2Fatal, &[]),
            "payload of {n} bytes made the instance fatal: {}",
            g.dump()
        );
    }
    // Length fields that overflow any sum, with a correct CRC.
    for n in [u64::MAX, u64::MAX - 20, (usize::MAX as u64) - 3, 1 << 63] {
        let g = stepping("crafted-length", None);
        let (status, _) = deserialize(&g, &with_length_field(&blob, n));
        assert_eq!(status, fmi2Error, "payload length {n}: {}", g.dump());
        assert!(!g.logged(fmi2Fatal, &[]), "{}", g.dump());
    }
    // The instance that received refusals still holds what it held.
    let (status, _) = deserialize(&f, &short_payload(&blob, 3));
    assert_eq!(status, fmi2Error);
    assert_eq!(f.outputs(), before);
    let mut s = s;
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut s) }, fmi2OK);
}

#[test]
fn fmu_states_belong_to_their_instance() {
    let a = stepping("owner", None);
    let b = stepping("other", None);
    let s = get_state(&a);

    // Another instance neither uses, overwrites, sizes nor frees it.
    assert_eq!(unsafe { fmi2SetFMUstate(b.c, s) }, fmi2Error);
    assert!(
        b.logged(fmi2Error, &["not a live state of this instance"]),
        "{}",
        b.dump()
    );
    let mut size = 0usize;
    let b = stepping("other-2", None);
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(b.c, s, &mut size) },
        fmi2Error
    );
    let b = stepping("other-3", None);
    let mut foreign = s;
    assert_eq!(unsafe { fmi2FreeFMUstate(b.c, &mut foreign) }, fmi2Error);
    assert_eq!(foreign, s, "a refused free leaves the pointer");
    let b = stepping("other-4", None);
    let mut overwrite = s;
    assert_eq!(unsafe { fmi2GetFMUstate(b.c, &mut overwrite) }, fmi2Error);

    // Its own instance still has it, frees it once, and recognises the second free.
    assert_eq!(unsafe { fmi2SetFMUstate(a.c, s) }, fmi2OK, "{}", a.dump());
    let mut first = s;
    assert_eq!(unsafe { fmi2FreeFMUstate(a.c, &mut first) }, fmi2OK);
    assert!(first.is_null());
    let mut second = s;
    assert_eq!(unsafe { fmi2FreeFMUstate(a.c, &mut second) }, fmi2Error);
    assert!(a.logged(fmi2Error, &["already freed"]), "{}", a.dump());

    // A state of an instance that was freed: refused by a live one, nothing read through it.
    let gone = stepping("gone", None);
    let orphan = get_state(&gone);
    drop(gone);
    let c = stepping("after", None);
    assert_eq!(unsafe { fmi2SetFMUstate(c.c, orphan) }, fmi2Error);
    let mut orphan = orphan;
    let c = stepping("after-2", None);
    assert_eq!(unsafe { fmi2FreeFMUstate(c.c, &mut orphan) }, fmi2Error);
    // Any other value.
    let c = stepping("after-3", None);
    let bogus = 0x1234usize as fmi2FMUstate;
    assert_eq!(unsafe { fmi2SetFMUstate(c.c, bogus) }, fmi2Error);
}

#[test]
fn restored_values_are_checked_against_the_table() {
    // A model whose stepped estimator state holds values that must be finite: each place the
    // bytes of `expected_speed[0]` occur (it may equal a command or an output), set to NaN,
    // must be refused.
    let mut m = FtStaController::new();
    for var in FtStaController::variables() {
        if let fmi2_export::Value::Real { set: Some(set), .. } = &var.value {
            if var.causality == fmi2_export::Causality::Input {
                let v = if var.name.starts_with("omega_meas") {
                    400.0 + var.name.len() as f64 * 0.37
                } else if var.name.starts_with("k_ext") {
                    1.0
                } else {
                    0.01
                };
                set(&mut m, v);
            }
        }
    }
    m.exit_initialization().unwrap();
    // The expected speed follows the previous command: two steps make it non-zero.
    m.do_step(0.0, 0.001).unwrap();
    m.do_step(0.001, 0.001).unwrap();
    let expected = m.controller().state().estimator.expected_speed;
    let mut bytes = Vec::new();
    m.save(&mut bytes);
    assert!(FtStaController::load(&bytes).is_ok());
    let pattern = expected[0].to_le_bytes();
    assert_ne!(expected[0], 0.0, "a non-trivial value to look for");
    let hits: Vec<usize> = (0..bytes.len() - 7)
        .filter(|&i| bytes[i..i + 8] == pattern)
        .collect();
    assert!(
        !hits.is_empty(),
        "expected_speed[0] appears in the serialization"
    );
    for at in hits {
        let mut damaged = bytes.clone();
        damaged[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
        assert!(
            FtStaController::load(&damaged).is_err(),
            "a NaN at byte {at} (where expected_speed[0] = {} is) was accepted",
            expected[0]
        );
    }

    // Every Real parameter with a bound: a serialized state holding a value its setter
    // refuses (CRC made to match) is refused, under whatever switching law.
    let fresh = FtStaController::new();
    let mut checked = Vec::new();
    for var in FtStaController::variables() {
        let fmi2_export::Value::Real {
            range,
            get,
            set: Some(_),
            ..
        } = &var.value
        else {
            continue;
        };
        if range.min == f64::NEG_INFINITY && range.max == f64::INFINITY {
            continue;
        }
        // A value inside the range whose bytes occur nowhere else in the blob.
        let start = get(&fresh);
        let Some(unique) = [start * (1.0 + 1e-6), start * (1.0 - 1e-6), start + 1e-6]
            .into_iter()
            .find(|&u| range.contains(u) && u != start)
        else {
            continue;
        };
        let f = Fmu::new("range", false);
        f.enter_init(0.0);
        assert_eq!(f.set_real(var.name, unique), fmi2OK, "{}", f.dump());
        let s = get_state(&f);
        let blob = serialize(&f, s);
        let pattern = unique.to_le_bytes();
        let hits: Vec<usize> = (0..blob.len() - 7)
            .filter(|&i| blob[i..i + 8] == pattern)
            .collect();
        let [at] = hits[..] else {
            continue;
        };
        let bad = if range.max.is_finite() {
            range.max + range.max.abs() + 1.0
        } else {
            range.min - range.min.abs() - 1.0
        };
        let mut damaged = blob.clone();
        damaged[at..at + 8].copy_from_slice(&bad.to_le_bytes());
        let end = damaged.len() - 4;
        let crc = crc32(&damaged[..end]);
        damaged[end..].copy_from_slice(&crc.to_le_bytes());
        let g = Fmu::new("range-target", false);
        let (status, _) = deserialize(&g, &damaged);
        assert_eq!(
            status,
            fmi2Error,
            "`{}` = {bad} (allowed {range}) restored: {}",
            var.name,
            g.dump()
        );
        checked.push(var.name);
    }
    assert!(
        checked.len() >= 10,
        "too few parameters located in the blob to mean anything: {checked:?}"
    );
}

#[test]
fn null_memory_callbacks_are_accepted() {
    let log = Log::default();
    let mut callbacks = fmi_common::callbacks(&log);
    callbacks.allocateMemory = None;
    callbacks.freeMemory = None;
    let c = instantiate_cs("no-memory", &callbacks, false);
    assert!(!c.is_null(), "{:?}", log.records.lock().unwrap());
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.001, fmi2True), fmi2OK);
        fmi2FreeInstance(c);
    }
}

/// What the re-entrant logger saw.
#[derive(Default)]
struct Reentry {
    /// The instance whose logger this is.
    own: Mutex<usize>,
    /// Another live instance.
    other: Mutex<usize>,
    /// Statuses of the nested calls: (into own instance, into the other one).
    nested: Mutex<Vec<(fmi2Status, fmi2Status)>>,
}

/// A logger that calls back into the FMU: fmi2GetReal on its own instance and on another one.
unsafe extern "C" fn reentrant(
    env: fmi2ComponentEnvironment,
    _instance: fmi2String,
    _status: fmi2Status,
    _category: fmi2String,
    _format: fmi2String,
    _arg: *const c_char,
) {
    let r = unsafe { &*(env as *const Reentry) };
    let own = *r.own.lock().unwrap() as fmi2Component;
    let other = *r.other.lock().unwrap() as fmi2Component;
    if own.is_null() {
        return;
    }
    let vr = [vr("omega_cmd[1]")];
    let mut v = [0.0];
    let into_own = unsafe { fmi2GetReal(own, vr.as_ptr(), 1, v.as_mut_ptr()) };
    let into_other = if other.is_null() {
        fmi2OK
    } else {
        unsafe { fmi2GetReal(other, vr.as_ptr(), 1, v.as_mut_ptr()) }
    };
    // A free from inside the logger must be refused too (the call is still running).
    unsafe { fmi2FreeInstance(own) };
    r.nested.lock().unwrap().push((into_own, into_other));
}

#[test]
fn a_logger_calling_back_into_its_instance_is_refused_without_aliasing() {
    let other = stepping("other-instance", None);
    let reentry = Box::<Reentry>::default();
    *reentry.other.lock().unwrap() = other.c as usize;
    let callbacks = fmi2CallbackFunctions {
        logger: as_callback_logger(reentrant),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: &*reentry as *const Reentry as *mut c_void,
    };
    let c = instantiate_cs("reentrant", &callbacks, true);
    assert!(!c.is_null());
    *reentry.own.lock().unwrap() = c as usize;
    unsafe {
        // Logged with logCalls on: the logger runs before and (for a refusal) after the body.
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        // A refused call logs its reason: the logger runs after the body as well.
        assert_eq!(fmi2DoStep(c, 0.0, 0.001, fmi2True), fmi2Error);
        let nested = reentry.nested.lock().unwrap().clone();
        assert!(nested.len() >= 3, "the logger ran {} times", nested.len());
        for (into_own, into_other) in &nested {
            assert_eq!(
                *into_own, fmi2Error,
                "a nested call into the logging instance"
            );
            assert_eq!(*into_other, fmi2OK, "a nested call into another instance");
        }
        // The instance survived the nested fmi2FreeInstance and works after fmi2Reset.
        *reentry.own.lock().unwrap() = 0;
        assert_eq!(fmi2Reset(c), fmi2OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        fmi2FreeInstance(c);
    }
}
