//! The FMI 3.0 layer on the toy model `Lag`, called through its generic functions (the C
//! functions of `fmi3_export_cs!` only forward to them): the lag's closed-form response, the
//! state machine, the refusals and their messages, FMU states, and FMI 2 and FMI 3 instances of
//! the same model agreeing bit for bit.

mod toy;

/// The C functions of the toy model, so the macro's expansion is compiled and linted here too;
/// one test calls through them.
mod c_exports {
    fmi2_export::fmi3_export_cs!(crate::toy::Lag);
}

use std::ffi::{c_char, c_void, CStr};
use std::ptr::null_mut;

use fmi2_export::abi::*;
use fmi2_export::abi3::*;
use fmi2_export::fmi3::{self, TIME_VALUE_REFERENCE};
use fmi2_export::{instance as fmi2, Model};
use toy::{exact, Lag, Log, ENABLED, K, MODE, STEPS, TAU, U, X};

unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let log = unsafe { &*(env as *const Log) };
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.lock()
        .unwrap()
        .push((status, text(category), text(message)));
}

/// An FMI 3 instance of the toy model with its log.
struct Fmu3 {
    c: fmi3Instance,
    log: Box<Log>,
}

impl Fmu3 {
    fn new() -> Self {
        Self::try_new(Lag::GUID, false).expect("instantiated")
    }

    fn try_new(token: &str, event_mode: bool) -> Result<Self, Box<Log>> {
        let log: Box<Log> = Box::default();
        let token = std::ffi::CString::new(token).unwrap();
        let c = unsafe {
            fmi3::instantiate_co_simulation::<Lag>(
                c"lag".as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                false,
                event_mode,
                false,
                std::ptr::null(),
                0,
                &*log as *const Log as *mut c_void,
                Some(log_message),
                None,
            )
        };
        if c.is_null() {
            Err(log)
        } else {
            Ok(Fmu3 { c, log })
        }
    }

    fn messages(&self) -> String {
        let log = self.log.lock().unwrap();
        log.iter()
            .map(|(s, c, m)| format!("[{s} {c}] {m}\n"))
            .collect()
    }

    fn init(&self, start: f64, stop: Option<f64>) {
        let st = unsafe {
            fmi3::enter_initialization_mode::<Lag>(
                self.c,
                false,
                0.0,
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        };
        assert_eq!(st, fmi3OK, "{}", self.messages());
    }

    fn exit(&self) {
        let st = unsafe { fmi3::exit_initialization_mode::<Lag>(self.c) };
        assert_eq!(st, fmi3OK, "{}", self.messages());
    }

    fn set_f64(&self, vrs: &[u32], values: &[f64]) -> fmi3Status {
        unsafe {
            fmi3::set_float64::<Lag>(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    fn get_f64(&self, vrs: &[u32]) -> Vec<f64> {
        let mut out = vec![f64::NAN; vrs.len()];
        let st = unsafe {
            fmi3::get_float64::<Lag>(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        assert_eq!(st, fmi3OK, "{}", self.messages());
        out
    }

    fn step(&self, t: f64, h: f64) -> (fmi3Status, [bool; 3], f64) {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        let st = unsafe {
            fmi3::do_step::<Lag>(
                self.c,
                t,
                h,
                false,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        (st, [event, terminate, early], last)
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        unsafe { fmi3::free_instance::<Lag>(self.c) };
    }
}

/// The exponential of the closed form and of the stepped product differ by rounding only: a
/// few ulp per step over 100 steps of a value of order 3, so 1e-12 absolute is ample and far
/// below the 1e-3 a wrong step (h or τ off by 0.1 %) would show.
const CLOSED_FORM_TOLERANCE: f64 = 1e-12;

#[test]
fn the_lag_follows_its_closed_form_and_do_step_reports_a_complete_step() {
    let f = Fmu3::new();
    f.init(0.0, Some(1.0));
    assert_eq!(f.set_f64(&[U, K, TAU], &[2.0, 1.5, 0.25]), fmi3OK);
    f.exit();
    let h = 0.01;
    for n in 0..100 {
        let t = n as f64 * h;
        let (st, flags, last) = f.step(t, h);
        assert_eq!(st, fmi3OK, "{}", f.messages());
        assert_eq!(
            flags, [false; 3],
            "no event, no stop request, no early return"
        );
        assert_eq!(last, t + h, "lastSuccessfulTime is the end of the step");
    }
    let [x, time] = f.get_f64(&[X, TIME_VALUE_REFERENCE])[..] else {
        unreachable!()
    };
    let expected = exact(0.0, 3.0, 0.25, 1.0);
    assert!(
        (x - expected).abs() < CLOSED_FORM_TOLERANCE,
        "x = {x}, closed form {expected}"
    );
    assert_eq!(time, 100.0 * 0.01, "time is the end of the last step");
    let mut steps = [0i32];
    let st = unsafe { fmi3::get_int32::<Lag>(f.c, &STEPS, 1, steps.as_mut_ptr(), 1) };
    assert_eq!((st, steps[0]), (fmi3OK, 100));
    // The step past stopTime is refused, naming the FMI 3 function that set it.
    let (st, _, _) = f.step(1.0, h);
    assert_eq!(st, fmi3Error);
    assert!(
        f.messages().contains("fmi3EnterInitializationMode"),
        "{}",
        f.messages()
    );
}

/// Drives an FMI 2 and an FMI 3 instance with the same inputs and compares every output bit.
#[test]
fn fmi2_and_fmi3_instances_of_one_model_agree_bit_for_bit() {
    let c2 = toy::instantiate_fmi2(c"lag2", fmi2SilentLogger, null_mut());
    assert!(!c2.is_null());
    let f3 = Fmu3::new();
    unsafe {
        assert_eq!(
            fmi2::setup_experiment::<Lag>(c2, 0, 0.0, 0.0, 0, 0.0),
            fmi2OK
        );
        assert_eq!(fmi2::enter_initialization_mode::<Lag>(c2), fmi2OK);
    }
    f3.init(0.0, None);
    let params = [K, TAU];
    let values = [0.75, 0.125];
    unsafe {
        assert_eq!(
            fmi2::set_real::<Lag>(c2, params.as_ptr(), 2, values.as_ptr()),
            fmi2OK
        );
        assert_eq!(fmi2::exit_initialization_mode::<Lag>(c2), fmi2OK);
    }
    assert_eq!(f3.set_f64(&params, &values), fmi3OK);
    f3.exit();
    let h = 0.004;
    for n in 0..250 {
        let t = n as f64 * h;
        let u = (7.0 * t).sin() + if n > 120 { 0.5 } else { 0.0 };
        let enabled = n % 97 != 5;
        let mode: i32 = n / 60 % 2;
        unsafe {
            assert_eq!(fmi2::set_real::<Lag>(c2, &U, 1, &u), fmi2OK);
            assert_eq!(
                fmi2::set_boolean::<Lag>(c2, &ENABLED, 1, &(enabled as i32)),
                fmi2OK
            );
            assert_eq!(fmi2::set_integer::<Lag>(c2, &MODE, 1, &mode), fmi2OK);
            assert_eq!(fmi2::do_step::<Lag>(c2, t, h, 1), fmi2OK);
            assert_eq!(
                fmi3::set_boolean::<Lag>(f3.c, &ENABLED, 1, &enabled, 1),
                fmi3OK
            );
            assert_eq!(fmi3::set_int32::<Lag>(f3.c, &MODE, 1, &mode, 1), fmi3OK);
        }
        assert_eq!(f3.set_f64(&[U], &[u]), fmi3OK);
        assert_eq!(f3.step(t, h).0, fmi3OK);
        let mut x2 = f64::NAN;
        unsafe { assert_eq!(fmi2::get_real::<Lag>(c2, &X, 1, &mut x2), fmi2OK) };
        let x3 = f3.get_f64(&[X])[0];
        assert_eq!(
            x2.to_bits(),
            x3.to_bits(),
            "step {n}: FMI 2 {x2}, FMI 3 {x3}"
        );
    }
    // An FMI 2 instance is not an FMI 3 one, and the reverse: refused without being touched.
    unsafe {
        assert_eq!(fmi3::terminate::<Lag>(c2), fmi3Error);
        assert_eq!(fmi2::terminate::<Lag>(f3.c), fmi2Error);
        assert_eq!(fmi2::terminate::<Lag>(c2), fmi2OK);
        fmi2::free_instance::<Lag>(c2);
    }
}

#[test]
fn the_state_machine_and_the_refusals_name_the_fmi3_function_and_state() {
    let f = Fmu3::new();
    // Stepping before initialization.
    assert_eq!(f.step(0.0, 0.1).0, fmi3Error);
    assert!(
        f.messages()
            .contains("illegal call sequence: fmi3DoStep is not allowed in state instantiated"),
        "{}",
        f.messages()
    );
    unsafe { assert_eq!(fmi3::reset::<Lag>(f.c), fmi3OK) };
    f.init(0.0, None);
    f.exit();
    // No event mode: EnterStepMode is never allowed; step mode is where ExitInitializationMode
    // leads.
    unsafe { assert_eq!(fmi3::enter_step_mode::<Lag>(f.c), fmi3Error) };
    assert!(
        f.messages()
            .contains("fmi3EnterStepMode is not allowed in state stepMode"),
        "{}",
        f.messages()
    );
    unsafe { assert_eq!(fmi3::reset::<Lag>(f.c), fmi3OK) };
    f.init(0.0, None);
    f.exit();
    // A fixed parameter in step mode.
    assert_eq!(f.set_f64(&[TAU], &[1.0]), fmi3Error);
    assert!(
        f.messages().contains("before fmi3ExitInitializationMode"),
        "{}",
        f.messages()
    );
    unsafe { assert_eq!(fmi3::reset::<Lag>(f.c), fmi3OK) };
    f.init(0.0, None);
    f.exit();
    // A NaN input is discarded; the instance goes on.
    assert_eq!(f.set_f64(&[U], &[f64::NAN]), fmi3Discard);
    assert_eq!(f.step(0.0, 0.1).0, fmi3OK);
    // nValues must equal nValueReferences.
    let st = unsafe { fmi3::set_float64::<Lag>(f.c, [U].as_ptr(), 1, [1.0, 2.0].as_ptr(), 2) };
    assert_eq!(st, fmi3Error);
    assert!(
        f.messages().contains("nValues = 2 is out of range"),
        "{}",
        f.messages()
    );
    unsafe { assert_eq!(fmi3::reset::<Lag>(f.c), fmi3OK) };
    f.init(0.0, None);
    f.exit();
    // A Boolean byte other than 0 or 1.
    let byte = 2u8;
    let st =
        unsafe { fmi3::set_boolean::<Lag>(f.c, &ENABLED, 1, &byte as *const u8 as *const bool, 1) };
    assert_eq!(st, fmi3Discard, "an input outside its domain is discarded");
    assert!(
        f.messages().contains("`enabled` = 2 (as a byte)"),
        "{}",
        f.messages()
    );
    // time is read-only, and types the table lacks are refused by name.
    assert_eq!(f.set_f64(&[TIME_VALUE_REFERENCE], &[0.0]), fmi3Error);
    assert!(
        f.messages()
            .contains("`time` (value reference 1000000) is the independent variable"),
        "{}",
        f.messages()
    );
    unsafe { assert_eq!(fmi3::reset::<Lag>(f.c), fmi3OK) };
    f.init(0.0, None);
    let st = unsafe { fmi3::absent_type::<Lag>(f.c, "fmi3GetFloat32", false, (&X, 1), "Float32") };
    assert_eq!(st, fmi3Error);
    assert!(
        f.messages().contains("`x` of type Float64, not Float32"),
        "{}",
        f.messages()
    );
    // NULL out-arguments of fmi3DoStep.
    unsafe { assert_eq!(fmi3::reset::<Lag>(f.c), fmi3OK) };
    f.init(0.0, None);
    f.exit();
    let (mut a, mut b, mut last) = (false, false, 0.0);
    let st = unsafe {
        fmi3::do_step::<Lag>(f.c, 0.0, 0.1, false, &mut a, &mut b, null_mut(), &mut last)
    };
    assert_eq!(st, fmi3Error);
    assert!(
        f.messages().contains("earlyReturn is NULL"),
        "{}",
        f.messages()
    );
}

#[test]
fn instantiation_refuses_a_wrong_token_and_event_mode_and_says_why() {
    let log = Fmu3::try_new("{not-this-one}", false)
        .err()
        .expect("refused");
    let text = format!("{:?}", log.lock().unwrap());
    assert!(text.contains("instantiationToken mismatch"), "{text}");
    let log = Fmu3::try_new(Lag::GUID, true).err().expect("refused");
    let text = format!("{:?}", log.lock().unwrap());
    assert!(text.contains("hasEventMode"), "{text}");
}

#[test]
fn fmu_states_restore_and_move_between_instances_exactly() {
    let f = Fmu3::new();
    f.init(0.0, None);
    assert_eq!(f.set_f64(&[U, TAU], &[1.0, 0.3]), fmi3OK);
    f.exit();
    let h = 0.01;
    for n in 0..30 {
        assert_eq!(f.step(n as f64 * h, h).0, fmi3OK);
    }
    let mut state: fmi3FMUState = null_mut();
    unsafe { assert_eq!(fmi3::get_fmu_state::<Lag>(f.c, &mut state), fmi3OK) };
    let run = |f: &Fmu3| {
        for n in 30..60 {
            assert_eq!(f.set_f64(&[U], &[(n as f64).cos()]), fmi3OK);
            assert_eq!(f.step(n as f64 * h, h).0, fmi3OK);
        }
        f.get_f64(&[X, TIME_VALUE_REFERENCE])
    };
    let first = run(&f);
    unsafe { assert_eq!(fmi3::set_fmu_state::<Lag>(f.c, state), fmi3OK) };
    let again = run(&f);
    assert_eq!(
        first.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        again.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    // Serialized into a fresh instance.
    let mut size = 0usize;
    unsafe {
        assert_eq!(
            fmi3::serialized_fmu_state_size::<Lag>(f.c, state, &mut size),
            fmi3OK
        )
    };
    let mut bytes = vec![0u8; size];
    unsafe {
        assert_eq!(
            fmi3::serialize_fmu_state::<Lag>(f.c, state, bytes.as_mut_ptr(), size),
            fmi3OK
        )
    };
    let g = Fmu3::new();
    let mut moved: fmi3FMUState = null_mut();
    unsafe {
        assert_eq!(
            fmi3::deserialize_fmu_state::<Lag>(g.c, bytes.as_ptr(), size, &mut moved),
            fmi3OK
        );
        assert_eq!(fmi3::set_fmu_state::<Lag>(g.c, moved), fmi3OK);
    }
    let there = run(&g);
    assert_eq!(first[0].to_bits(), there[0].to_bits());
    // A damaged blob is refused; the state of one instance is not a state of another.
    bytes[size / 2] ^= 1;
    let mut junk: fmi3FMUState = null_mut();
    unsafe {
        assert_eq!(
            fmi3::deserialize_fmu_state::<Lag>(g.c, bytes.as_ptr(), size, &mut junk),
            fmi3Error
        );
        assert_eq!(fmi3::reset::<Lag>(g.c), fmi3OK);
        assert_eq!(fmi3::set_fmu_state::<Lag>(g.c, state), fmi3Error);
        assert_eq!(fmi3::free_fmu_state::<Lag>(f.c, &mut state), fmi3OK);
    }
    assert!(state.is_null());
    assert!(
        g.messages().contains("not a live state of this instance"),
        "{}",
        g.messages()
    );
}

#[test]
fn the_c_functions_forward_to_the_layer() {
    use c_exports::*;
    let version = unsafe { CStr::from_ptr(fmi3GetVersion()) };
    assert_eq!(version.to_str(), Ok("3.0"));
    let f = Fmu3::new();
    unsafe {
        assert_eq!(
            fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0),
            fmi3OK
        );
        assert_eq!(fmi3ExitInitializationMode(f.c), fmi3OK);
        let (mut a, mut b, mut e, mut last) = (true, true, true, 0.0);
        assert_eq!(
            fmi3DoStep(f.c, 0.0, 0.5, false, &mut a, &mut b, &mut e, &mut last),
            fmi3OK
        );
        assert_eq!(last, 0.5);
        // Model Exchange is refused by name, Co-Simulation only.
        assert_eq!(fmi3EnterContinuousTimeMode(f.c), fmi3Error);
    }
    assert!(
        f.messages().contains("Co-Simulation only"),
        "{}",
        f.messages()
    );
}
