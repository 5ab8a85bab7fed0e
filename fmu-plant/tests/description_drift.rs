//! The committed modelDescription/QuadrotorPlant/modelDescription.xml is exactly what the variable
//! table generates (with the committed file's own date): a table change without
//! `cargo xtask model-description` fails here.

#[test]
fn committed_description_matches_the_table() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../modelDescription/QuadrotorPlant/modelDescription.xml");
    if let Err(e) =
        fmi2_export::description::check_committed::<fmu_plant::QuadrotorPlantModel>(&path)
    {
        panic!("{e}");
    }
}

/// The committed FMI 3.0 description and interface contract are what the same table generates.
#[test]
fn committed_fmi3_description_and_interface_match_the_table() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let xml = root.join("modelDescription/fmi3/QuadrotorPlant/modelDescription.xml");
    let md = root.join("docs/fmu-interface-fmi3-QuadrotorPlant.md");
    for check in [
        fmi2_export::description3::check_committed::<fmu_plant::QuadrotorPlantModel>(&xml),
        fmi2_export::description3::check_committed_interface::<fmu_plant::QuadrotorPlantModel>(&md),
    ] {
        if let Err(e) = check {
            panic!("{e}");
        }
    }
}
