//! The platforms an FMU archive carries, and the cross-compilation of the FMU cdylibs for them
//! from this one Linux x86-64 machine: `rustup target add` for each Rust target, Debian's
//! cross linkers (`gcc-mingw-w64-x86-64`, `gcc-aarch64-linux-gnu`, named per target in
//! `.cargo/config.toml`), and one `cargo build` with one `--target` per platform.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::{cargo, root};

/// One platform an FMU binary is built for.
#[derive(Debug)]
pub struct Platform {
    /// Rust target triple.
    pub triple: &'static str,
    /// Folder of `binaries/` in an FMI 2.0 archive; `None` where FMI 2.0 names none (it predates
    /// Linux on aarch64).
    pub fmi2_folder: Option<&'static str>,
    /// Folder of `binaries/` in an FMI 3.0 archive (the standard's `<arch>-<sys>` tuple).
    pub fmi3_folder: &'static str,
    /// File name of a cdylib cargo builds for this target: prefix, suffix.
    library_affixes: (&'static str, &'static str),
    /// File extension of the FMU binary in an archive (`so`, `dll`).
    pub binary_extension: &'static str,
    /// The C compiler that links for the target (the linker `.cargo/config.toml` names), `None`
    /// for the host's own.
    pub linker: Option<&'static str>,
    /// Debian packages the target needs to link (and, for the tests, to build C hosts).
    pub debian_packages: &'static [&'static str],
}

/// Linux x86-64: the build machine itself.
pub const LINUX_X86_64: Platform = Platform {
    triple: "x86_64-unknown-linux-gnu",
    fmi2_folder: Some("linux64"),
    fmi3_folder: "x86_64-linux",
    library_affixes: ("lib", ".so"),
    binary_extension: "so",
    linker: None,
    debian_packages: &[],
};

/// Windows x86-64 through mingw-w64 (the GNU ABI: no MSVC needed on the build machine).
pub const WINDOWS_X86_64: Platform = Platform {
    triple: "x86_64-pc-windows-gnu",
    fmi2_folder: Some("win64"),
    fmi3_folder: "x86_64-windows",
    library_affixes: ("", ".dll"),
    binary_extension: "dll",
    linker: Some("x86_64-w64-mingw32-gcc"),
    debian_packages: &["gcc-mingw-w64-x86-64"],
};

/// Linux on 64-bit ARM (glibc).
pub const LINUX_AARCH64: Platform = Platform {
    triple: "aarch64-unknown-linux-gnu",
    fmi2_folder: None,
    fmi3_folder: "aarch64-linux",
    library_affixes: ("lib", ".so"),
    binary_extension: "so",
    linker: Some("aarch64-linux-gnu-gcc"),
    debian_packages: &["gcc-aarch64-linux-gnu", "libc6-dev-arm64-cross"],
};

/// Every platform the archives carry, the build machine's first.
pub const PLATFORMS: [&Platform; 3] = [&LINUX_X86_64, &WINDOWS_X86_64, &LINUX_AARCH64];

/// The platforms built by cross-compilation (all but the build machine's).
pub const CROSS_PLATFORMS: [&Platform; 2] = [&WINDOWS_X86_64, &LINUX_AARCH64];

impl Platform {
    /// Whether this is the machine xtask runs on (built without `--target`, so the native
    /// build's artifacts are reused and nothing is compiled twice).
    fn is_host(&self) -> bool {
        self.triple == LINUX_X86_64.triple
            && std::env::consts::OS == "linux"
            && std::env::consts::ARCH == "x86_64"
    }

    /// The cdylib file cargo writes for a library named `library` (a `[lib] name`).
    pub fn library_file(&self, library: &str) -> String {
        let (prefix, suffix) = self.library_affixes;
        format!("{prefix}{library}{suffix}")
    }

    /// The FMU binary's path inside an FMI 2.0 archive, if FMI 2.0 names this platform.
    pub fn fmi2_binary(&self, model_identifier: &str) -> Option<String> {
        self.fmi2_folder
            .map(|f| format!("binaries/{f}/{model_identifier}.{}", self.binary_extension))
    }

    /// The FMU binary's path inside an FMI 3.0 archive.
    pub fn fmi3_binary(&self, model_identifier: &str) -> String {
        format!(
            "binaries/{}/{model_identifier}.{}",
            self.fmi3_folder, self.binary_extension
        )
    }
}

/// A cdylib built for one platform.
#[derive(Debug, Clone)]
pub struct BuiltLibrary {
    /// Cargo package.
    pub package: String,
    /// The platform it runs on.
    pub platform: &'static Platform,
    /// The file cargo wrote.
    pub path: PathBuf,
}

/// The folder cargo writes a profile's artifacts to.
fn profile_dir(profile: &str) -> &str {
    match profile {
        "dev" | "test" => "debug",
        "release" | "bench" => "release",
        custom => custom,
    }
}

/// Rust targets rustup has installed for the active toolchain.
fn installed_targets() -> Result<Vec<String>, String> {
    let out = Command::new("rustup")
        .current_dir(root())
        .args(["target", "list", "--installed"])
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| {
            format!(
                "cannot run rustup ({e}): the cross builds need rustup to install the Rust \
                 targets {}",
                target_list()
            )
        })?;
    if !out.status.success() {
        return Err(format!(
            "`rustup target list --installed` failed ({})",
            out.status
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.trim().to_string())
        .collect())
}

fn target_list() -> String {
    CROSS_PLATFORMS
        .iter()
        .map(|p| p.triple)
        .collect::<Vec<_>>()
        .join(" ")
}

/// Whether `program` can be started (`--version` succeeds).
pub(crate) fn runs(program: &str) -> bool {
    Command::new(program)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

/// Makes each of `platforms` buildable: its Rust target installed with `rustup target add`
/// (rustup downloads it from its dist server), its linker present. A missing linker is an error
/// naming the Debian package (`cargo xtask test` installs those in its setup).
pub fn ensure_toolchains(platforms: &[&Platform]) -> Result<(), String> {
    let installed = installed_targets()?;
    let missing: Vec<&str> = platforms
        .iter()
        .filter(|p| !p.is_host() && !installed.iter().any(|t| t == p.triple))
        .map(|p| p.triple)
        .collect();
    if !missing.is_empty() {
        println!("installing Rust targets: {}", missing.join(" "));
        let status = Command::new("rustup")
            .current_dir(root())
            .args(["target", "add"])
            .args(&missing)
            .status()
            .map_err(|e| format!("cannot run rustup: {e}"))?;
        if !status.success() {
            return Err(format!(
                "`rustup target add {}` failed ({status}): the archives cannot carry those \
                 platforms without it",
                missing.join(" ")
            ));
        }
    }
    for p in platforms {
        if let Some(linker) = p.linker {
            if !runs(linker) {
                return Err(format!(
                    "the linker {linker} for {} is missing: install the Debian package(s) {} \
                     (`apt-get install {}`)",
                    p.triple,
                    p.debian_packages.join(" "),
                    p.debian_packages.join(" ")
                ));
            }
        }
    }
    Ok(())
}

/// The cargo command that builds the cdylib of each of `packages` for each of `targets` (none:
/// the build machine's own platform) with cargo profile `profile`, in target dir `dir`.
pub fn cdylib_command(
    packages: &[&str],
    targets: &[&Platform],
    profile: &str,
    dir: &Path,
) -> Command {
    let mut cmd = Command::new(cargo());
    cmd.current_dir(root())
        .args(["build", "--lib", "--profile", profile])
        .arg("--target-dir")
        .arg(dir);
    for p in packages {
        cmd.args(["-p", p]);
    }
    for t in targets {
        cmd.args(["--target", t.triple]);
    }
    cmd
}

/// Builds the cdylib of each of `libraries` (cargo package, library name) for each of
/// `platforms` with cargo profile `profile` in target dir `dir`, in one cargo invocation (cargo builds several targets at once
/// and shares the host's build scripts and proc macros between them), and returns the
/// libraries, one per package and platform. The build machine's own platform is built without
/// `--target`, into the folder a plain `cargo build --profile PROFILE` uses.
pub fn build_cdylibs(
    libraries: &[(&str, String)],
    platforms: &[&'static Platform],
    profile: &str,
    dir: &Path,
) -> Result<Vec<BuiltLibrary>, String> {
    ensure_toolchains(platforms)?;
    let (host, cross): (Vec<&'static Platform>, Vec<&'static Platform>) =
        platforms.iter().partition(|p| p.is_host());
    let packages: Vec<&str> = libraries.iter().map(|(p, _)| *p).collect();
    let build = |targets: &[&Platform]| {
        crate::stage::run_checked(&mut cdylib_command(&packages, targets, profile, dir))
    };
    if !host.is_empty() {
        build(&[])?;
    }
    if !cross.is_empty() {
        build(&cross)?;
    }
    let mut built = Vec::new();
    for platform in platforms {
        let out = if platform.is_host() {
            dir.join(profile_dir(profile))
        } else {
            dir.join(platform.triple).join(profile_dir(profile))
        };
        for (package, library) in libraries {
            let path = out.join(platform.library_file(library));
            if !path.is_file() {
                return Err(format!(
                    "cargo built {package} for {} but left no {}",
                    platform.triple,
                    path.display()
                ));
            }
            built.push(BuiltLibrary {
                package: package.to_string(),
                platform,
                path,
            });
        }
    }
    Ok(built)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn archive_paths_follow_each_standard() {
        assert_eq!(
            WINDOWS_X86_64.fmi2_binary("FtStaController").as_deref(),
            Some("binaries/win64/FtStaController.dll")
        );
        assert_eq!(
            LINUX_X86_64.fmi2_binary("Reference").as_deref(),
            Some("binaries/linux64/Reference.so")
        );
        assert_eq!(LINUX_AARCH64.fmi2_binary("Reference"), None);
        assert_eq!(
            LINUX_AARCH64.fmi3_binary("QuadrotorPlant"),
            "binaries/aarch64-linux/QuadrotorPlant.so"
        );
        assert_eq!(
            WINDOWS_X86_64.fmi3_binary("QuadrotorPlant"),
            "binaries/x86_64-windows/QuadrotorPlant.dll"
        );
        assert_eq!(
            WINDOWS_X86_64.library_file("fmu_plant_cdylib"),
            "fmu_plant_cdylib.dll"
        );
        assert_eq!(
            LINUX_AARCH64.library_file("fmu_plant_cdylib"),
            "libfmu_plant_cdylib.so"
        );
    }
}
