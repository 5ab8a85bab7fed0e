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
