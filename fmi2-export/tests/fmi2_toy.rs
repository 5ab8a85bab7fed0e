//! The FMI 2.0 layer on the toy model `Lag`, called through its generic functions: the lag's
//! closed-form response, the state machine with FMI 2's names, and FMU states, so the export
//! layer's FMI 2 side is tested in its own crate too (the FMU crates test it on their models).

mod toy;

use std::ffi::{c_char, CStr};
use std::ptr::null_mut;

use fmi2_export::abi::*;
use fmi2_export::{fmu_state, instance as fmi2};
use toy::{exact, Lag, Log, K, TAU, U, X};

/// Records (status, category, message). The layer calls the logger as
/// `logger(env, name, status, category, "%s", message)`: one `char*` after the format, which the
/// Linux x86-64 and aarch64 ABIs pass like a sixth fixed argument.
unsafe extern "C" fn capture(
    env: fmi2ComponentEnvironment,
    _instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    _format: fmi2String,
    message: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.lock()
        .unwrap()
        .push((status, text(category), text(message)));
}

fn instantiate(log: &Log) -> fmi2Component {
    let c = toy::instantiate_fmi2(c"lag", capture, log as *const Log as *mut std::ffi::c_void);
    assert!(!c.is_null());
    c
}

fn text(log: &Log) -> String {
    format!("{:?}", log.lock().unwrap())
}

#[test]
fn the_lag_follows_its_closed_form_and_refusals_use_fmi2_names() {
    let log = Log::default();
    let c = instantiate(&log);
    unsafe {
        assert_eq!(fmi2::do_step::<Lag>(c, 0.0, 0.1, 1), fmi2Error);
        assert!(text(&log).contains("fmi2DoStep is not allowed in state instantiated"));
        assert_eq!(fmi2::reset::<Lag>(c), fmi2OK);
        assert_eq!(
            fmi2::setup_experiment::<Lag>(c, 0, 0.0, 0.0, 1, 1.0),
            fmi2OK
        );
        assert_eq!(fmi2::enter_initialization_mode::<Lag>(c), fmi2OK);
        let vrs = [U, K, TAU];
        let values = [2.0, 1.5, 0.25];
        assert_eq!(
            fmi2::set_real::<Lag>(c, vrs.as_ptr(), 3, values.as_ptr()),
            fmi2OK
        );
        assert_eq!(fmi2::exit_initialization_mode::<Lag>(c), fmi2OK);
        for n in 0..100 {
            assert_eq!(fmi2::do_step::<Lag>(c, n as f64 * 0.01, 0.01, 1), fmi2OK);
        }
        let mut x = f64::NAN;
        assert_eq!(fmi2::get_real::<Lag>(c, &X, 1, &mut x), fmi2OK);
        // Rounding only (see fmi3_toy.rs): 1e-12 is ample and far below a wrong step's 1e-3.
        let expected = exact(0.0, 3.0, 0.25, 1.0);
        assert!(
            (x - expected).abs() < 1e-12,
            "x = {x}, closed form {expected}"
        );
        // A fixed parameter after initialization, named with FMI 2's function and state.
        assert_eq!(fmi2::set_real::<Lag>(c, &TAU, 1, &1.0), fmi2Error);
        assert!(
            text(&log).contains("in state stepComplete: fixed parameters may be set only before fmi2ExitInitializationMode"),
            "{}",
            text(&log)
        );
        assert!(text(&log).contains("fmi2"));
        fmi2::free_instance::<Lag>(c);
    }
}

#[test]
fn fmu_states_restore_exactly() {
    let log = Log::default();
    let c = instantiate(&log);
    unsafe {
        assert_eq!(
            fmi2::setup_experiment::<Lag>(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2OK
        );
        assert_eq!(fmi2::enter_initialization_mode::<Lag>(c), fmi2OK);
        assert_eq!(fmi2::exit_initialization_mode::<Lag>(c), fmi2OK);
        let run = |from: usize| {
            for n in from..from + 20 {
                let u = (n as f64).sin();
                assert_eq!(fmi2::set_real::<Lag>(c, &U, 1, &u), fmi2OK);
                assert_eq!(fmi2::do_step::<Lag>(c, n as f64 * 0.01, 0.01, 0), fmi2OK);
            }
            let mut x = f64::NAN;
            assert_eq!(fmi2::get_real::<Lag>(c, &X, 1, &mut x), fmi2OK);
            x
        };
        run(0);
        let mut state: fmi2FMUstate = null_mut();
        assert_eq!(fmu_state::get_fmu_state::<Lag>(c, &mut state), fmi2OK);
        let first = run(20);
        assert_eq!(fmu_state::set_fmu_state::<Lag>(c, state), fmi2OK);
        assert_eq!(run(20).to_bits(), first.to_bits());
        assert_eq!(fmu_state::free_fmu_state::<Lag>(c, &mut state), fmi2OK);
        assert!(state.is_null());
        // Freed twice: refused, naming why.
        let stale = 0x5354_0000usize as fmi2FMUstate;
        assert_eq!(fmu_state::set_fmu_state::<Lag>(c, stale), fmi2Error);
        assert!(text(&log).contains("not a live state of this instance"));
        fmi2::free_instance::<Lag>(c);
    }
}
