//! Unpacking an FMU archive with size limits: an archive is untrusted input, so only named
//! entries are read, each and the total held to [`UnpackLimits`], and no entry may land outside
//! the unpacked folder. Version-free: what FMI 2.0 and FMI 3.0 archives share.

use std::fs::File;
use std::path::Path;

use crate::FmuError;

/// Size limits for unpacking an FMU: an archive is untrusted input, and a few kilobytes of zip
/// can claim (or inflate to) terabytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnpackLimits {
    /// Largest single entry, bytes (uncompressed).
    pub max_entry_bytes: u64,
    /// Largest sum over the entries unpacked, bytes.
    pub max_total_bytes: u64,
}

impl Default for UnpackLimits {
    /// 256 MiB per entry and 512 MiB in all: a controller FMU with debug information is a few
    /// MiB, so this leaves room for large resources while a bomb stops early.
    fn default() -> Self {
        UnpackLimits {
            max_entry_bytes: 256 << 20,
            max_total_bytes: 512 << 20,
        }
    }
}

/// The file extension of a shared library on this platform.
pub fn library_extension() -> &'static str {
    if cfg!(target_os = "macos") {
        "dylib"
    } else if cfg!(target_os = "windows") {
        "dll"
    } else {
        "so"
    }
}

/// `file://` URI of a local absolute path, percent-encoding everything but unreserved
/// characters and `/` (RFC 3986), as `fmi2Instantiate`'s `fmuResourceLocation` requires.
pub fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

/// Reads entries of an FMU archive by exact name, within the size limits.
pub(crate) struct Unpacker<'a> {
    pub(crate) archive: &'a mut zip::ZipArchive<File>,
    pub(crate) archive_path: &'a Path,
    pub(crate) root: &'a Path,
    pub(crate) limits: UnpackLimits,
    pub(crate) total: u64,
}

impl Unpacker<'_> {
    fn not_a_zip(&self, reason: String) -> FmuError {
        FmuError::NotAZip {
            path: self.archive_path.to_path_buf(),
            reason,
        }
    }

    /// The bytes of regular file `name`, or None when the archive has no such file.
    pub(crate) fn read_entry(&mut self, name: &str) -> Result<Option<Vec<u8>>, FmuError> {
        use std::io::Read;
        let limits = self.limits;
        let archive_path = self.archive_path.to_path_buf();
        let mut entry = match self.archive.by_name(name) {
            Ok(e) => e,
            Err(zip::result::ZipError::FileNotFound) => return Ok(None),
            Err(e) => {
                return Err(FmuError::NotAZip {
                    path: archive_path,
                    reason: format!("cannot read `{name}`: {e}"),
                })
            }
        };
        if !entry.is_file() {
            return Ok(None);
        }
        let too_large = |what: &str, limit: u64, limit_name: &'static str| FmuError::TooLarge {
            path: archive_path.clone(),
            what: what.to_string(),
            limit,
            name: limit_name,
        };
        // The declared size may lie: read at most one byte past the limit and look.
        let entry_limit = limits.max_entry_bytes;
        let remaining = limits.max_total_bytes.saturating_sub(self.total);
        if entry.size() > entry_limit {
            return Err(too_large(
                &format!("entry `{name}`"),
                entry_limit,
                "max_entry_bytes",
            ));
        }
        let mut bytes = Vec::new();
        (&mut entry)
            .take(entry_limit.min(remaining).saturating_add(1))
            .read_to_end(&mut bytes)
            .map_err(|e| FmuError::NotAZip {
                path: archive_path.clone(),
                reason: format!("cannot unpack `{name}`: {e}"),
            })?;
        let n = bytes.len() as u64;
        if n > entry_limit {
            return Err(too_large(
                &format!("entry `{name}`"),
                entry_limit,
                "max_entry_bytes",
            ));
        }
        if n > remaining {
            return Err(too_large(
                "the FMU (description, binary and resources)",
                limits.max_total_bytes,
                "max_total_bytes",
            ));
        }
        self.total += n;
        Ok(Some(bytes))
    }

    /// Unpacks regular file `name` under the root; false when the archive has no such file.
    /// Names that would leave the root (absolute, `..`) are refused.
    pub(crate) fn extract_entry(&mut self, name: &str) -> Result<bool, FmuError> {
        let safe = std::path::Path::new(name)
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        if !safe {
            return Err(self.not_a_zip(format!(
                "entry `{name}` would land outside the unpacked FMU"
            )));
        }
        let Some(bytes) = self.read_entry(name)? else {
            return Ok(false);
        };
        let target = self.root.join(name);
        let io = |source| FmuError::Io {
            path: target.clone(),
            source,
        };
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(io)?;
        }
        std::fs::write(&target, bytes).map_err(io)?;
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn file_uri_escapes_reserved_characters() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/c%d/resources")),
            "file:///tmp/a%20b/c%25d/resources"
        );
    }
}
