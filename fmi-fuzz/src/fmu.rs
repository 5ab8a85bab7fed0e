//! Finding, unpacking and loading the FMU: the binary through `fmi-sys`'s bindings (generated
//! from the official FMI 2.0 headers, loaded with libloading), the model description with
//! [`crate::md`].

use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use fmi_sys::fmi2::Fmi2Binding;

use crate::calls::FUNCTIONS;
use crate::md::ModelDescription;

/// Where the FMU is: `$FTSTA_FMU`, else `target/fmu/FtStaController.fmu` of this workspace.
pub fn fmu_path() -> PathBuf {
    std::env::var_os("FTSTA_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../target/fmu/FtStaController.fmu")
                .components()
                .collect()
        })
}

/// The three FMUs of the workspace, by model identifier: the fuzz tests and the corpus replay
/// run against each.
pub const MODEL_IDENTIFIERS: [&str; 3] = ["FtStaController", "QuadrotorPlant", "Reference"];

/// Where the FMU `model_identifier` is: [`fmu_path`] for the controller, else
/// `target/fmu/<model_identifier>.fmu` of this workspace (`cargo xtask fmu` builds all three).
pub fn fmu_path_of(model_identifier: &str) -> PathBuf {
    if model_identifier == "FtStaController" {
        return fmu_path();
    }
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../target/fmu")
        .join(format!("{model_identifier}.fmu"))
        .components()
        .collect()
}

/// An FMU ready to call: its unpacked directory, model description and loaded binary.
pub struct Fmu {
    /// The 34 functions (all checked present at load).
    pub api: Fmi2Binding,
    /// The model description.
    pub md: ModelDescription,
    /// `file://` URI of the `resources` folder, for `fmi2Instantiate`.
    pub resource_uri: CString,
    /// The unpacked directory.
    pub dir: PathBuf,
    /// The shared library that was loaded.
    pub binary: PathBuf,
    _temp: Option<tempfile::TempDir>,
}

// SAFETY: the binding holds only function pointers and the library handle; the FMU declares
// canBeInstantiatedOnlyOncePerProcess="false", so its functions may be called from any thread
// on distinct instances (which is what the concurrency test checks).
unsafe impl Sync for Fmu {}
unsafe impl Send for Fmu {}

/// The FMU at `path` (an `.fmu`, unpacked into a temporary directory kept as long as the
/// returned guard, or an unpacked directory), its model description and the path of its
/// shared library.
pub(crate) struct Unpacked {
    pub(crate) dir: PathBuf,
    pub(crate) temp: Option<tempfile::TempDir>,
    pub(crate) md: ModelDescription,
    pub(crate) binary: PathBuf,
}

/// Unpacks and describes the FMU at `path`; its library is in `binaries/<platform>`.
pub(crate) fn unpacked(path: &Path, platform: &str) -> Result<Unpacked, String> {
    let (dir, temp) = if path.is_dir() {
        (path.to_path_buf(), None)
    } else {
        let temp = tempfile::Builder::new()
            .prefix("fmi-fuzz-")
            .tempdir()
            .map_err(|e| format!("cannot create a temporary directory: {e}"))?;
        unpack(path, temp.path())?;
        (temp.path().to_path_buf(), Some(temp))
    };
    let md_path = dir.join("modelDescription.xml");
    let xml = std::fs::read_to_string(&md_path)
        .map_err(|e| format!("cannot read {}: {e}", md_path.display()))?;
    let md = ModelDescription::parse(&xml)?;
    let binary = dir
        .join("binaries")
        .join(platform)
        .join(format!("{}.so", md.model_identifier));
    Ok(Unpacked {
        dir,
        temp,
        md,
        binary,
    })
}

/// Unpacks the FMU archive `fmu` into `dir`; errors say which archive and why.
pub fn unpack(fmu: &Path, dir: &Path) -> Result<(), String> {
    let file = std::fs::File::open(fmu).map_err(|e| {
        format!(
            "cannot open the FMU {}: {e}. Run `cargo xtask fmu` first (or set FTSTA_FMU)",
            fmu.display()
        )
    })?;
    let mut archive = zip::ZipArchive::new(file)
        .map_err(|e| format!("{} is not a zip archive: {e}", fmu.display()))?;
    archive
        .extract(dir)
        .map_err(|e| format!("cannot unpack {}: {e}", fmu.display()))
}

impl Fmu {
    /// Opens an `.fmu` (unpacked into a temporary directory) or an unpacked FMU directory.
    pub fn open(path: &Path) -> Result<Fmu, String> {
        let Unpacked {
            dir,
            temp,
            md,
            binary,
        } = unpacked(path, "linux64")?;
        // SAFETY: loading an FMU runs its initialisers; that is what an importer does.
        let api = unsafe { Fmi2Binding::new(&binary) }
            .map_err(|e| format!("cannot load {}: {e}", binary.display()))?;
        let missing = missing_functions(&api);
        if !missing.is_empty() {
            return Err(format!(
                "{} does not export {}",
                binary.display(),
                missing.join(", ")
            ));
        }
        let resources = dir.join("resources");
        let uri = format!("file://{}", resources.display());
        Ok(Fmu {
            api,
            md,
            resource_uri: CString::new(uri).map_err(|_| "FMU path contains NUL".to_string())?,
            dir,
            binary,
            _temp: temp,
        })
    }

    /// Drops everything but the shared library, which stays loaded until the process ends.
    /// QuadrotorPlant.fmu and Reference.fmu build their variable tables (generated names) on
    /// the heap once per process, held by a static: unloading the library strands those
    /// blocks, which valgrind's memcheck reports as definitely lost. A runner that exits next
    /// loses nothing by keeping it.
    pub fn close_keeping_library(self) {
        use std::os::unix::ffi::OsStrExt;
        if let Ok(path) = CString::new(self.binary.as_os_str().as_bytes()) {
            // SAFETY: the library is loaded (self.api holds it), so RTLD_NOLOAD only adds a
            // reference that is never released: the drop below does not unmap it.
            unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_NOLOAD) };
        }
        drop(self);
    }

    /// Opens the FMU at [`fmu_path`].
    pub fn open_default() -> Result<Fmu, String> {
        Fmu::open(&fmu_path())
    }
}

/// Names of the FMI 2.0 CS functions the binding could not resolve.
fn missing_functions(api: &Fmi2Binding) -> Vec<&'static str> {
    let present = [
        api.fmi2GetTypesPlatform.is_ok(),
        api.fmi2GetVersion.is_ok(),
        api.fmi2SetDebugLogging.is_ok(),
        api.fmi2Instantiate.is_ok(),
        api.fmi2FreeInstance.is_ok(),
        api.fmi2SetupExperiment.is_ok(),
        api.fmi2EnterInitializationMode.is_ok(),
        api.fmi2ExitInitializationMode.is_ok(),
        api.fmi2Terminate.is_ok(),
        api.fmi2Reset.is_ok(),
        api.fmi2GetReal.is_ok(),
        api.fmi2GetInteger.is_ok(),
        api.fmi2GetBoolean.is_ok(),
        api.fmi2GetString.is_ok(),
        api.fmi2SetReal.is_ok(),
        api.fmi2SetInteger.is_ok(),
        api.fmi2SetBoolean.is_ok(),
        api.fmi2SetString.is_ok(),
        api.fmi2GetFMUstate.is_ok(),
        api.fmi2SetFMUstate.is_ok(),
        api.fmi2FreeFMUstate.is_ok(),
        api.fmi2SerializedFMUstateSize.is_ok(),
        api.fmi2SerializeFMUstate.is_ok(),
        api.fmi2DeSerializeFMUstate.is_ok(),
        api.fmi2GetDirectionalDerivative.is_ok(),
        api.fmi2SetRealInputDerivatives.is_ok(),
        api.fmi2GetRealOutputDerivatives.is_ok(),
        api.fmi2DoStep.is_ok(),
        api.fmi2CancelStep.is_ok(),
        api.fmi2GetStatus.is_ok(),
        api.fmi2GetRealStatus.is_ok(),
        api.fmi2GetIntegerStatus.is_ok(),
        api.fmi2GetBooleanStatus.is_ok(),
        api.fmi2GetStringStatus.is_ok(),
    ];
    FUNCTIONS
        .iter()
        .zip(present)
        .filter(|(_, ok)| !ok)
        .map(|(name, _)| *name)
        .collect()
}

/// Messages the FMU has logged so far (through fmi-sys's C logger shim and the `log` crate).
static MESSAGES: AtomicU64 = AtomicU64::new(0);
static ECHO: AtomicBool = AtomicBool::new(false);

struct CountingLogger;

impl log::Log for CountingLogger {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        MESSAGES.fetch_add(1, Ordering::Relaxed);
        if ECHO.load(Ordering::Relaxed) {
            eprintln!(
                "[{}] {}: {}",
                record.target(),
                record.level(),
                record.args()
            );
        }
    }
    fn flush(&self) {}
}

/// Installs the message counter as the `log` logger (once); `echo` also prints the messages
/// on stderr.
pub fn install_logger(echo: bool) {
    ECHO.store(echo, Ordering::Relaxed);
    if log::set_logger(&CountingLogger).is_ok() {
        log::set_max_level(log::LevelFilter::Trace);
    }
}

/// Counts one message the FMU logged through a callback of the runner's own (FMI 3.0's logger
/// takes a plain message, no C shim needed).
pub(crate) fn count_message() {
    MESSAGES.fetch_add(1, Ordering::Relaxed);
}

/// Number of FMU messages logged so far in this process.
pub fn messages_logged() -> u64 {
    MESSAGES.load(Ordering::Relaxed)
}
