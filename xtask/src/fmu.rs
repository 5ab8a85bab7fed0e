//! Tasks `fmu` and `model-description`: each FMU package and its model description, both from the
//! FMU crate's one variable table. The description and documentation are written by the FMU
//! crate's own `describe` binary, so xtask never links an FMU's exported symbols.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::cross::{self, BuiltLibrary, Platform};
use crate::{cargo, root, target_dir};

/// One FMU of the workspace.
pub struct FmuCrate {
    /// Cargo package of the FMU's model and variable table (an rlib with the describe binary).
    pub package: &'static str,
    /// Cargo package of the FMU's binary: a cdylib over [`Self::package`] with the C functions.
    pub cdylib_package: &'static str,
    /// `modelIdentifier`: the archive's and the binary's name.
    pub model_identifier: &'static str,
    /// The package's binary that writes modelDescription.xml and documentation/index.html.
    pub describe_bin: &'static str,
    /// The committed model description, relative to the workspace root.
    pub committed_description: &'static str,
    /// The committed interface contract (Markdown, generated from the same table), relative to
    /// the workspace root.
    pub committed_interface: &'static str,
}

impl FmuCrate {
    /// The library name of [`Self::cdylib_package`] (cargo's default: the package name).
    pub fn library_name(&self) -> String {
        self.cdylib_package.replace('-', "_")
    }

    /// The cdylib cargo builds for the binary's package.
    fn library_file(&self) -> String {
        format!("lib{}.so", self.library_name())
    }
}

/// Which build the packaged libraries and the describe binaries come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Build {
    /// `cargo build --release` of the FMU crates, run by the task itself: what a user ships.
    Release,
    /// The libraries that `cargo test --workspace --no-run` left in target/debug (test
    /// profile: the same sources, opt-level 1, debug assertions on). `cargo xtask test` packages
    /// these, so the test run does not compile every dependency a second time at opt-level 3.
    Test,
}

impl Build {
    /// The folder of the describe binaries and the host.
    pub fn bin_dir(self) -> PathBuf {
        match self {
            Build::Release => target_dir().join("release"),
            Build::Test => target_dir().join("debug"),
        }
    }

    /// `documentation/build.txt` of the archive: which build it holds, so a timing tool (and a
    /// person) can tell a test-profile FMU from the one a user ships.
    pub(crate) fn note(self) -> &'static str {
        match self {
            Build::Release => "profile = release\n",
            Build::Test => {
                "profile = test\n\nThe test build's library (opt-level 1, debug assertions on), packaged by \
                 `cargo xtask test`; the libraries of the other platforms are cargo profile \
                 `cross-test` (opt-level 0). Do not time them: `cargo xtask fmu` packages the \
                 release build.\n"
            }
        }
    }

    /// The cargo profile of the cross-compiled libraries.
    fn cross_profile(self) -> &'static str {
        match self {
            Build::Release => "release",
            Build::Test => CROSS_TEST_PROFILE,
        }
    }

    /// The cargo target dir of the other platforms' libraries. The test build's are built in a
    /// folder of their own, so `cargo xtask test` can build them while it runs the build
    /// machine's tests: cargo locks a target dir for the whole of a build, and a second cargo in
    /// the same one (`cargo test`) would wait for it. The release build shares the host's target
    /// dir (and with it the build scripts and proc macros).
    pub(crate) fn cross_target_dir(self) -> PathBuf {
        match self {
            Build::Release => target_dir(),
            Build::Test => target_dir().join("cross-build"),
        }
    }

    /// The cdylib of `fmu`: cargo copies it up to target/release in a build, but leaves a test
    /// build's in deps/.
    pub(crate) fn library(self, fmu: &FmuCrate) -> PathBuf {
        match self {
            Build::Release => self.bin_dir().join(fmu.library_file()),
            Build::Test => self.bin_dir().join("deps").join(fmu.library_file()),
        }
    }
}

/// The cargo profile (`.cargo/config.toml`) of the cross-compiled libraries `cargo xtask test`
/// packages and runs. Its code is compiled without optimisation, the cheapest build: each
/// target compiles rapier and nalgebra once more, and those run only for short checks under
/// wine and qemu. Rust's floating-point semantics do not depend on the optimisation level (no
/// contraction into FMA, no reassociation), so the values it computes are the optimised build's.
pub const CROSS_TEST_PROFILE: &str = "cross-test";

/// Every FMU the workspace builds.
pub const FMUS: &[FmuCrate] = &[
    FmuCrate {
        package: "fmu-controller",
        cdylib_package: "fmu-controller-cdylib",
        model_identifier: "FtStaController",
        describe_bin: "fmu-controller-describe",
        committed_description: "modelDescription/modelDescription.xml",
        committed_interface: "docs/fmu-interface.md",
    },
    FmuCrate {
        package: "fmu-plant",
        cdylib_package: "fmu-plant-cdylib",
        model_identifier: "QuadrotorPlant",
        describe_bin: "fmu-plant-describe",
        committed_description: "modelDescription/QuadrotorPlant/modelDescription.xml",
        committed_interface: "docs/fmu-interface-QuadrotorPlant.md",
    },
    FmuCrate {
        package: "fmu-reference",
        cdylib_package: "fmu-reference-cdylib",
        model_identifier: "Reference",
        describe_bin: "fmu-reference-describe",
        committed_description: "modelDescription/Reference/modelDescription.xml",
        committed_interface: "docs/fmu-interface-Reference.md",
    },
];

/// The SSPs `cargo xtask fmu` writes into target/ssp/, from these scenario files (the host's
/// `ssp-write` generates each one; they are never edited by hand nor committed).
pub const SSP_SCENARIOS: &[(&str, &str)] = &[
    ("scenarios/paper-fault.toml", "PaperFault.ssp"),
    ("scenarios/paper-nominal.toml", "PaperNominal.ssp"),
    ("scenarios/realistic-fault.toml", "RealisticFault.ssp"),
];

/// The `generationDateAndTime` attribute of a model description.
pub(crate) fn generation_date(xml: &str) -> Option<&str> {
    let key = "generationDateAndTime=\"";
    let start = xml.find(key)? + key.len();
    let len = xml[start..].find('"')?;
    Some(&xml[start..start + len])
}

/// The host built together with the FMUs (see [`build_release`]).
pub const HOST_PACKAGE: &str = "rapier-plant";

/// Builds every FMU's cdylib and describe binary and the host in one release build. Cargo
/// resolves dependency features per selection of packages: the FMUs alone and the host alone
/// would each get their own feature set for shared dependencies (zerocopy, and through it
/// rand_chacha, the plant library and everything above it), so two invocations compile part of
/// the graph twice, and the FMUs alone differ from the host in dozens of crates. One
/// invocation for all four compiles nalgebra, rapier and the rest once, and `cargo xtask fmu`,
/// `cargo xtask paper` and `cargo xtask model-description` share every artifact.
pub fn build_release() -> Result<(), String> {
    let mut cmd = Command::new(cargo());
    cmd.current_dir(root()).args(["build", "--release"]);
    for fmu in FMUS {
        cmd.args(["-p", fmu.package, "-p", fmu.cdylib_package]);
    }
    cmd.args(["-p", HOST_PACKAGE]).args(["--lib", "--bins"]);
    crate::stage::run_checked(&mut cmd)
}

/// Runs the FMU's describe binary of `build` into `out` with `date`.
pub(crate) fn describe(fmu: &FmuCrate, build: Build, date: &str, out: &Path) -> Result<(), String> {
    let bin = build.bin_dir().join(fmu.describe_bin);
    crate::stage::run_checked(
        Command::new(&bin)
            .current_dir(root())
            .arg("--date")
            .arg(date)
            .arg("--out")
            .arg(out)
            .stdout(std::process::Stdio::null()),
    )
}

/// The environment variable naming a folder of already built workspace binaries (the host
/// `rapier-plant` and the examples). `cargo xtask test` sets it to the test build's folder.
pub const BIN_DIR_VAR: &str = "FTSTA_BIN_DIR";

/// The host `rapier-plant` as a command: the binary in [`BIN_DIR_VAR`] when that is set, else
/// the one `build` left (the release build includes the host, so no other build is needed).
pub fn host_command(build: Build) -> Command {
    let dir = std::env::var_os(BIN_DIR_VAR)
        .map(PathBuf::from)
        .unwrap_or_else(|| build.bin_dir());
    Command::new(dir.join(HOST_PACKAGE))
}

/// The description and documentation the table generates with `date`.
fn generated(fmu: &FmuCrate, build: Build, date: &str) -> Result<(String, String), String> {
    let dir = target_dir().join("xtask").join(fmu.package);
    describe(fmu, build, date, &dir)?;
    let read = |p: PathBuf| {
        fs::read_to_string(&p).map_err(|e| format!("cannot read {}: {e}", p.display()))
    };
    Ok((
        read(dir.join("modelDescription.xml"))?,
        read(dir.join("documentation").join("index.html"))?,
    ))
}

/// The committed description if it is exactly what the table generates (with its own date),
/// with the generated documentation.
fn committed_if_current(fmu: &FmuCrate, build: Build) -> Result<Option<(String, String)>, String> {
    let path = root().join(fmu.committed_description);
    let Ok(xml) = fs::read_to_string(&path) else {
        return Ok(None);
    };
    let Some(date) = generation_date(&xml) else {
        return Ok(None);
    };
    let (fresh, html) = generated(fmu, build, date)?;
    Ok((fresh == xml).then_some((xml, html)))
}

/// `cargo xtask model-description [--test-build]`: rewrites each committed model description
/// whose table changed (keeping the file, and its date, when it did not). With `--test-build`
/// it runs the describe binaries the test build left in target/debug instead of building
/// release ones (the description does not depend on the profile).
pub fn run_model_description(args: &[String]) -> Result<(), String> {
    let build = match args {
        [] => Build::Release,
        [flag] if flag == "--test-build" => Build::Test,
        [other, ..] => {
            return Err(format!(
            "unexpected argument `{other}` (usage: cargo xtask model-description [--test-build])"
        ))
        }
    };
    if build == Build::Release {
        build_release()?;
    }
    for fmu in FMUS {
        write_interface(fmu, build)?;
        let path = root().join(fmu.committed_description);
        if committed_if_current(fmu, build)?.is_some() {
            println!("{} is up to date", path.display());
            continue;
        }
        let now = humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string();
        let (xml, _) = generated(fmu, build, &now)?;
        fs::create_dir_all(path.parent().expect("has a parent"))
            .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
        fs::write(&path, xml).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// Rewrites the committed interface contract when the table's differs (it carries no date).
fn write_interface(fmu: &FmuCrate, build: Build) -> Result<(), String> {
    let dir = target_dir().join("xtask").join(fmu.package);
    describe(fmu, build, "1970-01-01T00:00:00Z", &dir)?;
    let fresh = dir.join("fmu-interface.md");
    let text =
        fs::read_to_string(&fresh).map_err(|e| format!("cannot read {}: {e}", fresh.display()))?;
    let path = root().join(fmu.committed_interface);
    if fs::read_to_string(&path).ok().as_deref() == Some(text.as_str()) {
        println!("{} is up to date", path.display());
        return Ok(());
    }
    fs::create_dir_all(path.parent().expect("has a parent"))
        .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// Packaging runs on Linux x86-64: the archives' `linux64` binary is the build machine's own
/// library, and the other platforms are cross-compiled from it.
fn check_build_machine() -> Result<(), String> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Ok(()),
        (os, arch) => Err(format!(
            "packaging on {os}/{arch} is not supported: allowed Linux on x86_64 (the other \
             platforms are cross-compiled from there)"
        )),
    }
}

/// The cdylibs of every FMU for the platforms other than the build machine's
/// ([`cross::CROSS_PLATFORMS`]: Windows x86-64, Linux aarch64), built with the profile of
/// `build` (release, or [`CROSS_TEST_PROFILE`] for the test build).
pub fn build_cross(build: Build) -> Result<Vec<BuiltLibrary>, String> {
    cross::build_cdylibs(
        &fmu_libraries(),
        &cross::CROSS_PLATFORMS,
        build.cross_profile(),
        &build.cross_target_dir(),
    )
}

/// The cargo command of [`build_cross`] alone (the Rust targets and linkers must be there:
/// [`cross::ensure_toolchains`]), for a caller that runs it in the background.
pub fn cross_command(build: Build) -> Command {
    let packages: Vec<&str> = FMUS.iter().map(|f| f.cdylib_package).collect();
    cross::cdylib_command(
        &packages,
        &cross::CROSS_PLATFORMS,
        build.cross_profile(),
        &build.cross_target_dir(),
    )
}

/// Each FMU's binary: its cdylib package and the library name.
fn fmu_libraries() -> Vec<(&'static str, String)> {
    FMUS.iter()
        .map(|f| (f.cdylib_package, f.library_name()))
        .collect()
}

/// The library of `fmu` for `platform` among `cross` (the build machine's own comes from
/// `build`).
pub fn library_for(
    fmu: &FmuCrate,
    platform: &Platform,
    build: Build,
    cross: &[BuiltLibrary],
) -> Result<PathBuf, String> {
    if platform.triple == cross::LINUX_X86_64.triple {
        return Ok(build.library(fmu));
    }
    cross
        .iter()
        .find(|l| l.package == fmu.cdylib_package && l.platform.triple == platform.triple)
        .map(|l| l.path.clone())
        .ok_or_else(|| {
            format!(
                "no {} library of {} was built",
                platform.triple, fmu.cdylib_package
            )
        })
}

/// Writes `target/fmu/<id>.fmu` with the binaries of every platform of `platforms` that FMI 2.0
/// names.
pub(crate) fn package(
    fmu: &FmuCrate,
    build: Build,
    platforms: &[&Platform],
    cross: &[BuiltLibrary],
) -> Result<(), String> {
    let md_path = root().join(fmu.committed_description);
    let Some((xml, html)) = committed_if_current(fmu, build)? else {
        return Err(format!(
            "{} is missing or differs from what the variable table generates: run `cargo xtask model-description` and commit it",
            md_path.display()
        ));
    };
    check_build_machine()?;
    let id = fmu.model_identifier;
    let mut binaries = Vec::new();
    for platform in platforms {
        let Some(name) = platform.fmi2_binary(id) else {
            continue;
        };
        let path = library_for(fmu, platform, build, cross)?;
        let bytes = fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        binaries.push((name, bytes));
    }

    let mut entries: Vec<(String, &[u8])> = vec![("modelDescription.xml".into(), xml.as_bytes())];
    entries.extend(binaries.iter().map(|(n, b)| (n.clone(), b.as_slice())));
    entries.push(("documentation/index.html".into(), html.as_bytes()));
    entries.push(("documentation/build.txt".into(), build.note().as_bytes()));
    write_archive(&format!("{id}.fmu"), &entries)
}

/// Writes `target/fmu/<file_name>`, a zip of `entries` (deflated, mode 0644) in their order;
/// written beside and renamed, so a reader never sees half an archive.
pub(crate) fn write_archive(file_name: &str, entries: &[(String, &[u8])]) -> Result<(), String> {
    let out_dir = target_dir().join("fmu");
    fs::create_dir_all(&out_dir)
        .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let path = out_dir.join(file_name);
    let partial = out_dir.join(format!("{file_name}.partial"));
    let file = fs::File::create(&partial)
        .map_err(|e| format!("cannot create {}: {e}", partial.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| format!("cannot add {name} to the FMU: {e}"))?;
        zip.write_all(bytes)
            .map_err(|e| format!("cannot write {name} into the FMU: {e}"))?;
    }
    zip.finish()
        .map_err(|e| format!("cannot finish {}: {e}", partial.display()))?;
    fs::rename(&partial, &path).map_err(|e| format!("cannot move the FMU into place: {e}"))?;
    println!("wrote {}", path.display());
    Ok(())
}
