//! Tasks `fmu` and `model-description`: the FMU package and its model description, both from the
//! one variable table of `fmu_controller::model`.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_controller::fmi2::description::{documentation_html, model_description_xml};
use fmu_controller::fmi2::Model;
use fmu_controller::model::FtStaController;

/// The workspace root (xtask lives one level below it).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask is inside the workspace")
        .to_path_buf()
}

fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
}

/// Path of the committed model description.
pub fn committed_model_description(root: &Path) -> PathBuf {
    root.join("modelDescription").join("modelDescription.xml")
}

/// The `generationDateAndTime` attribute of a model description.
fn generation_date(xml: &str) -> Option<&str> {
    let key = "generationDateAndTime=\"";
    let start = xml.find(key)? + key.len();
    let len = xml[start..].find('"')?;
    Some(&xml[start..start + len])
}

/// Whether `xml` is exactly what the table generates (with `xml`'s own date).
fn matches_table(xml: &str) -> Result<bool, String> {
    let Some(date) = generation_date(xml) else {
        return Ok(false);
    };
    Ok(model_description_xml::<FtStaController>(date)? == xml)
}

/// `cargo xtask model-description`: rewrites the committed model description when the table
/// changed (keeping the file, and its date, when it did not).
pub fn run_model_description(_args: &[String]) -> Result<(), String> {
    let path = committed_model_description(&root());
    if let Ok(existing) = fs::read_to_string(&path) {
        if matches_table(&existing)? {
            println!("{} is up to date", path.display());
            return Ok(());
        }
    }
    let now = humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string();
    let xml = model_description_xml::<FtStaController>(&now)?;
    fs::create_dir_all(path.parent().expect("has a parent"))
        .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    fs::write(&path, xml).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// The platform folder of `binaries/` for this host.
fn platform_folder() -> Result<&'static str, String> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        // FMI 2.0 predates Linux on aarch64; importers look in linux64 there too.
        ("linux", "x86_64") | ("linux", "aarch64") => Ok("linux64"),
        (os, arch) => Err(format!(
            "packaging for {os}/{arch} is not supported: allowed linux on x86_64 or aarch64"
        )),
    }
}

/// `cargo xtask fmu`: builds the release cdylib and writes `target/fmu/FtStaController.fmu`.
pub fn run_fmu(_args: &[String]) -> Result<(), String> {
    let root = root();
    let md_path = committed_model_description(&root);
    let xml = fs::read_to_string(&md_path).map_err(|e| {
        format!(
            "cannot read {}: {e} (run `cargo xtask model-description`)",
            md_path.display()
        )
    })?;
    if !matches_table(&xml)? {
        return Err(format!(
            "{} differs from what the variable table generates: run `cargo xtask model-description` and commit it",
            md_path.display()
        ));
    }

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(&root)
        .args(["build", "--release", "-p", "fmu-controller", "--lib"])
        .status()
        .map_err(|e| format!("cannot run cargo build: {e}"))?;
    if !status.success() {
        return Err(format!(
            "cargo build --release -p fmu-controller --lib failed: {status}"
        ));
    }
    let target = target_dir(&root);
    let so = target.join("release").join("libfmu_controller.so");
    let binary = fs::read(&so).map_err(|e| format!("cannot read {}: {e}", so.display()))?;

    let method_path = root.join("fmu-controller").join("src").join("method.md");
    let method = fs::read_to_string(&method_path)
        .map_err(|e| format!("cannot read {}: {e}", method_path.display()))?;
    let html = documentation_html::<FtStaController>(&method);

    let out_dir = target.join("fmu");
    fs::create_dir_all(&out_dir)
        .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let fmu = out_dir.join(format!("{}.fmu", FtStaController::MODEL_IDENTIFIER));
    // Written beside and renamed, so a reader never sees half an archive.
    let partial = out_dir.join(format!("{}.fmu.partial", FtStaController::MODEL_IDENTIFIER));
    let file = fs::File::create(&partial)
        .map_err(|e| format!("cannot create {}: {e}", partial.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), xml.as_bytes()),
        (
            format!(
                "binaries/{}/{}.so",
                platform_folder()?,
                FtStaController::MODEL_IDENTIFIER
            ),
            &binary,
        ),
        ("documentation/index.html".into(), html.as_bytes()),
    ];
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| format!("cannot add {name} to the FMU: {e}"))?;
        zip.write_all(bytes)
            .map_err(|e| format!("cannot write {name} into the FMU: {e}"))?;
    }
    zip.finish()
        .map_err(|e| format!("cannot finish {}: {e}", partial.display()))?;
    fs::rename(&partial, &fmu).map_err(|e| format!("cannot move the FMU into place: {e}"))?;
    println!("wrote {}", fmu.display());
    Ok(())
}
