//! The packaged `FtStaController-fmi3.fmu` (from `cargo xtask fmu`): its description is the
//! committed FMI 3.0 one, its binary is the FMI 2.0 archive's library, and the third-party
//! `fmi` crate's FMI 3.0 importer runs it and reads the same outputs, to the bit, as the
//! controller library called directly.

mod fmi_common;

use std::path::PathBuf;

use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation, Common, Fmi3Model, GetSet};
use fmi::traits::{FmiImport, FmiInstance};
use fmi2_export::Model;
use fmi_common::{
    archive_entry, input_names, library_inputs, library_outputs, output_names, sample_inputs,
};
use fmu_controller::FtStaController;
use ftsta_control::{ControllerConfig, FlightController};
use rand::SeedableRng;

fn archive(name: &str) -> PathBuf {
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../target/fmu")).join(name);
    assert!(
        path.exists(),
        "{} not found: run `cargo xtask fmu` first",
        path.display()
    );
    path
}

fn entry(fmu: &str, name: &str) -> Vec<u8> {
    archive_entry(&archive(fmu), name)
}

#[test]
fn the_fmi3_package_holds_the_committed_description_and_the_same_library() {
    let committed = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../modelDescription/fmi3/FtStaController/modelDescription.xml"
    ))
    .unwrap();
    let fmu = "FtStaController-fmi3.fmu";
    assert_eq!(
        entry(fmu, "modelDescription.xml"),
        committed,
        "stale FMU: run `cargo xtask fmu`"
    );
    assert_eq!(
        entry(fmu, "binaries/x86_64-linux/FtStaController.so"),
        entry("FtStaController.fmu", "binaries/linux64/FtStaController.so"),
        "one library serves both archives"
    );
}

/// The table's value reference of `name` (value reference = row index).
fn vr(name: &str) -> u32 {
    FtStaController::variables()
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("{name}")) as u32
}

#[test]
fn the_fmi_crate_imports_the_fmi3_fmu_and_reads_the_librarys_outputs() {
    let import: Fmi3Import =
        fmi::import::from_path(archive("FtStaController-fmi3.fmu")).expect("fmi crate import");
    assert_eq!(import.model_description().fmi_version, "3.0");
    let inputs: Vec<u32> = input_names().iter().map(|n| vr(n)).collect();
    let real_outputs: Vec<u32> = output_names()
        .into_iter()
        .filter(|n| fmi_common::is_real(n))
        .map(vr)
        .collect();
    let int_outputs: Vec<u32> = output_names()
        .into_iter()
        .filter(|n| !fmi_common::is_real(n) && *n != "saturated")
        .map(vr)
        .collect();
    let mut inst = import
        .instantiate_cs("fmi-crate", false, false, false, false, &[])
        .expect("instantiate");
    assert_eq!(FmiInstance::get_version(&inst), "3.0");
    Common::enter_initialization_mode(&mut inst, None, 0.0, None).expect("enter init");
    let mut rng = rand::rngs::StdRng::seed_from_u64(99);
    let samples: Vec<Vec<f64>> = (0..50).map(|_| sample_inputs(&mut rng, false)).collect();
    inst.set_float64(&inputs, &samples[0]).unwrap();
    Common::exit_initialization_mode(&mut inst).expect("exit init");
    let mut lib = FlightController::new(ControllerConfig::default()).unwrap();
    let h = 0.005;
    for (i, x) in samples.iter().enumerate() {
        inst.set_float64(&inputs, x).unwrap();
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, 0.0);
        inst.do_step(
            i as f64 * h,
            h,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
        .expect("do_step");
        assert!(!event && !terminate && !early, "a complete step");
        assert_eq!(last, i as f64 * h + h);
        let mut got = vec![0.0; real_outputs.len()];
        inst.get_float64(&real_outputs, &mut got).unwrap();
        let mut sat = [false];
        inst.get_boolean(&[vr("saturated")], &mut sat).unwrap();
        got.push(sat[0] as u8 as f64);
        let mut ints = vec![0; int_outputs.len()];
        inst.get_int32(&int_outputs, &mut ints).unwrap();
        got.extend(ints.iter().map(|&v| v as f64));
        let expected = library_outputs(&lib.step(&library_inputs(x), h).unwrap());
        // Same arithmetic on the same values in the same order: bitwise equal.
        assert_eq!(got, expected, "step {i}");
    }
    Common::terminate(&mut inst).expect("terminate");
}
