//! The Rust host with the FMI 3.0 controller (needs `cargo xtask fmu`): `-fmi3.fmu` beside the
//! FMI 2.0 archive carries the same library, so the same model behind the other API must give
//! the same run to the bit. The paper-fault scenario with the rapier plant, 10 000 steps, each
//! writing and reading every contract variable and logging faults: `timeseries.csv` of the two
//! runs must be byte-identical (no tolerance: any difference is a conversion or wiring error
//! in one of the two import paths, not arithmetic, since no arithmetic differs).

mod host_common;

use cosim::Outcome;
use fmi_import::Fmu;
use quadrotor_plant::PlantKind;
use rapier_plant::output::timeseries_csv;

/// The FMI 3.0 archive beside the FMI 2.0 one.
fn fmi3_path() -> std::path::PathBuf {
    let fmi2 = host_common::fmu_path();
    let stem = fmi2.file_stem().unwrap().to_string_lossy().into_owned();
    let p = fmi2.with_file_name(format!("{stem}-fmi3.fmu"));
    assert!(
        p.is_file(),
        "no FMI 3.0 FMU at {}: run `cargo xtask fmu` first",
        p.display()
    );
    p
}

#[test]
fn the_fmi3_controller_flies_paper_fault_exactly_as_the_fmi2_one() {
    let fmi2 = host_common::load_fmu();
    let fmi3 = Fmu::load(&fmi3_path()).unwrap_or_else(|e| panic!("loading the FMI 3 FMU: {e}"));
    assert_eq!(fmi2.info().fmi_version, "2.0");
    assert_eq!(fmi3.info().fmi_version, "3.0");
    assert!(fmi3.version().starts_with("3."), "{}", fmi3.version());
    let scenario = host_common::scenario("paper-fault");
    let (r2, _) = host_common::run(&fmi2, &scenario, PlantKind::Rapier);
    let (r3, _) = host_common::run(&fmi3, &scenario, PlantKind::Rapier);
    assert_eq!(r2.outcome, Outcome::Completed, "{}", r2.fmu_problems);
    assert_eq!(r3.outcome, Outcome::Completed, "{}", r3.fmu_problems);
    assert_eq!(r2.samples.len(), r3.samples.len());
    let first_difference = r2.samples.iter().zip(&r3.samples).position(|(a, b)| a != b);
    assert_eq!(
        first_difference, None,
        "the runs differ from that sample on"
    );
    assert!(
        timeseries_csv(&r2).unwrap() == timeseries_csv(&r3).unwrap(),
        "timeseries.csv differs"
    );
}

#[test]
fn an_fmi3_archive_without_this_platforms_binary_is_refused_naming_the_folder() {
    // The FMI 3 archive with its x86_64-linux (or aarch64-linux) binary renamed: the error must
    // name the FMI 3.0 folder it looked in, not FMI 2.0's.
    let dir = tempfile::tempdir().unwrap();
    let src = std::fs::File::open(fmi3_path()).unwrap();
    let mut zin = zip::ZipArchive::new(src).unwrap();
    let out = dir.path().join("NoBinary-fmi3.fmu");
    let mut zout = zip::ZipWriter::new(std::fs::File::create(&out).unwrap());
    let folder = fmi_import::fmi3::platform_folder().unwrap();
    for i in 0..zin.len() {
        let entry = zin.by_index(i).unwrap();
        let name = entry
            .name()
            .unwrap()
            .replace(&format!("/{folder}/"), "/elsewhere/");
        zout.raw_copy_file_rename(entry, name).unwrap();
    }
    zout.finish().unwrap();
    let err = Fmu::load(&out).unwrap_err().to_string();
    assert!(
        err.contains(&format!("binaries/{folder}/FtStaController.")),
        "{err}"
    );
}

/// Every Real output of `fmu`'s controller after each of `steps` steps of 1 ms from `t0`.
fn outputs(instance: &mut fmi_import::Instance<'_>, t0: f64, steps: usize) -> Vec<Vec<u64>> {
    let vrs: Vec<u32> = instance
        .fmu()
        .info()
        .variables
        .values()
        .filter(|v| {
            v.causality == fmi_schema::fmi2::Causality::Output
                && v.var_type == fmi_import::VarType::Real
        })
        .map(|v| v.value_reference)
        .collect();
    let mut values = vec![0.0; vrs.len()];
    let h = 1e-3;
    (0..steps)
        .map(|k| {
            instance.do_step(t0 + k as f64 * h, h).unwrap();
            instance.get_real(&vrs, &mut values).unwrap();
            values.iter().map(|v| v.to_bits()).collect()
        })
        .collect()
}

#[test]
fn a_saved_state_restores_the_same_future_through_either_api() {
    // A reference offset on the altitude input makes the integrators move; the outputs after a
    // restore must repeat those after the save to the bit (the state is all there is), and the
    // FMI 3 run must equal the FMI 2 run (one model behind both APIs).
    let mut runs = Vec::new();
    for fmu in [host_common::load_fmu(), Fmu::load(&fmi3_path()).unwrap()] {
        let router = std::sync::Arc::new(fmi_import::LogRouter::new(None));
        let mut inst = fmu.instantiate("controller", router, false).unwrap();
        inst.setup_experiment(0.0, Some(1.0)).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        let z_ref = fmu
            .info()
            .variable("ref.z")
            .expect("the controller has ref.z")
            .value_reference;
        inst.set_real(&[z_ref], &[0.5]).unwrap();
        let before = outputs(&mut inst, 0.0, 100);
        let saved = inst.save_state().unwrap();
        let after = outputs(&mut inst, 0.1, 50);
        inst.restore_state(&saved).unwrap();
        let again = outputs(&mut inst, 0.1, 50);
        assert_eq!(
            after,
            again,
            "{}: the restored run differs",
            fmu.info().fmi_version
        );
        assert!(
            inst.restore_state(&saved[..saved.len() / 2]).is_err(),
            "half a state blob was accepted"
        );
        runs.push((before, after));
    }
    assert!(
        runs[0] == runs[1],
        "the FMI 3 outputs differ from the FMI 2 ones"
    );
}
