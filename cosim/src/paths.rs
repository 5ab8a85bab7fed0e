//! Where the host finds the repository's files when no path is given: the workspace it was
//! built from, and the controller FMU that `cargo xtask fmu` writes.

use std::path::{Path, PathBuf};

/// The workspace root this crate was built from.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// The controller FMU to load: `given`, else `$FTSTA_FMU`, else `target/fmu/FtStaController.fmu`
/// below the current folder when it exists there, else below [`workspace_root`] (honouring
/// `CARGO_TARGET_DIR`).
pub fn controller_fmu(given: Option<&Path>) -> PathBuf {
    if let Some(p) = given {
        return p.to_path_buf();
    }
    if let Some(p) = std::env::var_os("FTSTA_FMU") {
        return PathBuf::from(p);
    }
    let local = PathBuf::from("target/fmu/FtStaController.fmu");
    if local.is_file() {
        return local;
    }
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
        .join("fmu/FtStaController.fmu")
}
