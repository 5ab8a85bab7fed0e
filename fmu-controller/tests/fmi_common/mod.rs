//! Test host for the exported FMI functions, called directly as Rust functions: a capturing
//! logger, instance lifecycle helpers and name-based access through the variable table.
#![allow(dead_code)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::Mutex;

use fmi2_export::abi::*;
use fmi2_export::{Causality, Model, Value};
use fmu_controller::model::FtStaController;
/// The FMU's 34 FMI 2.0 functions, called in-process: the crate `FtStaController.so` is built
/// from.
pub use fmu_controller_cdylib::exports::*;

mod input_slot;
pub use input_slot::input_slot;

/// One logger call.
#[derive(Debug, Clone)]
pub struct Record {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    pub format: String,
    pub message: String,
}

/// Where the logger of one instance writes (its address is the component environment).
#[derive(Debug, Default)]
pub struct Log {
    pub records: Mutex<Vec<Record>>,
}

unsafe fn string(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".into()
    } else {
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The FMU always calls the logger as `logger(env, name, status, category, "%s", message)`:
/// exactly one variadic argument, a `char*`. On the SysV x86-64 and AAPCS64 (Linux) ABIs a
/// variadic pointer argument is passed exactly like a sixth fixed one, so this fixed-arity
/// function receives it; it records the format so the tests can check it is "%s".
unsafe extern "C" fn capture(
    env: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    arg: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    let format = unsafe { string(format) };
    let message = if format == "%s" {
        unsafe { string(arg) }
    } else {
        // Anything else would have been formatted by printf with unknown arguments.
        format!("<format was {format:?}, not \"%s\">")
    };
    let record = Record {
        instance: unsafe { string(instance) },
        status,
        category: unsafe { string(category) },
        format,
        message,
    };
    log.records.lock().unwrap().push(record);
}

#[cfg(not(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
)))]
compile_error!("the capturing test logger relies on the Linux x86-64/aarch64 variadic ABI");

/// The signature every test logger here has: the one call shape the FMU uses (a single `char*`
/// after the message, never more variadic arguments).
pub type FixedLogger = fmi2FixedLogger;

/// `logger` as the FMI callback type.
pub fn as_callback_logger(logger: FixedLogger) -> fmi2CallbackLogger {
    // SAFETY: the targets are limited to the ones `fixed_logger_as_callback` allows (above), and
    // the FMU only calls with one `char*`.
    unsafe { fixed_logger_as_callback(logger) }
}

/// The capturing logger as the FMI callback type.
pub fn capture_logger() -> fmi2CallbackLogger {
    as_callback_logger(capture)
}

/// Takes an FMU state of `f` (asserting fmi2OK and a non-null handle).
pub fn get_state(f: &Fmu) -> fmi2FMUstate {
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        unsafe { fmi2GetFMUstate(f.c, &mut s) },
        fmi2OK,
        "{}",
        f.dump()
    );
    assert!(!s.is_null());
    s
}

/// Serializes the FMU state `s` of `f` (asserting fmi2OK for the size and the bytes).
pub fn serialize(f: &Fmu, s: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(f.c, s, &mut size) },
        fmi2OK
    );
    let mut buf = vec![0u8; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, s, buf.as_mut_ptr() as *mut fmi2Byte, size) },
        fmi2OK
    );
    buf
}

/// Deserializes `bytes` into `f`: the status and the state (null unless fmi2OK).
pub fn deserialize(f: &Fmu, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
    let mut s: fmi2FMUstate = std::ptr::null_mut();
    // One spare byte so an empty blob still has a valid pointer.
    let mut buffer = bytes.to_vec();
    buffer.push(0);
    let status = unsafe {
        fmi2DeSerializeFMUstate(f.c, buffer.as_ptr() as *const fmi2Byte, bytes.len(), &mut s)
    };
    (status, s)
}

/// Frees the FMU state `s` of `f`, asserting fmi2OK and that the handle is cleared.
pub fn free_state(f: &Fmu, mut s: fmi2FMUstate) {
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut s) }, fmi2OK);
    assert!(s.is_null(), "fmi2FreeFMUstate must clear the pointer");
}

/// CRC-32 (IEEE), bitwise: an implementation independent of the FMU's crc32fast.
pub fn crc32(data: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &b in data {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

pub const GUID: &str = FtStaController::GUID;

/// Callbacks with the capturing logger writing into `log`.
pub fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: capture_logger(),
        allocateMemory: Some(libc::calloc),
        freeMemory: Some(libc::free),
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

/// An instance with its log; freed on drop.
pub struct Fmu {
    pub c: fmi2Component,
    pub log: Box<Log>,
    pub callbacks: Box<fmi2CallbackFunctions>,
}

/// `fmi2Instantiate` of a Co-Simulation instance called `name` with `callbacks`, resources in
/// `file:///tmp/resources`, not visible, logging `logging_on`; NULL when the FMU refuses. (The
/// FMU copies the name and the callbacks, so neither needs to outlive the call.)
pub fn instantiate_cs(
    name: &str,
    callbacks: &fmi2CallbackFunctions,
    logging_on: bool,
) -> fmi2Component {
    let name = CString::new(name).unwrap();
    let guid = CString::new(GUID).unwrap();
    // SAFETY: NUL-terminated strings and a valid callback struct, all read during the call.
    unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            c"file:///tmp/resources".as_ptr(),
            callbacks,
            fmi2False,
            logging_on as fmi2Boolean,
        )
    }
}

impl Fmu {
    /// Instantiates a Co-Simulation instance named `name`.
    pub fn new(name: &str, logging_on: bool) -> Fmu {
        Fmu::try_new(name, logging_on).expect("fmi2Instantiate returned NULL")
    }

    pub fn try_new(name: &str, logging_on: bool) -> Result<Fmu, Box<Log>> {
        let log = Box::<Log>::default();
        let callbacks = Box::new(callbacks(&log));
        let name = CString::new(name).unwrap();
        let guid = CString::new(GUID).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                c"file:///tmp/ft%20sta/resources".as_ptr(),
                &*callbacks,
                fmi2False,
                logging_on as fmi2Boolean,
            )
        };
        if c.is_null() {
            Err(log)
        } else {
            Ok(Fmu { c, log, callbacks })
        }
    }

    pub fn records(&self) -> Vec<Record> {
        self.log.records.lock().unwrap().clone()
    }

    pub fn clear_log(&self) {
        self.log.records.lock().unwrap().clear();
    }

    /// Some record with `status` whose message contains every needle.
    pub fn logged(&self, status: fmi2Status, needles: &[&str]) -> bool {
        self.records()
            .iter()
            .any(|r| r.status == status && needles.iter().all(|n| r.message.contains(n)))
    }

    pub fn dump(&self) -> String {
        self.records()
            .iter()
            .map(|r| format!("[{} {}] {}", r.status, r.category, r.message))
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// setupExperiment(0) + enterInitializationMode.
    pub fn enter_init(&self, start: f64) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, start, 0, 0.0), fmi2OK);
            assert_eq!(
                fmi2EnterInitializationMode(self.c),
                fmi2OK,
                "{}",
                self.dump()
            );
        }
    }

    /// Through initialization into stepComplete.
    pub fn init(&self, start: f64) {
        self.enter_init(start);
        unsafe {
            assert_eq!(
                fmi2ExitInitializationMode(self.c),
                fmi2OK,
                "{}",
                self.dump()
            )
        };
    }

    pub fn set_real(&self, name: &str, v: f64) -> fmi2Status {
        let vr = [vr(name)];
        unsafe { fmi2SetReal(self.c, vr.as_ptr(), 1, [v].as_ptr()) }
    }

    pub fn set_reals(&self, names: &[&str], values: &[f64]) -> fmi2Status {
        let vrs: Vec<_> = names.iter().map(|n| vr(n)).collect();
        unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn set_integer(&self, name: &str, v: i32) -> fmi2Status {
        let vr = [vr(name)];
        unsafe { fmi2SetInteger(self.c, vr.as_ptr(), 1, [v].as_ptr()) }
    }

    /// The value of `name` through the getter `get` (`function` in the failure message), which
    /// must return fmi2OK; `fill` is what the array holds before the call.
    fn get_one<T: Copy>(
        &self,
        name: &str,
        function: &str,
        fill: T,
        get: unsafe extern "C" fn(
            fmi2Component,
            *const fmi2ValueReference,
            usize,
            *mut T,
        ) -> fmi2Status,
    ) -> T {
        let vr = [vr(name)];
        let mut v = [fill];
        // SAFETY: one value reference and room for one value.
        let status = unsafe { get(self.c, vr.as_ptr(), 1, v.as_mut_ptr()) };
        assert_eq!(status, fmi2OK, "{function}({name}): {}", self.dump());
        v[0]
    }

    pub fn get_real(&self, name: &str) -> f64 {
        self.get_one(name, "fmi2GetReal", f64::NAN, fmi2GetReal)
    }

    pub fn get_integer(&self, name: &str) -> i32 {
        self.get_one(name, "fmi2GetInteger", i32::MIN, fmi2GetInteger)
    }

    pub fn get_boolean(&self, name: &str) -> bool {
        self.get_one(name, "fmi2GetBoolean", -1, fmi2GetBoolean) == fmi2True
    }

    /// All outputs in table order (the Boolean as 0/1).
    pub fn outputs(&self) -> Vec<f64> {
        output_names()
            .iter()
            .map(|n| {
                if *n == "saturated" {
                    self.get_boolean(n) as i32 as f64
                } else if !is_real(n) {
                    self.get_integer(n) as f64
                } else {
                    self.get_real(n)
                }
            })
            .collect()
    }

    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, fmi2True) }
    }

    /// Sets every input from `inputs` (table order of `input_names`).
    pub fn set_inputs(&self, inputs: &[f64]) {
        let names = input_names();
        assert_eq!(self.set_reals(&names, inputs), fmi2OK, "{}", self.dump());
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// Value reference of `name` (from the table, as an importer reads it from the description).
pub fn vr(name: &str) -> fmi2ValueReference {
    FtStaController::variables()
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable `{name}`")) as fmi2ValueReference
}

pub fn names_with(causality: Causality) -> Vec<&'static str> {
    FtStaController::variables()
        .iter()
        .filter(|v| v.causality == causality)
        .map(|v| v.name)
        .collect()
}

pub fn input_names() -> Vec<&'static str> {
    names_with(Causality::Input)
}

pub fn output_names() -> Vec<&'static str> {
    names_with(Causality::Output)
}

pub fn is_real(name: &str) -> bool {
    matches!(
        FtStaController::variables()[vr(name) as usize].value,
        Value::Real { .. }
    )
}

/// The library's inputs for an FMU input vector (independent mapping, by name).
pub fn library_inputs(values: &[f64]) -> ftsta_control::ControllerInputs {
    let mut i = ftsta_control::ControllerInputs::default();
    for (name, &v) in input_names().iter().zip(values) {
        match input_slot(&mut i, name) {
            Some(slot) => *slot = v,
            // Position references: read only by the position loop (outer_loop = 1, not the
            // default) and the loss modes, which the sliding-mode controller alone does not
            // have. The attitude quaternion: read only with attitude_input = 1 (not the default).
            None if name.starts_with("ref.x")
                || name.starts_with("ref.y")
                || matches!(*name, "q.w" | "q.x" | "q.y" | "q.z") => {}
            None => panic!("unmapped input {name}"),
        }
    }
    i
}

/// The library's outputs as the FMU's output vector (independent mapping, by name).
pub fn library_outputs(o: &ftsta_control::ControllerOutputs) -> Vec<f64> {
    output_names()
        .iter()
        .map(|name| match *name {
            "omega_cmd[1]" => o.omega_cmd[0],
            "omega_cmd[2]" => o.omega_cmd[1],
            "omega_cmd[3]" => o.omega_cmd[2],
            "omega_cmd[4]" => o.omega_cmd[3],
            "u.thrust" => o.u[0],
            "u.tau_phi" => o.u[1],
            "u.tau_theta" => o.u[2],
            "u.tau_psi" => o.u[3],
            "s.z" => o.s[0],
            "s.phi" => o.s[1],
            "s.theta" => o.s[2],
            "s.psi" => o.s[3],
            "k_est[1]" => o.k_est[0],
            "k_est[2]" => o.k_est[1],
            "k_est[3]" => o.k_est[2],
            "k_est[4]" => o.k_est[3],
            "saturated" => o.saturated as i32 as f64,
            // The library's sliding-mode controller alone is the normal mode, no rotor lost.
            "mode" | "lost_rotor" => 0.0,
            other => panic!("unmapped output {other}"),
        })
        .collect()
}

/// A deterministic, varied input sample near hover (seeded, so runs are reproducible).
pub fn sample_inputs(rng: &mut impl rand::Rng, k_ext: bool) -> Vec<f64> {
    input_names()
        .iter()
        .map(|name| {
            // The quaternion (read only with attitude_input = 1) draws nothing, so the samples of
            // the other inputs are those of the table before it was added.
            if name.starts_with("q.") {
                return if *name == "q.w" { 1.0 } else { 0.0 };
            }
            let u: f64 = rng.random_range(-1.0..1.0);
            match *name {
                "z" | "ref.z" => 1.0 + 0.5 * u,
                n if n.starts_with("omega_meas") => 360.0 + 40.0 * u,
                n if n.starts_with("k_ext") => {
                    if k_ext {
                        0.75 + 0.25 * u
                    } else {
                        1.0
                    }
                }
                "phi" | "theta" | "ref.phi" | "ref.theta" => 0.2 * u,
                "psi" | "ref.psi" => 2.0 * u,
                _ => 0.5 * u,
            }
        })
        .collect()
}

/// The bytes of the entry `name` of the FMU archive at `archive`; panics naming what is missing.
pub fn archive_entry(archive: &std::path::Path, name: &str) -> Vec<u8> {
    use std::io::Read;
    let file = std::fs::File::open(archive)
        .unwrap_or_else(|e| panic!("cannot open {}: {e}", archive.display()));
    let mut zip = zip::ZipArchive::new(file).expect("the FMU is a zip archive");
    let mut e = zip
        .by_name(name)
        .unwrap_or_else(|_| panic!("{name} missing from {}", archive.display()));
    let mut bytes = Vec::new();
    e.read_to_end(&mut bytes).unwrap();
    bytes
}
