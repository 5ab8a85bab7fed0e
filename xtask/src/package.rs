//! `cargo xtask fmu`: builds the FMU libraries and writes every archive, FMI 2.0
//! ([`crate::fmu`]) and FMI 3.0 ([`crate::fmu3`]), and the SSPs. Apart from both, so each
//! version's packaging knows nothing of the other's.

use crate::cross::{self, BuiltLibrary, Platform};
use crate::fmu::{
    build_cross, build_release, host_command, library_for, package, Build, FMUS, SSP_SCENARIOS,
};
use crate::{root, target_dir};

/// `cargo xtask fmu [--test-build] [--host-only]`: builds each FMU's release cdylib and the host
/// ([`build_release`]) and the FMUs' cdylibs for the other platforms of [`cross::PLATFORMS`]
/// ([`build_cross`]) and writes `target/fmu/<id>.fmu` (with `binaries/linux64` and
/// `binaries/win64`) and `target/fmu/<id>-fmi3.fmu` (`binaries/x86_64-linux`,
/// `binaries/x86_64-windows`, `binaries/aarch64-linux`), then the SSPs of [`SSP_SCENARIOS`] into `target/ssp/`. With
/// `--test-build` it packages the test build's libraries instead ([`Build::Test`]) and builds
/// only the other platforms' (profile [`CROSS_TEST_PROFILE`]). With `--host-only` the
/// archives carry the build machine's binary alone and nothing is cross-compiled (for a quick
/// local run such as `cargo xtask paper`; not for distribution).
pub fn run_fmu(args: &[String]) -> Result<(), String> {
    let mut build = Build::Release;
    let mut host_only = false;
    for arg in args {
        match arg.as_str() {
            "--test-build" => build = Build::Test,
            "--host-only" => host_only = true,
            other => {
                return Err(format!(
                    "unexpected argument `{other}` (usage: cargo xtask fmu [--test-build] [--host-only])"
                ))
            }
        }
    }
    match build {
        Build::Release => build_release()?,
        Build::Test => println!(
            "packaging the test build's libraries ({}); `cargo xtask fmu` builds release ones",
            build.bin_dir().join("deps").display()
        ),
    }
    let cross = if host_only {
        Vec::new()
    } else {
        build_cross(build)?
    };
    package_all(build, &cross)
}

/// Writes every FMU of [`FMUS`] from `build`'s libraries, FMI 2.0 `<id>.fmu` and FMI 3.0
/// `<id>-fmi3.fmu`, with the binaries of the other platforms among `cross` (none: the build
/// machine's alone), and the SSPs of
/// [`SSP_SCENARIOS`] (with `build`'s host); builds nothing.
pub fn package_all(build: Build, cross: &[BuiltLibrary]) -> Result<(), String> {
    let platforms: Vec<&Platform> = cross::PLATFORMS
        .into_iter()
        .filter(|p| {
            p.triple == cross::LINUX_X86_64.triple
                || cross.iter().any(|l| l.platform.triple == p.triple)
        })
        .collect();
    for fmu in FMUS {
        package(fmu, build, &platforms, cross)?;
        // The FMI 3.0 archive carries every platform: the same libraries export both
        // versions' functions, and FMI 3.0 names a folder for each (aarch64-linux too).
        let binaries = platforms
            .iter()
            .map(|p| Ok((p.fmi3_folder, library_for(fmu, p, build, cross)?)))
            .collect::<Result<Vec<_>, String>>()?;
        crate::fmu3::package(fmu, build, &binaries)?;
    }
    let fmu_dir = target_dir().join("fmu");
    let ssp_dir = target_dir().join("ssp");
    for (scenario, name) in SSP_SCENARIOS {
        let out = ssp_dir.join(name);
        crate::stage::run_checked(
            host_command(build)
                .current_dir(root())
                .arg("ssp-write")
                .arg(root().join(scenario))
                .arg("--fmu-dir")
                .arg(&fmu_dir)
                .arg("--out")
                .arg(&out),
        )?;
    }
    Ok(())
}
