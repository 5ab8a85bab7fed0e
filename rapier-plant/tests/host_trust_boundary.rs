//! The importer treats an FMU archive as untrusted input: `modelIdentifier` must be a C
//! identifier and the binary loaded must lie inside `binaries/<platform>/` of the unpacked FMU,
//! only the entries the host uses are unpacked, each within a size limit; and the host never
//! makes an illegal call (after fmi2Fatal, fmi2Terminate in initialization mode), while a
//! successful fmi2Reset makes an instance that failed usable again.

mod host_common;

use std::io::Write;
use std::path::Path;
use std::sync::Arc;

use fmi_import::{Fmu, FmuError, LogRouter, UnpackLimits};

fn zip_with(path: &Path, files: &[(&str, &[u8])]) {
    let mut w = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    for (name, bytes) in files {
        w.start_file(
            *name,
            zip::write::SimpleFileOptions::default()
                .compression_method(zip::CompressionMethod::Deflated),
        )
        .unwrap();
        w.write_all(bytes).unwrap();
    }
    w.finish().unwrap();
}

fn description(model_identifier: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <fmiModelDescription fmiVersion=\"2.0\" modelName=\"Fake\" guid=\"{{0}}\">\n\
         <CoSimulation modelIdentifier=\"{model_identifier}\"/>\n<ModelVariables/>\n<ModelStructure/>\n\
         </fmiModelDescription>\n"
    )
}

#[test]
fn a_model_identifier_that_is_not_a_c_identifier_is_refused_before_anything_loads() {
    let dir = tempfile::tempdir().unwrap();
    // Enough `../` to leave the unpack folder: before the check this loaded libm from the
    // system (a library outside the FMU).
    let libm = "../../../../../../../../../../usr/lib/x86_64-linux-gnu/libm";
    for id in [
        libm,
        "/usr/lib/libm",
        "a/b",
        "",
        "9lives",
        "a-b",
        "a.b",
        "ok\u{e9}",
    ] {
        let p = dir.path().join("evil.fmu");
        zip_with(&p, &[("modelDescription.xml", description(id).as_bytes())]);
        let e = Fmu::load(&p).unwrap_err();
        assert!(
            matches!(&e, FmuError::BadModelDescription(m) if m.contains("not a C identifier")),
            "modelIdentifier {id:?}: {e}"
        );
    }
}

#[test]
fn only_the_description_the_binary_and_resources_are_unpacked() {
    use std::io::Read;
    // The real FMU, repacked with entries the host has no use for.
    let mut original =
        zip::ZipArchive::new(std::fs::File::open(host_common::fmu_path()).unwrap()).unwrap();
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    for i in 0..original.len() {
        let mut e = original.by_index(i).unwrap();
        if e.is_dir() {
            continue;
        }
        let mut bytes = Vec::new();
        e.read_to_end(&mut bytes).unwrap();
        files.push((e.name().unwrap().to_string(), bytes));
    }
    files.push(("sources/evil.c".into(), b"int x;".to_vec()));
    files.push(("binaries/linux64/Other.so".into(), b"not needed".to_vec()));
    files.push(("resources/data.txt".into(), b"kept".to_vec()));
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("extra.fmu");
    let refs: Vec<(&str, &[u8])> = files
        .iter()
        .map(|(n, b)| (n.as_str(), b.as_slice()))
        .collect();
    zip_with(&p, &refs);
    let fmu = Fmu::load(&p).unwrap();
    let root = fmu.root();
    assert!(root.join("modelDescription.xml").is_file());
    assert!(root.join("resources/data.txt").is_file());
    assert!(!root.join("sources").exists(), "sources/ was unpacked");
    assert!(
        !root.join("documentation").exists(),
        "documentation/ was unpacked"
    );
    assert!(!root.join("binaries/linux64/Other.so").exists());
}

#[test]
fn entries_and_totals_beyond_the_limits_are_refused_naming_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bomb.fmu");
    // 4 MiB of zeros deflate to a few KiB: a small zip bomb.
    let zeros = vec![0u8; 4 << 20];
    zip_with(
        &p,
        &[
            ("modelDescription.xml", description("Fake").as_bytes()),
            ("binaries/linux64/Fake.so", b"not an ELF file"),
            ("resources/a.bin", &zeros),
            ("resources/b.bin", &zeros),
        ],
    );
    assert!(std::fs::metadata(&p).unwrap().len() < 200_000);
    let per_entry = UnpackLimits {
        max_entry_bytes: 1 << 20,
        max_total_bytes: 1 << 30,
    };
    let e = Fmu::load_with_limits(&p, per_entry).unwrap_err();
    assert!(matches!(e, FmuError::TooLarge { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.contains("resources/a.bin")
            && msg.contains("1048576")
            && msg.contains("max_entry_bytes"),
        "{msg}"
    );
    let total = UnpackLimits {
        max_entry_bytes: 5 << 20,
        max_total_bytes: 6 << 20,
    };
    let e = Fmu::load_with_limits(&p, total).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("max_total_bytes") && msg.contains(&(6u64 << 20).to_string()),
        "{msg}"
    );
    // Within the limits the same archive unpacks (and stops at the junk binary).
    let roomy = UnpackLimits {
        max_entry_bytes: 5 << 20,
        max_total_bytes: 10 << 20,
    };
    let e = Fmu::load_with_limits(&p, roomy).unwrap_err();
    assert!(matches!(e, FmuError::Load { .. }), "{e:?}");
}

#[test]
fn reset_clears_the_recorded_error_and_drop_never_terminates_in_initialization_mode() {
    let fmu = host_common::load_fmu();
    let router = Arc::new(LogRouter::new(None));
    let mut inst = host_common::initialized(&fmu, "reset", &router, false);
    // A communication point that is not the end of the previous step: fmi2Error.
    assert!(inst.do_step(5.0, 0.001).is_err());
    assert!(!inst.is_usable());
    inst.reset().unwrap();
    assert!(inst.is_usable(), "fmi2Reset succeeded: the instance is new");
    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    // Dropped in initialization mode: fmi2Terminate would be an illegal call there.
    drop(inst);
    let illegal: Vec<_> = router
        .messages()
        .into_iter()
        .filter(|m| m.message.contains("illegal call sequence"))
        .collect();
    assert!(illegal.is_empty(), "{illegal:?}");
}
