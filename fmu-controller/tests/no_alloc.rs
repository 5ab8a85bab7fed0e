//! No heap allocation on the per-step path, checked with a counting global allocator: the
//! library's `FlightController::step` (healthy, the paper's fault, a dead rotor, a request
//! beyond the rotor limits) and the FMU's `fmi2SetReal` + `fmi2DoStep` + `fmi2GetReal` called
//! in-process through the exported C functions. The count is per thread, so tests running in
//! parallel do not see each other's allocations.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::c_void;

use fmi2_export::abi::*;
use fmu_controller_cdylib::exports::*;
use ftsta_control::{ControllerConfig, FlightController};

mod fmi_common;
#[path = "../benches/workload.rs"]
mod workload;

struct Counting;

thread_local! {
    // const-initialised: reading it never allocates (no lazy initialisation on first use).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by this thread while running `f`.
fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn the_counter_sees_an_allocation() {
    // Guards the other tests: a counter that never counts would make them pass vacuously.
    let n = allocations_in(|| {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert_eq!(n, 1);
}

#[test]
fn library_step_does_not_allocate() {
    let table = workload::inputs();
    let mut ctl = FlightController::new(ControllerConfig::default()).unwrap();
    let n = allocations_in(|| {
        for inp in &table {
            std::hint::black_box(ctl.step(inp, workload::STEP).unwrap());
        }
    });
    assert_eq!(
        n,
        0,
        "allocations in {} steps of the paper-fault workload",
        table.len()
    );
    // The allocator's other paths: a dead rotor (three-rotor allocation, yaw given up) and a
    // request beyond the rotor limits (desaturation), through `step` with k_ext.
    ctl.set_allocation_mode(ftsta_control::AllocationMode::External);
    for k_ext in [
        [1.0, 1.0, 1.0, 0.0],
        [0.05, 1.0, 1.0, 1.0],
        [0.0, 0.0, 1.0, 1.0],
    ] {
        ctl.reset();
        let n = allocations_in(|| {
            for inp in &table[..200] {
                let mut inp = *inp;
                inp.k_ext = k_ext;
                // A large altitude error asks for more thrust than the rotors have.
                inp.measurements.position[2] -= 50.0;
                std::hint::black_box(ctl.step(&inp, workload::STEP).unwrap());
            }
        });
        assert_eq!(n, 0, "allocations with k_ext = {k_ext:?}");
    }
}

#[test]
fn fmi_set_step_get_does_not_allocate() {
    let callbacks = fmi2CallbackFunctions {
        // SAFETY: logging is off and every call is valid, so the FMU never calls the logger.
        logger: unsafe { fixed_logger_as_callback(fmi2SilentLogger) },
        allocateMemory: Some(libc::calloc),
        freeMemory: Some(libc::free),
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut::<c_void>(),
    };
    let table = workload::fmu_inputs();
    let in_vr = workload::input_value_references();
    let out_vr = workload::output_value_references();
    let mut out = [0.0; 16];
    // SAFETY: valid pointers for every call; the instance is freed at the end.
    unsafe {
        let c = fmi_common::instantiate_cs("no-alloc", &callbacks, false);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(
            fmi2SetReal(c, in_vr.as_ptr(), 32, table[0].as_ptr()),
            fmi2OK
        );
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        let mut status = fmi2OK;
        let n = allocations_in(|| {
            for (i, inputs) in table.iter().enumerate() {
                let t = i as f64 * workload::STEP;
                status |= fmi2SetReal(c, in_vr.as_ptr(), 32, inputs.as_ptr());
                status |= fmi2DoStep(c, t, workload::STEP, fmi2True);
                status |= fmi2GetReal(c, out_vr.as_ptr(), 16, out.as_mut_ptr());
            }
        });
        assert_eq!(status, fmi2OK);
        // The run really happened: rotor 4's estimated effectiveness has left 1 towards 0.4
        // (the estimator's time constant is well under the 2 s of the workload; 0.1 is loose).
        assert!(
            (out[15] - workload::K4).abs() < 0.1,
            "k_est[4] = {}",
            out[15]
        );
        fmi2FreeInstance(c);
        assert_eq!(n, 0, "allocations in {} FMI steps", table.len());
    }
}
