//! Result files written atomically (a temporary sibling, then a rename), so a reader never sees
//! half a file; shared by the run outputs, the plots and the campaign files.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writing results failed; names the file.
#[derive(Debug, thiserror::Error)]
#[error("cannot write `{path}`: {reason}")]
pub struct OutputError {
    /// The file or folder.
    pub path: PathBuf,
    /// What went wrong.
    pub reason: String,
}

impl OutputError {
    /// An error about `path`.
    pub fn new(path: &Path, reason: impl std::fmt::Display) -> Self {
        OutputError {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        }
    }
}

/// Temporary sibling of `path` with the same extension (plotters picks the image format from
/// it), e.g. `dir/.z.png.tmp-1234.png`.
pub fn temp_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    let ext = path
        .extension()
        .map_or(String::new(), |e| format!(".{}", e.to_string_lossy()));
    path.with_file_name(format!(".{name}.tmp-{}{ext}", std::process::id()))
}

/// Writes `bytes` to `path` atomically (temporary sibling, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let tmp = temp_sibling(path);
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        OutputError::new(path, e)
    })
}
