//! The state machine of FMI 2.0.4 §4.2.4 (Co-Simulation), instantiation refusals, fmi2Reset,
//! fmi2DoStep's time checks, the status functions, the unsupported functions and logging,
//! all through the exported functions.

mod fmi_common;

use std::ffi::CString;

use fmi2_export::abi::*;
use fmi2_export::logging::CATEGORIES;
use fmi_common::*;
use rand::SeedableRng;

type Call = fn(&Fmu) -> fmi2Status;

fn do_step0(f: &Fmu) -> fmi2Status {
    f.do_step(0.0, 0.01)
}
fn exit_init(f: &Fmu) -> fmi2Status {
    unsafe { fmi2ExitInitializationMode(f.c) }
}
fn enter_init(f: &Fmu) -> fmi2Status {
    unsafe { fmi2EnterInitializationMode(f.c) }
}
fn setup(f: &Fmu) -> fmi2Status {
    unsafe { fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0) }
}
fn terminate(f: &Fmu) -> fmi2Status {
    unsafe { fmi2Terminate(f.c) }
}
fn get_z(f: &Fmu) -> fmi2Status {
    let mut v = [0.0];
    unsafe { fmi2GetReal(f.c, [vr("omega_cmd[1]")].as_ptr(), 1, v.as_mut_ptr()) }
}
fn set_z(f: &Fmu) -> fmi2Status {
    f.set_real("z", 1.0)
}
fn cancel(f: &Fmu) -> fmi2Status {
    unsafe { fmi2CancelStep(f.c) }
}

/// Brings a fresh instance into the named state.
fn in_state(state: &str, name: &str) -> Fmu {
    let f = Fmu::new(name, false);
    match state {
        "instantiated" => {}
        "initializationMode" => f.enter_init(0.0),
        "stepComplete" => f.init(0.0),
        "terminated" => {
            f.init(0.0);
            assert_eq!(terminate(&f), fmi2OK);
        }
        other => panic!("{other}"),
    }
    f
}

#[test]
fn illegal_call_sequences_are_refused_and_named() {
    let cases: &[(&str, &str, Call)] = &[
        ("instantiated", "fmi2DoStep", do_step0),
        ("instantiated", "fmi2ExitInitializationMode", exit_init),
        ("instantiated", "fmi2Terminate", terminate),
        ("instantiated", "fmi2GetReal", get_z),
        ("initializationMode", "fmi2SetupExperiment", setup),
        (
            "initializationMode",
            "fmi2EnterInitializationMode",
            enter_init,
        ),
        ("initializationMode", "fmi2DoStep", do_step0),
        ("initializationMode", "fmi2Terminate", terminate),
        ("stepComplete", "fmi2EnterInitializationMode", enter_init),
        ("stepComplete", "fmi2SetupExperiment", setup),
        ("stepComplete", "fmi2ExitInitializationMode", exit_init),
        ("stepComplete", "fmi2CancelStep", cancel),
        ("terminated", "fmi2DoStep", do_step0),
        ("terminated", "fmi2SetReal", set_z),
        ("terminated", "fmi2Terminate", terminate),
    ];
    for (i, (state, function, call)) in cases.iter().enumerate() {
        let f = in_state(state, &format!("illegal{i}"));
        assert_eq!(call(&f), fmi2Error, "{function} in {state}");
        assert!(
            f.logged(fmi2Error, &["illegal call sequence", function, state]),
            "{function} in {state}: {}",
            f.dump()
        );
    }
}

#[test]
fn after_an_error_only_the_allowed_calls_are_accepted() {
    let f = in_state("stepComplete", "after-error");
    assert_eq!(f.do_step(0.0, 0.01), fmi2OK);
    let before = f.outputs();
    // An unknown value reference: fmi2Error, the instance enters the error state.
    let bad = [10_000];
    assert_eq!(
        unsafe { fmi2SetReal(f.c, bad.as_ptr(), 1, [1.0].as_ptr()) },
        fmi2Error
    );
    assert_eq!(f.do_step(0.01, 0.01), fmi2Error);
    assert!(f.logged(fmi2Error, &["illegal call sequence", "fmi2DoStep", "error"]));
    assert_eq!(set_z(&f), fmi2Error);
    assert_eq!(terminate(&f), fmi2Error);
    // Diagnostics stay readable: the outputs are those of the last good step.
    assert_eq!(f.outputs(), before);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, fmi2OK);
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut state) }, fmi2OK);
    // fmi2Reset leads back to a usable instance.
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    f.init(0.0);
    assert_eq!(f.do_step(0.0, 0.01), fmi2OK, "{}", f.dump());
}

#[test]
fn a_full_run_in_the_standard_order_is_all_ok() {
    let f = Fmu::new("full-run", false);
    unsafe {
        // stopTimeDefined = 0 with a meaningless stop time is fine.
        assert_eq!(fmi2SetupExperiment(f.c, 1, 1e-6, 0.0, 0, -5.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(f.set_real("z", 0.5), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK);
    }
    let mut t = 0.0;
    for _ in 0..100 {
        assert_eq!(f.do_step(t, 0.01), fmi2OK);
        t += 0.01;
    }
    assert_eq!(terminate(&f), fmi2OK);
    // Outputs stay readable after fmi2Terminate.
    assert!(f.get_real("omega_cmd[1]").is_finite());
    assert!(
        f.records().is_empty(),
        "logging off, all well: {}",
        f.dump()
    );
}

fn instantiate_raw(
    log: &Log,
    name: Option<&str>,
    kind: fmi2Type,
    guid: Option<&str>,
    resource: Option<&str>,
    edit: impl FnOnce(&mut fmi2CallbackFunctions),
) -> fmi2Component {
    let mut cb = callbacks(log);
    edit(&mut cb);
    let name = name.map(|n| CString::new(n).unwrap());
    let guid = guid.map(|g| CString::new(g).unwrap());
    let resource = resource.map(|r| CString::new(r).unwrap());
    let ptr = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
    unsafe {
        fmi2Instantiate(
            ptr(&name),
            kind,
            ptr(&guid),
            ptr(&resource),
            &cb,
            fmi2False,
            fmi2False,
        )
    }
}

#[test]
fn instantiate_refuses_what_the_standard_forbids_and_says_why() {
    type Edit = fn(&mut fmi2CallbackFunctions);
    let keep: Edit = |_| {};
    type Case<'a> = (&'a str, Option<&'a str>, fmi2Type, &'a str, Edit, &'a str);
    let cases: [Case; 4] = [
        (
            "wrong GUID",
            Some("a"),
            fmi2CoSimulation,
            "{00000000-0000-0000-0000-000000000000}",
            keep,
            "GUID mismatch",
        ),
        (
            "model exchange",
            Some("a"),
            fmi2ModelExchange,
            GUID,
            keep,
            "Co-Simulation only",
        ),
        (
            "empty name",
            Some(""),
            fmi2CoSimulation,
            GUID,
            keep,
            "instanceName",
        ),
        (
            "NULL name",
            None,
            fmi2CoSimulation,
            GUID,
            keep,
            "instanceName",
        ),
        // NULL allocateMemory / freeMemory are accepted (canNotUseMemoryManagementFunctions):
        // see fmi_hardening.rs.
    ];
    for (case, name, kind, guid, edit, needle) in cases {
        let log = Log::default();
        let c = instantiate_raw(&log, name, kind, Some(guid), None, edit);
        assert!(c.is_null(), "{case}: accepted");
        let records = log.records.lock().unwrap();
        assert!(
            records
                .iter()
                .any(|r| r.status == fmi2Error && r.message.contains(needle)),
            "{case}: {records:?}"
        );
    }
    // Without a logger nothing can be said, but NULL is still returned (and nothing crashes).
    let log = Log::default();
    let c = instantiate_raw(&log, Some("a"), fmi2CoSimulation, Some(GUID), None, |c| {
        c.logger = None
    });
    assert!(c.is_null());
    let c = unsafe {
        fmi2Instantiate(
            c"a".as_ptr(),
            fmi2CoSimulation,
            c"x".as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null(), "NULL callbacks accepted");
}

#[test]
fn instantiate_accepts_null_and_percent_encoded_resource_locations() {
    for resource in [None, Some("file:///a%20b/c%25d/resources"), Some("")] {
        let log = Log::default();
        let c = instantiate_raw(
            &log,
            Some("res"),
            fmi2CoSimulation,
            Some(GUID),
            resource,
            |_| {},
        );
        assert!(
            !c.is_null(),
            "{resource:?}: {:?}",
            log.records.lock().unwrap()
        );
        unsafe { fmi2FreeInstance(c) };
    }
}

/// One scripted run: parameters, inputs and steps, returning every output after every step.
fn scripted_run(f: &Fmu) -> Vec<Vec<f64>> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    unsafe { assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK) };
    assert_eq!(f.set_real("mass", 0.5), fmi2OK);
    assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, fmi2OK);
    f.set_inputs(&sample_inputs(&mut rng, false));
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, fmi2OK);
    let mut rows = vec![f.outputs()];
    let mut t = 0.0;
    for i in 0..200 {
        f.set_inputs(&sample_inputs(&mut rng, false));
        if i == 100 {
            assert_eq!(f.set_real("gains.z.k", 12.0), fmi2OK);
        }
        assert_eq!(f.do_step(t, 0.005), fmi2OK);
        t += 0.005;
        rows.push(f.outputs());
    }
    rows
}

#[test]
fn reset_restores_start_values_time_and_every_internal_state() {
    let fresh = Fmu::new("reset-fresh", false);
    let expected = scripted_run(&fresh);

    let f = Fmu::new("reset", false);
    let first = scripted_run(&f);
    assert_eq!(first, expected, "two fresh instances differ");
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    // Start values are back (read in initialization mode, where values are readable).
    f.enter_init(0.0);
    assert_eq!(f.get_real("mass"), fresh_value("mass"));
    assert_ne!(f.get_real("mass"), 0.5);
    assert_eq!(f.get_real("gains.z.k"), fresh_value("gains.z.k"));
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    // Time is back at zero: a run from t = 0 is accepted and, with all internal states (the
    // super-twisting integrals, the estimator, the held command) at rest, is bit-identical.
    let again = scripted_run(&f);
    assert_eq!(again, expected);
}

fn fresh_value(name: &str) -> f64 {
    let f = Fmu::new("fresh-value", false);
    f.enter_init(0.0);
    f.get_real(name)
}

#[test]
fn do_step_accepts_rounding_noise_and_variable_steps() {
    let f = in_state("stepComplete", "rounding");
    let mut t = 0.0;
    for _ in 0..1000 {
        assert_eq!(f.do_step(t, 0.001), fmi2OK);
        t += 0.001;
    }
    assert_ne!(t, 1.0, "the accumulated time carries rounding noise");
    assert_eq!(f.do_step(t, 0.010000000000000009), fmi2OK, "{}", f.dump());
    t += 0.010000000000000009;
    // Variable communication steps (canHandleVariableCommunicationStepSize="true").
    for h in [1e-4, 0.02, 0.0033, 0.5, 1e-6] {
        assert_eq!(f.do_step(t, h), fmi2OK, "h = {h}: {}", f.dump());
        t += h;
    }
    let mut last = f64::NAN;
    assert_eq!(
        unsafe { fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut last) },
        fmi2OK
    );
    // The FMU follows the importer's clock exactly: its time is the importer's t + h.
    assert_eq!(last, t);
}

#[test]
fn no_drift_over_a_long_run_with_either_clock() {
    // 1e5 steps of 0.01 s: the importer computes t = n·h (one rounding) or t += h (rounding
    // accumulating to ~1e-13 relative here); both must be accepted at every step. The relative
    // tolerance 1e-9 is 1e-6 s at t = 1000 s, so a point 1e-5 s off must be refused.
    let h = 0.01;
    let exact = in_state("stepComplete", "drift-exact");
    let summed = in_state("stepComplete", "drift-summed");
    let mut t = 0.0;
    for n in 0..100_000u32 {
        assert_eq!(exact.do_step(n as f64 * h, h), fmi2OK, "n = {n}");
        assert_eq!(summed.do_step(t, h), fmi2OK, "n = {n}");
        t += h;
    }
    assert!((t - 1000.0).abs() > 0.0, "summing really rounded");
    assert_eq!(exact.do_step(1000.0 + 1e-5, h), fmi2Error);
    assert!(exact.logged(fmi2Error, &["not the end of the previous step"]));
}

#[test]
fn do_step_refuses_bad_step_sizes_and_wrong_communication_points() {
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let f = in_state("stepComplete", "bad-h");
        assert_eq!(f.do_step(0.0, h), fmi2Error, "h = {h}");
        assert!(
            f.logged(fmi2Error, &["communicationStepSize", "allowed (0, inf)"]),
            "{}",
            f.dump()
        );
    }
    let f = in_state("stepComplete", "bad-t");
    assert_eq!(f.do_step(0.0, 0.01), fmi2OK);
    // Skipping ahead, going back, and a relative error of 1e-6 are all refused.
    for (i, t) in [0.05, 0.0, 0.01 * (1.0 + 1e-6), f64::NAN]
        .into_iter()
        .enumerate()
    {
        let f = in_state("stepComplete", &format!("bad-t{i}"));
        assert_eq!(f.do_step(0.0, 0.01), fmi2OK);
        assert_eq!(f.do_step(t, 0.01), fmi2Error, "t = {t}");
        assert!(f.logged(
            fmi2Error,
            &[
                "currentCommunicationPoint",
                "not the end of the previous step"
            ]
        ));
    }
}

#[test]
fn status_functions_answer_as_the_standard_says() {
    let f = in_state("stepComplete", "status");
    assert_eq!(f.do_step(0.0, 0.25), fmi2OK);
    unsafe {
        let mut s = 99;
        assert_eq!(fmi2GetStatus(f.c, fmi2DoStepStatus, &mut s), fmi2Discard);
        let mut t = 0.0;
        assert_eq!(
            fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t),
            fmi2OK
        );
        assert_eq!(t, 0.25);
        let mut b = 7;
        assert_eq!(fmi2GetBooleanStatus(f.c, fmi2Terminated, &mut b), fmi2OK);
        assert_eq!(b, fmi2False);
        let mut i = 0;
        assert_eq!(
            fmi2GetIntegerStatus(f.c, fmi2DoStepStatus, &mut i),
            fmi2Discard
        );
        let mut p: fmi2String = std::ptr::null();
        assert_eq!(
            fmi2GetStringStatus(f.c, fmi2PendingStatus, &mut p),
            fmi2Discard
        );
        // fmi2Discard leaves the instance usable.
        assert_eq!(f.do_step(0.25, 0.25), fmi2OK);
        // A status kind outside the enum is an error.
        assert_eq!(fmi2GetRealStatus(f.c, 42, &mut t), fmi2Error);
        assert!(f.logged(fmi2Error, &["status kind 42"]));
    }
    // Before initialization they are not allowed.
    let g = Fmu::new("status-early", false);
    let mut t = 0.0;
    assert_eq!(
        unsafe { fmi2GetRealStatus(g.c, fmi2LastSuccessfulTime, &mut t) },
        fmi2Error
    );
}

#[test]
fn unsupported_functions_return_error_with_a_reason() {
    let cases: [(&str, &str, Call); 4] = [
        (
            "fmi2GetDirectionalDerivative",
            "providesDirectionalDerivative",
            |f| {
                let (u, k, dk, mut du) = ([vr("omega_cmd[1]")], [vr("z")], [1.0], [0.0]);
                unsafe {
                    fmi2GetDirectionalDerivative(
                        f.c,
                        u.as_ptr(),
                        1,
                        k.as_ptr(),
                        1,
                        dk.as_ptr(),
                        du.as_mut_ptr(),
                    )
                }
            },
        ),
        ("fmi2SetRealInputDerivatives", "canInterpolateInputs", |f| {
            let (v, o, x) = ([vr("z")], [1], [0.1]);
            unsafe { fmi2SetRealInputDerivatives(f.c, v.as_ptr(), 1, o.as_ptr(), x.as_ptr()) }
        }),
        (
            "fmi2GetRealOutputDerivatives",
            "maxOutputDerivativeOrder",
            |f| {
                let (v, o, mut x) = ([vr("omega_cmd[1]")], [1], [0.0]);
                unsafe {
                    fmi2GetRealOutputDerivatives(f.c, v.as_ptr(), 1, o.as_ptr(), x.as_mut_ptr())
                }
            },
        ),
        ("fmi2CancelStep", "illegal call sequence", cancel),
    ];
    for (function, needle, call) in cases {
        let f = in_state("stepComplete", function);
        assert_eq!(call(&f), fmi2Error, "{function}");
        assert!(
            f.logged(fmi2Error, &[function, needle]),
            "{function}: {}",
            f.dump()
        );
    }
}

#[test]
fn every_message_is_passed_with_the_format_percent_s_in_a_declared_category() {
    let f = Fmu::new("quad%s%n%x-100%", true);
    f.init(0.0);
    assert_eq!(f.do_step(0.0, 0.01), fmi2OK);
    let category = c"no-such-category-%s%n%d-50%";
    let cats = [category.as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, fmi2True, 1, cats.as_ptr()) },
        fmi2Error
    );
    let records = f.records();
    assert!(records.len() > 3, "{records:?}");
    let declared: Vec<String> = CATEGORIES
        .iter()
        .map(|c| c.name.to_string_lossy().into())
        .collect();
    for r in &records {
        assert_eq!(r.format, "%s", "{r:?}");
        assert_eq!(r.instance, "quad%s%n%x-100%");
        assert!(declared.contains(&r.category), "{r:?}");
    }
    assert!(
        records.iter().any(|r| r.status == fmi2Error
            && r.category == "logStatusError"
            && r.message.contains("\"no-such-category-%s%n%d-50%\"")),
        "{records:?}"
    );
}

#[test]
fn set_debug_logging_is_honoured_and_errors_are_always_logged() {
    let f = Fmu::new("quiet", false);
    f.init(0.0);
    for i in 0..10 {
        assert_eq!(f.do_step(i as f64 * 0.01, 0.01), fmi2OK);
    }
    assert!(f.records().is_empty(), "{}", f.dump());

    // Only logCalls switched on: call records appear, all in that category.
    let cats = [c"logCalls".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, fmi2True, 1, cats.as_ptr()) },
        fmi2OK
    );
    assert_eq!(f.do_step(0.1, 0.01), fmi2OK);
    let records = f.records();
    assert!(
        records
            .iter()
            .any(|r| r.category == "logCalls" && r.message.starts_with("fmi2DoStep(")),
        "{records:?}"
    );
    assert!(records
        .iter()
        .all(|r| r.category == "logCalls" && r.status == fmi2OK));

    // All off again: nothing for good calls, but an error is still logged.
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, fmi2False, 0, std::ptr::null()) },
        fmi2OK
    );
    f.clear_log();
    assert_eq!(f.do_step(0.11, 0.01), fmi2OK);
    assert!(f.records().is_empty(), "{}", f.dump());
    assert_eq!(f.do_step(5.0, 0.01), fmi2Error);
    assert_eq!(f.records().len(), 1, "{}", f.dump());
    assert_eq!(f.records()[0].category, "logStatusError");

    // NULL category array with n > 0 is refused.
    let g = Fmu::new("null-cats", false);
    assert_eq!(
        unsafe { fmi2SetDebugLogging(g.c, fmi2True, 2, std::ptr::null()) },
        fmi2Error
    );
}

#[test]
fn null_and_freed_components_are_refused_without_crashing() {
    unsafe {
        assert_eq!(fmi2DoStep(std::ptr::null_mut(), 0.0, 0.1, 1), fmi2Error);
        assert_eq!(fmi2Reset(std::ptr::null_mut()), fmi2Error);
        fmi2FreeInstance(std::ptr::null_mut());
    }
}
