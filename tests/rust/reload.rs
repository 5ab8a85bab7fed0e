//! Shared by the FMU crates' `tests/reload.rs` (included with `#[path]`, each test passing its
//! library's name and GUID): loading and unloading an FMU library must not strand heap memory.
//! A variable table built on the heap once per load would be lost on every reload, which a
//! host that reloads the library (as some importers do per simulation) pays each time.
//!
//! Each cycle loads a fresh copy of the cdylib (a new file, so the dynamic loader maps a new
//! image whichever way it treats `dlclose`), instantiates and frees one instance (which reads
//! the whole table) and unloads it. The heap in use (glibc `mallinfo2().uordblks`, which counts
//! every `malloc` of the process, the library's included) must not grow with the cycles.
//! Linux with glibc only (`mallinfo2`): the including test is `cfg`-gated on that.

use std::ffi::{c_char, c_int, c_void, CString};
use std::path::PathBuf;

/// glibc's `struct mallinfo2` (all fields `size_t`).
#[repr(C)]
#[derive(Default)]
struct MallInfo2 {
    arena: usize,
    ordblks: usize,
    smblks: usize,
    hblks: usize,
    hblkhd: usize,
    usmblks: usize,
    fsmblks: usize,
    uordblks: usize,
    fordblks: usize,
    keepcost: usize,
}

extern "C" {
    fn mallinfo2() -> MallInfo2;
}

fn heap_in_use() -> usize {
    // SAFETY: mallinfo2 only reads the allocator's statistics.
    let m = unsafe { mallinfo2() };
    m.uordblks + m.hblkhd
}

/// `fmi2CallbackFunctions`; the logger is declared without its variadic tail, which this test
/// never reads (nothing is logged: logging is off and every call succeeds).
#[repr(C)]
struct Callbacks {
    logger: extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    allocate_memory: extern "C" fn(usize, usize) -> *mut c_void,
    free_memory: extern "C" fn(*mut c_void),
    step_finished: *const c_void,
    component_environment: *mut c_void,
}

extern "C" fn logger(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
) {
}
extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    extern "C" {
        fn calloc(n: usize, size: usize) -> *mut c_void;
    }
    // SAFETY: plain libc calloc.
    unsafe { calloc(n, size) }
}
extern "C" fn free(p: *mut c_void) {
    extern "C" {
        fn free(p: *mut c_void);
    }
    // SAFETY: `p` comes from `allocate` (or is null).
    unsafe { free(p) }
}

type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const Callbacks,
    c_int,
    c_int,
) -> *mut c_void;
type FreeInstance = unsafe extern "C" fn(*mut c_void);

/// The cdylib `lib<lib_name>.so` Cargo built beside the running test
/// (`target/<profile>/deps/`).
fn cdylib(lib_name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let name = format!("lib{lib_name}.so");
    [deps.join(&name), deps.parent().unwrap().join(&name)]
        .into_iter()
        .find(|p| p.exists())
        .unwrap_or_else(|| panic!("{name} not found next to {}", exe.display()))
}

/// Heap growth over one load–instantiate–free–unload cycle of a fresh copy of the library.
fn cycle(dir: &std::path::Path, n: usize, source: &std::path::Path, guid: &str) {
    let copy = dir.join(format!("copy{n}.so"));
    std::fs::copy(source, &copy).unwrap();
    // SAFETY: the library is this crate's own FMU; its initialisers have no preconditions.
    let lib = unsafe { libloading::Library::new(&copy) }.unwrap();
    let callbacks = Callbacks {
        logger,
        allocate_memory: allocate,
        free_memory: free,
        step_finished: std::ptr::null(),
        component_environment: std::ptr::null_mut(),
    };
    let name = CString::new("reload").unwrap();
    let guid = CString::new(guid).unwrap();
    let resources = CString::new("file:///tmp").unwrap();
    // SAFETY: the FMI 2.0 signatures of the two functions, valid arguments (co-simulation = 1).
    unsafe {
        let instantiate: libloading::Symbol<Instantiate> = lib.get(b"fmi2Instantiate").unwrap();
        let free_instance: libloading::Symbol<FreeInstance> = lib.get(b"fmi2FreeInstance").unwrap();
        let c = instantiate(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            resources.as_ptr(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null(), "fmi2Instantiate failed");
        free_instance(c);
    }
    lib.close().unwrap();
    std::fs::remove_file(&copy).unwrap();
}

/// Loads, instantiates, frees and unloads fresh copies of the FMU library `lib<lib_name>.so`
/// (model GUID `guid`) and fails if the heap grows with the cycles.
pub fn assert_reloading_strands_no_heap_memory(lib_name: &str, guid: &str) {
    let source = cdylib(lib_name);
    let dir = tempfile::tempdir().unwrap();
    // Warm-up: the first cycle may allocate what the process keeps anyway (the loader's and
    // libloading's first-use state, stdio buffers).
    cycle(dir.path(), 0, &source, guid);
    let before = heap_in_use();
    const CYCLES: usize = 10;
    for n in 1..=CYCLES {
        cycle(dir.path(), n, &source, guid);
    }
    let growth = heap_in_use().saturating_sub(before);
    eprintln!("heap growth over {CYCLES} cycles: {growth} bytes");
    // A heap-built table strands its names, descriptions and rows on every load (tens of KB);
    // 4 KB per cycle leaves room for the loader's own bookkeeping of a not yet unmapped image.
    assert!(
        growth <= CYCLES * 4096,
        "the heap grew by {growth} bytes over {CYCLES} load/unload cycles ({} per cycle)",
        growth / CYCLES
    );
}
