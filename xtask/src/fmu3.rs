//! The FMI 3.0 archives: `target/fmu/<id>-fmi3.fmu` beside each FMI 2.0 `<id>.fmu`, from the
//! same library (it exports both versions' functions) and the FMI 3 description the FMU crate's
//! `describe` binary writes under `fmi3/`. The committed FMI 3 descriptions and interface
//! contracts live in `modelDescription/fmi3/<id>/` and `docs/fmu-interface-fmi3-<id>.md`.

use std::fs;
use std::path::{Path, PathBuf};

use crate::fmu::{describe, Build, FmuCrate, FMUS};
use crate::{root, target_dir};

/// The committed FMI 3 model description of `fmu`.
fn committed_description(fmu: &FmuCrate) -> PathBuf {
    root()
        .join("modelDescription/fmi3")
        .join(fmu.model_identifier)
        .join("modelDescription.xml")
}

/// The committed FMI 3 interface contract of `fmu`.
fn committed_interface(fmu: &FmuCrate) -> PathBuf {
    root().join(format!(
        "docs/fmu-interface-fmi3-{}.md",
        fmu.model_identifier
    ))
}

/// The FMI 3 files (description, documentation, interface) the table generates with `date`.
fn generated(fmu: &FmuCrate, build: Build, date: &str) -> Result<[String; 3], String> {
    let dir = target_dir().join("xtask").join(fmu.package);
    describe(fmu, build, date, &dir)?;
    let dir = dir.join("fmi3");
    let read = |p: PathBuf| {
        fs::read_to_string(&p).map_err(|e| format!("cannot read {}: {e}", p.display()))
    };
    Ok([
        read(dir.join("modelDescription.xml"))?,
        read(dir.join("documentation").join("index.html"))?,
        read(dir.join("fmu-interface.md"))?,
    ])
}

/// The committed date of `fmu`'s FMI 3 description, if it is exactly what the table generates.
fn current(fmu: &FmuCrate, build: Build) -> Result<Option<[String; 3]>, String> {
    let Ok(xml) = fs::read_to_string(committed_description(fmu)) else {
        return Ok(None);
    };
    let Some(date) = crate::fmu::generation_date(&xml) else {
        return Ok(None);
    };
    let files = generated(fmu, build, date)?;
    Ok((files[0] == xml).then_some(files))
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    if fs::read_to_string(path).ok().as_deref() == Some(text) {
        println!("{} is up to date", path.display());
        return Ok(());
    }
    fs::create_dir_all(path.parent().expect("has a parent"))
        .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// `cargo xtask model-description`, FMI 3 part: rewrites the committed description when the
/// table changed (keeping it, and its date, when not) and the interface contract.
pub fn write_committed(fmu: &FmuCrate, build: Build) -> Result<(), String> {
    let files = match current(fmu, build)? {
        Some(files) => files,
        None => {
            let now = humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string();
            generated(fmu, build, &now)?
        }
    };
    write(&committed_description(fmu), &files[0])?;
    write(&committed_interface(fmu), &files[2])
}

/// Writes `target/fmu/<id>-fmi3.fmu` with the committed FMI 3 description and, for each
/// `(platform tuple, library file)` of `binaries`, `binaries/<tuple>/<id>.<ext>` (the
/// extension from the file); called by [`crate::package::package_all`] beside the FMI 2 archive. Refuses a committed description that drifted from the table.
pub fn package(fmu: &FmuCrate, build: Build, binaries: &[(&str, PathBuf)]) -> Result<(), String> {
    let Some([xml, html, _]) = current(fmu, build)? else {
        return Err(format!(
            "{} is missing or differs from what the variable table generates: run `cargo xtask model-description` and commit it",
            committed_description(fmu).display()
        ));
    };
    let id = fmu.model_identifier;
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        ("documentation/index.html".into(), html.into_bytes()),
        (
            "documentation/build.txt".into(),
            build.note().as_bytes().to_vec(),
        ),
    ];
    for (tuple, lib) in binaries {
        let ext = lib
            .extension()
            .and_then(|e| e.to_str())
            .ok_or_else(|| format!("{} has no extension", lib.display()))?;
        let bytes = fs::read(lib).map_err(|e| format!("cannot read {}: {e}", lib.display()))?;
        entries.push((format!("binaries/{tuple}/{id}.{ext}"), bytes));
    }
    let entries: Vec<(String, &[u8])> = entries.iter().map(|(n, b)| (n.clone(), &b[..])).collect();
    crate::fmu::write_archive(&format!("{id}-fmi3.fmu"), &entries)
}

/// `cargo xtask model-description [--test-build]`, FMI 3 part (after the FMI 2 part, whose
/// build it reuses).
pub fn run_model_description(args: &[String]) -> Result<(), String> {
    let build = build_of(args);
    FMUS.iter().try_for_each(|fmu| write_committed(fmu, build))
}

/// The build the FMI 2 part of the same task used (its arguments were checked there).
fn build_of(args: &[String]) -> Build {
    if args.iter().any(|a| a == "--test-build") {
        Build::Test
    } else {
        Build::Release
    }
}
