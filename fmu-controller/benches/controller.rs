//! Criterion benchmarks of the controller's per-step paths: `FlightController::step` alone,
//! the allocator alone, and one FMI communication step of the built FtStaController.so called
//! through the C ABI (`fmi2SetReal` of the 32 inputs + `fmi2DoStep` + `fmi2GetReal` of the 16
//! Real outputs), on the same replayed workload (benches/workload.rs).
//!
//! `cargo bench -p fmu-controller --bench controller` (run `cargo xtask fmu` first for the FMI
//! group; `FTSTA_FMU` overrides the FMU path).

use std::ffi::{c_void, CString};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use fmi2_export::abi::*;
use fmi2_export::Model;
use fmu_controller::model::FtStaController;
use ftsta_control::{ControllerConfig, FlightController, VehicleParams};

mod workload;

fn controller_step(c: &mut Criterion) {
    let table = workload::inputs();
    let mut ctl = FlightController::new(ControllerConfig::default()).unwrap();
    let mut i = 0;
    c.bench_function("controller/step", |b| {
        b.iter(|| {
            if i == 0 {
                // Back to the start of the replay (a copy of a few hundred bytes per 2000 steps).
                ctl.reset();
            }
            let out = ctl.step(black_box(&table[i]), workload::STEP);
            i = (i + 1) % table.len();
            black_box(out)
        })
    });
}

fn allocation(c: &mut Criterion) {
    let params = VehicleParams::default();
    let ctl = FlightController::new(ControllerConfig::default()).unwrap();
    let alloc = ctl.allocator();
    let weight = params.mass * params.gravity;
    let mut g = c.benchmark_group("allocation");
    // Hover, healthy: the exact solution (stage 1).
    let hover = [weight, 0.0, 0.0, 0.0];
    g.bench_function("hover_healthy", |b| {
        b.iter(|| alloc.allocate(black_box(&hover), black_box(&[1.0; 4])))
    });
    // The paper's fault at a manoeuvre: rotor 4 at k = 0.4, roll/pitch/yaw torques requested.
    let manoeuvre = [1.2 * weight, 0.02, -0.015, 0.004];
    g.bench_function("manoeuvre_k4_0.4", |b| {
        b.iter(|| alloc.allocate(black_box(&manoeuvre), black_box(&[1.0, 1.0, 1.0, 0.4])))
    });
    // A request beyond the rotor limits: desaturation with the bisection over roll/pitch.
    let beyond = [5.0 * weight, 0.3, 0.3, 0.05];
    g.bench_function("saturating_k4_0.2", |b| {
        b.iter(|| alloc.allocate(black_box(&beyond), black_box(&[1.0, 1.0, 1.0, 0.2])))
    });
    // Rotor 4 dead: three-rotor allocation, yaw given up.
    g.bench_function("dead_rotor_4", |b| {
        b.iter(|| alloc.allocate(black_box(&manoeuvre), black_box(&[1.0, 1.0, 1.0, 0.0])))
    });
    g.finish();
}

type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
type Setup = unsafe extern "C" fn(
    fmi2Component,
    fmi2Boolean,
    fmi2Real,
    fmi2Real,
    fmi2Boolean,
    fmi2Real,
) -> fmi2Status;
type Unary = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
type SetReal = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
) -> fmi2Status;
type GetReal = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Real,
) -> fmi2Status;
type DoStep = unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
type Free = unsafe extern "C" fn(fmi2Component);

/// The FMU binary: `binaries/linux64/FtStaController.so` unpacked from the FMU into `dir`.
fn fmu_binary(dir: &Path) -> Result<PathBuf, String> {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let fmu = std::env::var_os("FTSTA_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo.join("target/fmu/FtStaController.fmu"));
    let file = std::fs::File::open(&fmu).map_err(|e| {
        format!(
            "no FMU at `{}` ({e}): run `cargo xtask fmu` first",
            fmu.display()
        )
    })?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut so = zip
        .by_name("binaries/linux64/FtStaController.so")
        .map_err(|e| format!("{}: {e}", fmu.display()))?;
    let out = dir.join("FtStaController.so");
    let mut f = std::fs::File::create(&out).map_err(|e| e.to_string())?;
    std::io::copy(&mut so, &mut f).map_err(|e| e.to_string())?;
    Ok(out)
}

fn fmi_step(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let path = match fmu_binary(dir.path()) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("skipping fmi/per_step: {e}");
            return;
        }
    };
    // SAFETY: the library is this project's FMU, with the standard FMI 2.0 signatures.
    let lib = unsafe { libloading::Library::new(&path) }.unwrap();
    unsafe {
        let instantiate = *lib.get::<Instantiate>(b"fmi2Instantiate").unwrap();
        let setup = *lib.get::<Setup>(b"fmi2SetupExperiment").unwrap();
        let enter = *lib.get::<Unary>(b"fmi2EnterInitializationMode").unwrap();
        let exit = *lib.get::<Unary>(b"fmi2ExitInitializationMode").unwrap();
        let reset = *lib.get::<Unary>(b"fmi2Reset").unwrap();
        let set_real = *lib.get::<SetReal>(b"fmi2SetReal").unwrap();
        let get_real = *lib.get::<GetReal>(b"fmi2GetReal").unwrap();
        let do_step = *lib.get::<DoStep>(b"fmi2DoStep").unwrap();
        let free = *lib.get::<Free>(b"fmi2FreeInstance").unwrap();

        let callbacks = fmi2CallbackFunctions {
            // SAFETY: logging is off and the workload is valid, so the FMU never calls the logger.
            logger: fixed_logger_as_callback(fmi2SilentLogger),
            allocateMemory: Some(libc::calloc),
            freeMemory: Some(libc::free),
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut::<c_void>(),
        };
        let name = CString::new("bench").unwrap();
        let guid = CString::new(FtStaController::GUID).unwrap();
        let comp = instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            c"file:///tmp/resources".as_ptr(),
            &callbacks,
            fmi2False,
            fmi2False,
        );
        assert!(!comp.is_null(), "fmi2Instantiate failed");
        let table = workload::fmu_inputs();
        let in_vr = workload::input_value_references();
        let out_vr = workload::output_value_references();
        let start = |first: &[f64; 32]| {
            assert_eq!(setup(comp, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
            assert_eq!(enter(comp), fmi2OK);
            assert_eq!(set_real(comp, in_vr.as_ptr(), 32, first.as_ptr()), fmi2OK);
            assert_eq!(exit(comp), fmi2OK);
        };
        start(&table[0]);
        let mut i = 0;
        let mut out = [0.0; 16];
        c.bench_function("fmi/per_step", |b| {
            b.iter_custom(|iters| {
                let mut spent = Duration::ZERO;
                let mut t0 = Instant::now();
                for _ in 0..iters {
                    if i == table.len() {
                        // Start the replay again; the reset is not part of a step.
                        spent += t0.elapsed();
                        assert_eq!(reset(comp), fmi2OK);
                        start(&table[0]);
                        i = 0;
                        t0 = Instant::now();
                    }
                    let s = set_real(comp, in_vr.as_ptr(), 32, table[i].as_ptr())
                        | do_step(comp, i as f64 * workload::STEP, workload::STEP, fmi2True)
                        | get_real(comp, out_vr.as_ptr(), 16, out.as_mut_ptr());
                    debug_assert_eq!(s, fmi2OK);
                    black_box(&out);
                    i += 1;
                }
                spent + t0.elapsed()
            })
        });
        free(comp);
    }
}

criterion_group!(benches, controller_step, allocation, fmi_step);
criterion_main!(benches);
