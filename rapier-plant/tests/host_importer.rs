//! Importer refusals, each with a clear message: not a zip, no model description, no binary for
//! this platform, missing contract variables, Model Exchange only. These need no real FMU: the
//! archives are built here.

use std::io::Write;
use std::path::Path;

use cosim::contract::{ControllerPorts, INPUT_NAMES, REAL_OUTPUT_NAMES, SATURATED};
use fmi_import::{Fmu, FmuError, ModelInfo};

fn zip_with(path: &Path, files: &[(&str, &[u8])]) {
    let mut w = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    for (name, bytes) in files {
        w.start_file(*name, zip::write::SimpleFileOptions::default())
            .unwrap();
        w.write_all(bytes).unwrap();
    }
    w.finish().unwrap();
}

/// A model description declaring the contract's variables, except those in `omit`.
fn contract_xml(omit: &[&str], cosim: bool) -> String {
    let mut vars = String::new();
    let mut vr = 0;
    let mut add = |name: &str, causality: &str, elem: &str| {
        if !omit.contains(&name) {
            vars.push_str(&format!(
                "    <ScalarVariable name=\"{name}\" valueReference=\"{vr}\" causality=\"{causality}\">{elem}</ScalarVariable>\n"
            ));
        }
        vr += 1;
    };
    for n in INPUT_NAMES {
        add(n, "input", "<Real start=\"0\"/>");
    }
    for n in REAL_OUTPUT_NAMES {
        add(n, "output", "<Real/>");
    }
    add(SATURATED, "output", "<Boolean/>");
    add("allocation", "parameter", "<Integer start=\"1\"/>");
    let interface = if cosim {
        "<CoSimulation modelIdentifier=\"Fake\"/>"
    } else {
        "<ModelExchange modelIdentifier=\"Fake\"/>"
    };
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <fmiModelDescription fmiVersion=\"2.0\" modelName=\"Fake\" guid=\"{{0}}\">\n\
         {interface}\n<ModelVariables>\n{vars}</ModelVariables>\n<ModelStructure/>\n\
         </fmiModelDescription>\n"
    )
}

#[test]
fn a_file_that_is_not_a_zip_is_refused_as_not_an_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.fmu");
    std::fs::write(&p, b"this is plain text, not an archive").unwrap();
    let e = Fmu::load(&p).unwrap_err();
    assert!(matches!(e, FmuError::NotAZip { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.contains("not an FMU") && msg.contains("not a zip"),
        "{msg}"
    );
}

#[test]
fn a_missing_file_names_the_path() {
    let e = Fmu::load(Path::new("/nonexistent/x.fmu")).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/x.fmu"), "{e}");
}

#[test]
fn an_archive_without_model_description_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nomd.fmu");
    zip_with(&p, &[("documentation/index.html", b"<html/>")]);
    let e = Fmu::load(&p).unwrap_err();
    assert!(matches!(e, FmuError::NoModelDescription { .. }), "{e:?}");
    assert!(e.to_string().contains("no modelDescription.xml"), "{e}");
}

/// The error of loading an archive `name` of the contract's model description and `binary`.
fn load_error_with_binary(name: &str, binary: (&str, &[u8])) -> FmuError {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    let xml = contract_xml(&[], true);
    zip_with(&p, &[("modelDescription.xml", xml.as_bytes()), binary]);
    Fmu::load(&p).unwrap_err()
}

#[test]
fn an_archive_without_a_binary_for_this_platform_says_what_it_expected_and_found() {
    let e = load_error_with_binary("nobin.fmu", ("binaries/win64/Fake.dll", b"MZ"));
    assert!(matches!(e, FmuError::NoBinary { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(msg.contains("binaries/linux64/Fake.so"), "{msg}");
    assert!(msg.contains("binaries/win64/Fake.dll"), "{msg}");
}

#[test]
fn a_binary_that_is_not_a_library_is_refused_with_the_loader_message() {
    let junk: &[u8] = b"not an ELF file";
    let e = load_error_with_binary("junkbin.fmu", ("binaries/linux64/Fake.so", junk));
    assert!(matches!(e, FmuError::Load { .. }), "{e:?}");
}

#[test]
fn model_exchange_only_is_refused() {
    let e = ModelInfo::parse(&contract_xml(&[], false)).unwrap_err();
    assert!(e.to_string().contains("Co-Simulation"), "{e}");
}

#[test]
fn every_missing_contract_variable_is_listed_at_once() {
    let info = ModelInfo::parse(&contract_xml(
        &["ref.psi_ddot", "k_est[3]", "saturated"],
        true,
    ))
    .unwrap();
    let e = ControllerPorts::connect(&info).unwrap_err();
    let msg = e.to_string();
    for name in ["ref.psi_ddot", "k_est[3]", "saturated"] {
        assert!(msg.contains(name), "{msg}");
    }
    assert!(!msg.contains("omega_cmd[1]"), "{msg}");
}

#[test]
fn the_full_contract_connects_by_name_whatever_the_value_references() {
    let info = ModelInfo::parse(&contract_xml(&[], true)).unwrap();
    ControllerPorts::connect(&info).unwrap();
    assert_eq!(info.variable("allocation").unwrap().start_integer, Some(1));
}

#[test]
fn a_contract_variable_with_the_wrong_causality_is_named() {
    let xml = contract_xml(&[], true).replace(
        "name=\"ref.z\" valueReference=\"16\" causality=\"input\"",
        "name=\"ref.z\" valueReference=\"16\" causality=\"output\"",
    );
    let info = ModelInfo::parse(&xml).unwrap();
    let e = ControllerPorts::connect(&info).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("ref.z") && msg.contains("input"), "{msg}");
}
