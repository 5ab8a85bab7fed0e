//! Writes `QuadrotorPlant`'s modelDescription.xml and documentation/index.html (used by
//! `cargo xtask fmu` and `cargo xtask model-description`).

fn main() -> std::process::ExitCode {
    fmi2_export::describe::main::<fmu_plant::QuadrotorPlantModel>("")
}
