//! The committed modelDescription/Reference/modelDescription.xml is exactly what the variable table
//! generates (with the committed file's own date): a table change without
//! `cargo xtask model-description` fails here.

use fmi2_export::description::model_description_xml;

#[test]
fn committed_description_matches_the_table() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../modelDescription/Reference/modelDescription.xml");
    let committed = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run `cargo xtask model-description`)",
            path.display()
        )
    });
    let key = "generationDateAndTime=\"";
    let start = committed.find(key).expect("a generation date") + key.len();
    let date = &committed[start..start + committed[start..].find('"').unwrap()];
    let generated = model_description_xml::<fmu_reference::ReferenceGenerator>(date).unwrap();
    assert!(
        generated == committed,
        "{} differs from the variable table: run `cargo xtask model-description` and commit it",
        path.display()
    );
}
