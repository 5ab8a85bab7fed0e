//! The packaged `FtStaController.fmu` (from `cargo xtask fmu`): its contents, its dynamic
//! symbols (exactly the 34 FMI 2.0 CS functions and the functions of `fmi3Functions.h`), and a
//! run through the third-party `fmi` crate importer that reads the same outputs as the library
//! called directly.

mod fmi_common;

use std::path::PathBuf;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::{FmiImport, FmiInstance};
use fmi_common::{
    archive_entry, input_names, library_inputs, library_outputs, output_names, sample_inputs,
};
use ftsta_control::{ControllerConfig, FlightController};
use rand::SeedableRng;

// The 34 functions of an FMI 2.0 Co-Simulation FMU (fmi2Functions.h, common and CS parts), as
// the abuse tests' call model lists them from the standard.
use fmi_fuzz::calls::FUNCTIONS as FMI2_CS_FUNCTIONS;

/// Every function of the official `fmi3Functions.h` (the library serves the FMI 3.0 archive
/// too; the functions of the interfaces and features it lacks return fmi3Error).
const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3ActivateModelPartition",
    "fmi3CompletedIntegratorStep",
    "fmi3DeserializeFMUState",
    "fmi3DoStep",
    "fmi3EnterConfigurationMode",
    "fmi3EnterContinuousTimeMode",
    "fmi3EnterEventMode",
    "fmi3EnterInitializationMode",
    "fmi3EnterStepMode",
    "fmi3EvaluateDiscreteStates",
    "fmi3ExitConfigurationMode",
    "fmi3ExitInitializationMode",
    "fmi3FreeFMUState",
    "fmi3FreeInstance",
    "fmi3GetAdjointDerivative",
    "fmi3GetBinary",
    "fmi3GetBoolean",
    "fmi3GetClock",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetContinuousStates",
    "fmi3GetDirectionalDerivative",
    "fmi3GetEventIndicators",
    "fmi3GetFMUState",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt16",
    "fmi3GetInt32",
    "fmi3GetInt64",
    "fmi3GetInt8",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetOutputDerivatives",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3GetString",
    "fmi3GetUInt16",
    "fmi3GetUInt32",
    "fmi3GetUInt64",
    "fmi3GetUInt8",
    "fmi3GetVariableDependencies",
    "fmi3GetVersion",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateScheduledExecution",
    "fmi3Reset",
    "fmi3SerializeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SetBinary",
    "fmi3SetBoolean",
    "fmi3SetClock",
    "fmi3SetContinuousStates",
    "fmi3SetDebugLogging",
    "fmi3SetFMUState",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt16",
    "fmi3SetInt32",
    "fmi3SetInt64",
    "fmi3SetInt8",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3SetString",
    "fmi3SetTime",
    "fmi3SetUInt16",
    "fmi3SetUInt32",
    "fmi3SetUInt64",
    "fmi3SetUInt8",
    "fmi3Terminate",
    "fmi3UpdateDiscreteStates",
];

fn fmu_path() -> PathBuf {
    let path = std::env::var_os("FTSTA_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../target/fmu/FtStaController.fmu"
            ))
        });
    assert!(
        path.exists(),
        "{} not found: run `cargo xtask fmu` first (or set FTSTA_FMU)",
        path.display()
    );
    path
}

fn entry(name: &str) -> Vec<u8> {
    archive_entry(&fmu_path(), name)
}

#[test]
fn the_package_holds_the_description_the_binary_and_the_documentation() {
    let committed = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../modelDescription/modelDescription.xml"
    ))
    .unwrap();
    assert_eq!(
        entry("modelDescription.xml"),
        committed,
        "stale FMU: run `cargo xtask fmu`"
    );
    // Which build the archive holds, so a timing tool can tell a test-profile FMU (what
    // `cargo xtask test` packages) from the release one.
    let build = String::from_utf8(entry("documentation/build.txt")).unwrap();
    assert!(
        ["profile = release\n", "profile = test\n"]
            .iter()
            .any(|p| build.starts_with(p)),
        "documentation/build.txt names no profile: {build:?}"
    );
    let html = String::from_utf8(entry("documentation/index.html")).unwrap();
    for name in input_names().into_iter().chain(output_names()) {
        assert!(
            html.contains(&format!("<code>{name}</code>")),
            "{name} undocumented"
        );
    }
    assert!(html.contains("Sampling and stepping") && html.contains("The method as implemented"));
    let so = entry("binaries/linux64/FtStaController.so");
    assert_eq!(&so[..4], b"\x7fELF");
    let file = std::fs::File::open(fmu_path()).unwrap();
    let zip = zip::ZipArchive::new(file).unwrap();
    let names: Vec<String> = zip.file_names().map(|n| n.unwrap().into_owned()).collect();
    assert!(
        !names.iter().any(|n| n.starts_with("sources/")),
        "no sources needed: {names:?}"
    );
}

#[test]
fn the_binary_exports_exactly_the_34_fmi2_and_the_fmi3_functions() {
    let dir = tempfile::tempdir().unwrap();
    let so = dir.path().join("FtStaController.so");
    std::fs::write(&so, entry("binaries/linux64/FtStaController.so")).unwrap();
    let out = std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&so)
        .output()
        .expect("nm (binutils) is needed");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut symbols: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().last().map(str::to_string))
        .collect();
    symbols.sort();
    let mut expected: Vec<String> = FMI2_CS_FUNCTIONS
        .iter()
        .chain(&FMI3_FUNCTIONS)
        .map(|s| s.to_string())
        .collect();
    expected.sort();
    assert_eq!(symbols, expected);
}

#[test]
fn the_fmi_crate_imports_the_fmu_and_reads_the_librarys_outputs() {
    let import: Fmi2Import = fmi::import::from_path(fmu_path()).expect("fmi crate import");
    let md = import.model_description();
    let vr = |name: &str| {
        md.model_variables
            .variables
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{name}"))
            .value_reference
    };
    let inputs: Vec<u32> = input_names().iter().map(|n| vr(n)).collect();
    let real_outputs: Vec<&str> = output_names()
        .into_iter()
        .filter(|n| fmi_common::is_real(n))
        .collect();
    let int_outputs: Vec<u32> = output_names()
        .into_iter()
        .filter(|n| !fmi_common::is_real(n) && *n != "saturated")
        .map(&vr)
        .collect();
    let outputs: Vec<u32> = real_outputs.iter().map(|n| vr(n)).collect();
    let mut inst = import
        .instantiate_cs("fmi-crate", false, false)
        .expect("instantiate");
    assert_eq!(FmiInstance::get_version(&inst), "2.0");
    FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, None).expect("enter init");
    let mut rng = rand::rngs::StdRng::seed_from_u64(99);
    let samples: Vec<Vec<f64>> = (0..50).map(|_| sample_inputs(&mut rng, false)).collect();
    Common::set_real(&mut inst, &inputs, &samples[0]).unwrap();
    FmiInstance::exit_initialization_mode(&mut inst).expect("exit init");
    let mut lib = FlightController::new(ControllerConfig::default()).unwrap();
    let h = 0.005;
    for (i, x) in samples.iter().enumerate() {
        Common::set_real(&mut inst, &inputs, x).unwrap();
        inst.do_step(i as f64 * h, h, true).expect("do_step");
        let mut got = vec![0.0; outputs.len()];
        Common::get_real(&mut inst, &outputs, &mut got).unwrap();
        let mut sat = [0];
        Common::get_boolean(&mut inst, &[vr("saturated")], &mut sat).unwrap();
        got.push(sat[0] as f64);
        let mut ints = vec![0; int_outputs.len()];
        Common::get_integer(&mut inst, &int_outputs, &mut ints).unwrap();
        got.extend(ints.iter().map(|&v| v as f64));
        let expected = library_outputs(&lib.step(&library_inputs(x), h).unwrap());
        // Same arithmetic on the same values in the same order: bitwise equal.
        assert_eq!(got, expected, "step {i}");
    }
    // FMU state through the third-party importer (canGetAndSetFMUstate, canSerializeFMUstate).
    let state = inst.get_fmu_state().expect("get state");
    let bytes = inst.serialize_fmu_state(&state).expect("serialize");
    let restored = inst.deserialize_fmu_state(&bytes).expect("deserialize");
    let set: Result<_, _> = inst.set_fmu_state(&restored).into();
    set.expect("set state");
    FmiInstance::terminate(&mut inst).expect("terminate");
}
