//! `fmi2FreeInstance` frees the FMU states the importer left: the live heap bytes of this test
//! binary (counted by its global allocator) are back where they were after an instance that
//! handed out states nobody freed is freed.

mod fmi_common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicIsize, Ordering};

use fmi2_export::abi::*;
use fmi_common::*;
use fmu_controller::model::FtStaController;

/// Live heap bytes of this process.
static LIVE: AtomicIsize = AtomicIsize::new(0);

struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size() as isize, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size() as isize, Ordering::SeqCst);
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// An instance that takes `states` FMU states and frees none of them before it is freed.
fn instance_leaving_states(states: usize) {
    let f = Fmu::new("leaves-states", false);
    f.init(0.0);
    for _ in 0..states {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s) }, fmi2OK);
    }
    drop(f);
}

#[test]
fn free_instance_frees_the_states_the_importer_did_not_free() {
    // Warm-up: whatever the runtime allocates once (thread locals, buffers) is allocated now.
    instance_leaving_states(1);
    let before = LIVE.load(Ordering::SeqCst);
    instance_leaving_states(8);
    let leaked = LIVE.load(Ordering::SeqCst) - before;
    // Eight snapshots hold at least eight copies of the model; anything below one copy is
    // noise of the test harness, not a state.
    let one_model = std::mem::size_of::<FtStaController>() as isize;
    assert!(
        leaked < one_model,
        "{leaked} bytes still allocated after fmi2FreeInstance (one model is {one_model} bytes)"
    );
}
