//! The committed modelDescription/QuadrotorPlant/modelDescription.xml, its FMI 3.0 counterpart and the
//! FMI 3.0 interface contract are exactly what the variable table generates (with the committed
//! files' own dates): a table change without `cargo xtask model-description` fails here.

#[test]
fn committed_descriptions_and_interface_match_the_table() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let fmi2 = "modelDescription/QuadrotorPlant/modelDescription.xml";
    if let Err(e) =
        fmi2_export::describe::check_committed::<fmu_plant::QuadrotorPlantModel>(&root, fmi2)
    {
        panic!("{e}");
    }
}
