//! The committed interface contract `docs/fmu-interface.md` is what the variable table
//! generates (like the model description, it must not drift from the binary).

use fmi2_export::Model;
use fmu_controller::FtStaController;

#[test]
fn the_committed_interface_contract_is_what_the_table_generates() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/fmu-interface.md");
    let committed = std::fs::read_to_string(path).unwrap_or_else(|e| {
        panic!("cannot read {path}: {e} (run `cargo xtask model-description`)")
    });
    let generated = fmi2_export::description::interface_markdown::<FtStaController>();
    assert!(
        committed == generated,
        "docs/fmu-interface.md differs from the variable table: run `cargo xtask model-description` and commit it"
    );
    // It names every variable (the table is the source; this guards the generator).
    for v in FtStaController::variables() {
        assert!(committed.contains(&format!("`{}`", v.name)), "{}", v.name);
    }
}
