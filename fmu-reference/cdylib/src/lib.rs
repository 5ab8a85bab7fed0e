//! The binary of `Reference.fmu`: the C functions of both FMI versions over [`ReferenceGenerator`], the model and
//! variable table of the `fmu-reference` crate. The two sets of symbols differ by prefix (`fmi2*`,
//! `fmi3*`), so the one library serves the FMI 2.0 and the FMI 3.0 archive.

/// The 34 FMI 2.0 Co-Simulation functions.
pub mod exports {
    fmi2_export::fmi2_export_cs!(fmu_reference::ReferenceGenerator);
}

/// The FMI 3.0 Co-Simulation functions.
pub mod exports3 {
    fmi2_export::fmi3_export_cs!(fmu_reference::ReferenceGenerator);
}
