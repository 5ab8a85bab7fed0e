//! FMU states: get/set/free rewinds exactly, serialization round-trips within an instance, into
//! a fresh instance and into another process, holds no pointers, and refuses every truncated or
//! corrupted blob with fmi2Error.

mod fmi_common;

use fmi2_export::abi::*;
use fmi2_export::state::{STATE_FORMAT_VERSION, STATE_MAGIC};
use fmi_common::*;
use rand::SeedableRng;

const H: f64 = 0.002;

/// The input samples of a run (seeded, identical in every process).
fn samples(n: usize) -> Vec<Vec<f64>> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(2024);
    (0..n).map(|_| sample_inputs(&mut rng, false)).collect()
}

/// Steps `from..to` of the run, returning the outputs after each.
fn run(f: &Fmu, inputs: &[Vec<f64>], from: usize, to: usize) -> Vec<Vec<f64>> {
    (from..to)
        .map(|i| {
            f.set_inputs(&inputs[i]);
            assert_eq!(f.do_step(i as f64 * H, H), fmi2OK, "step {i}: {}", f.dump());
            f.outputs()
        })
        .collect()
}

/// The serialized state of `f` after the first `steps` of `inputs` (the state taken, serialized
/// and freed).
fn serialized_after(f: &Fmu, inputs: &[Vec<f64>], steps: usize) -> Vec<u8> {
    run(f, inputs, 0, steps);
    let s = get_state(f);
    let bytes = serialize(f, s);
    free_state(f, s);
    bytes
}

fn started(name: &str) -> Fmu {
    let f = Fmu::new(name, false);
    f.enter_init(0.0);
    // A parameter away from its start value, so the state must carry parameters too.
    assert_eq!(f.set_real("gains.phi.k", 55.0), fmi2OK);
    unsafe { assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK) };
    f
}

#[test]
fn get_and_set_fmu_state_rewind_exactly() {
    let inputs = samples(400);
    let f = started("rewind");
    run(&f, &inputs, 0, 150);
    let saved_outputs = f.outputs();
    let s = get_state(&f);
    let first = run(&f, &inputs, 150, 400);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, fmi2OK);
    // The outputs are those at the saved point at once, and the continuation is identical
    // (super-twisting integrals, estimator, held command and time all restored).
    assert_eq!(f.outputs(), saved_outputs);
    assert_eq!(run(&f, &inputs, 150, 400), first);
    // Overwriting an existing state (fmi2GetFMUstate with a non-NULL state) works too.
    let mut s2 = s;
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s2) }, fmi2OK);
    assert_eq!(s2, s);
    free_state(&f, s);
    let mut null: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut null) }, fmi2OK);
}

#[test]
fn serialized_states_continue_in_the_same_and_in_a_fresh_instance() {
    let inputs = samples(300);
    let f = started("serialize");
    let bytes = serialized_after(&f, &inputs, 100);
    let reference = run(&f, &inputs, 100, 300);

    let (status, s) = deserialize(&f, &bytes);
    assert_eq!(status, fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, fmi2OK);
    assert_eq!(run(&f, &inputs, 100, 300), reference);
    free_state(&f, s);

    // A fresh instance, straight after fmi2Instantiate.
    let g = Fmu::new("fresh", false);
    let (status, s) = deserialize(&g, &bytes);
    assert_eq!(status, fmi2OK);
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, s) }, fmi2OK);
    assert_eq!(
        g.get_real("gains.phi.k"),
        55.0,
        "parameters are part of the state"
    );
    assert_eq!(run(&g, &inputs, 100, 300), reference);
    free_state(&g, s);
}

#[test]
fn serialized_states_hold_no_pointers() {
    // Two instances with the same history, and their states, live at different addresses:
    // byte-identical blobs mean no address went into them.
    let inputs = samples(50);
    let a = started("ptr-a");
    let b = started("ptr-b");
    run(&a, &inputs, 0, 50);
    run(&b, &inputs, 0, 50);
    let (sa, sb) = (get_state(&a), get_state(&b));
    assert_ne!(sa, sb);
    assert_eq!(serialize(&a, sa), serialize(&b, sb));
    let bytes = serialize(&a, sa);
    assert_eq!(&bytes[..8], STATE_MAGIC);
    assert_eq!(
        u32::from_le_bytes(bytes[8..12].try_into().unwrap()),
        STATE_FORMAT_VERSION
    );
    free_state(&a, sa);
    free_state(&b, sb);
}

#[test]
fn truncated_or_corrupted_blobs_are_refused() {
    let inputs = samples(20);
    let f = started("corrupt-src");
    let bytes = serialized_after(&f, &inputs, 20);
    let g = Fmu::new("corrupt", false);
    let reset = |g: &Fmu| assert_eq!(unsafe { fmi2Reset(g.c) }, fmi2OK);
    // Every truncation, and one byte too many.
    for len in 0..bytes.len() {
        let (status, state) = deserialize(&g, &bytes[..len]);
        assert_eq!(status, fmi2Error, "truncated to {len}");
        assert!(state.is_null());
        reset(&g);
    }
    let mut long = bytes.clone();
    long.push(0);
    assert_eq!(deserialize(&g, &long).0, fmi2Error);
    reset(&g);
    // Every single-bit flip (CRC-32 detects all of them).
    for i in 0..bytes.len() {
        for bit in [0x01u8, 0x80] {
            let mut bad = bytes.clone();
            bad[i] ^= bit;
            let (status, _) = deserialize(&g, &bad);
            assert_eq!(status, fmi2Error, "byte {i} ^ {bit:#x}");
            reset(&g);
        }
    }
    assert!(g.logged(fmi2Error, &["checksum"]), "{}", g.dump());
    assert!(g.logged(fmi2Error, &["truncated"]), "{}", g.dump());
    // A consistent checksum over a changed version or garbage payload is refused as well.
    let reseal = |mut b: Vec<u8>| {
        let n = b.len() - 4;
        let crc = crc32(&b[..n]);
        b[n..].copy_from_slice(&crc.to_le_bytes());
        b
    };
    let mut next = bytes.clone();
    let unknown = STATE_FORMAT_VERSION + 1;
    next[8..12].copy_from_slice(&unknown.to_le_bytes());
    assert_eq!(deserialize(&g, &reseal(next)).0, fmi2Error);
    assert!(g.logged(fmi2Error, &[&format!("format version {unknown}")]));
    reset(&g);
    let header = 8 + 4 + 2 + GUID.len() + 8;
    let mut garbage = bytes.clone();
    for b in &mut garbage[header + 17..bytes.len() - 4] {
        *b = 0xff;
    }
    assert_eq!(deserialize(&g, &reseal(garbage)).0, fmi2Error);
    reset(&g);
    // Too small a buffer for fmi2SerializeFMUstate.
    let s = get_state(&f);
    let mut small = vec![0u8; 8];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, s, small.as_mut_ptr() as *mut fmi2Byte, small.len()) },
        fmi2Error
    );
}

const CHILD_ENV: &str = "FTSTA_STATE_CHILD";

/// The child's half of `a_state_continues_in_another_process`: reads a blob, restores it in a
/// fresh instance, continues the run and writes the outputs' bits.
fn continue_as_child(dir: &std::path::Path) {
    let bytes = std::fs::read(dir.join("state.bin")).unwrap();
    let inputs = samples(300);
    let f = Fmu::new("child", false);
    let (status, s) = deserialize(&f, &bytes);
    assert_eq!(status, fmi2OK, "{}", f.dump());
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, fmi2OK);
    let rows = run(&f, &inputs, 100, 300);
    let text: Vec<String> = rows
        .iter()
        .flatten()
        .map(|v| format!("{:016x}", v.to_bits()))
        .collect();
    std::fs::write(dir.join("outputs.txt"), text.join("\n")).unwrap();
}

#[test]
fn a_state_continues_in_another_process() {
    // Run again by itself as the child process, with the blob's folder in the environment.
    if let Some(dir) = std::env::var_os(CHILD_ENV) {
        continue_as_child(std::path::Path::new(&dir));
        return;
    }
    let inputs = samples(300);
    let f = started("parent");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("state.bin"),
        serialized_after(&f, &inputs, 100),
    )
    .unwrap();
    let reference: Vec<String> = run(&f, &inputs, 100, 300)
        .iter()
        .flatten()
        .map(|v| format!("{:016x}", v.to_bits()))
        .collect();
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "a_state_continues_in_another_process",
            "--test-threads=1",
        ])
        .env(CHILD_ENV, dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "child failed: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    let child = std::fs::read_to_string(dir.path().join("outputs.txt"))
        .expect("the child wrote its outputs");
    // Bit for bit: the other process continues exactly.
    assert_eq!(child.lines().collect::<Vec<_>>(), reference);
}

#[test]
fn the_fmu_never_calls_the_importers_memory_functions() {
    // canNotUseMemoryManagementFunctions="true": allocateMemory/freeMemory are never called,
    // even through instantiation, states, serialization and freeing.
    unsafe extern "C" fn refuse_alloc(_: usize, _: usize) -> *mut std::ffi::c_void {
        std::process::abort()
    }
    unsafe extern "C" fn refuse_free(_: *mut std::ffi::c_void) {
        std::process::abort()
    }
    let log = Log::default();
    let mut cb = callbacks(&log);
    cb.allocateMemory = Some(refuse_alloc);
    cb.freeMemory = Some(refuse_free);
    let c = instantiate_cs("mem", &cb, true);
    unsafe {
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), fmi2OK);
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), fmi2OK);
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), fmi2OK);
        assert_eq!(fmi2SetFMUstate(c, s), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(c, &mut s), fmi2OK);
        fmi2FreeInstance(c);
    }
}
