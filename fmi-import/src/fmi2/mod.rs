//! FMI 2.0 Co-Simulation import: the model description ([`description`]), the 34 functions
//! ([`ffi`]), the logger callback ([`logger`]), and [`Fmu`] / [`Instance`], which load a binary
//! and drive its slaves through the state machine of the standard.

pub mod description;
pub mod ffi;
pub mod logger;

use std::ffi::{c_void, CString};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use libloading::Library;

use crate::unpack::{file_uri, library_extension, UnpackLimits, Unpacker};
use crate::FmuError;
pub use description::{is_c_identifier, ModelInfo, VarType, VariableInfo};
use ffi::{Fmi2CallbackFunctions, Fmi2Component, Fmi2Functions, Fmi2Status, Fmi2ValueReference};
pub use logger::{LogRecord, LogRouter};

/// The `binaries/` folder name FMI 2.0 gives this platform.
pub fn platform_folder() -> Option<&'static str> {
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        Some("linux64")
    } else if cfg!(all(target_os = "linux", target_arch = "x86")) {
        Some("linux32")
    } else if cfg!(all(target_os = "macos", target_arch = "x86_64")) {
        Some("darwin64")
    } else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
        Some("win64")
    } else {
        None
    }
}

/// An unpacked, loaded FMU. Instances borrow it, so the library outlives them.
pub struct Fmu {
    info: ModelInfo,
    functions: Fmi2Functions,
    // Field order is drop order: unload the library before deleting the unpacked files.
    _library: Library,
    root: PathBuf,
    _dir: tempfile::TempDir,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("model", &self.info.model_name)
            .field("root", &self.root)
            .finish()
    }
}

impl Fmu {
    /// Unpacks `path` into a temporary folder, parses its model description and loads its
    /// binary for this platform, with the default [`UnpackLimits`].
    pub fn load(path: &Path) -> Result<Fmu, FmuError> {
        Fmu::load_with_limits(path, UnpackLimits::default())
    }

    /// [`Fmu::load`] with explicit size limits. Only what the host uses is unpacked: the model
    /// description, the one binary `binaries/<platform>/<modelIdentifier>.<ext>` and
    /// `resources/`; each entry and the total are held to `limits`.
    pub fn load_with_limits(path: &Path, limits: UnpackLimits) -> Result<Fmu, FmuError> {
        let file = File::open(path).map_err(|source| FmuError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut archive = zip::ZipArchive::new(file).map_err(|e| FmuError::NotAZip {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let dir = tempfile::Builder::new()
            .prefix("fmu-")
            .tempdir()
            .map_err(|source| FmuError::Io {
                path: std::env::temp_dir(),
                source,
            })?;
        let root = dir.path().to_path_buf();
        let mut unpacker = Unpacker {
            archive: &mut archive,
            archive_path: path,
            root: &root,
            limits,
            total: 0,
        };
        let xml_bytes = match unpacker.read_entry("modelDescription.xml")? {
            Some(bytes) => bytes,
            None => {
                return Err(FmuError::NoModelDescription {
                    path: path.to_path_buf(),
                })
            }
        };
        let md_path = root.join("modelDescription.xml");
        std::fs::write(&md_path, &xml_bytes).map_err(|source| FmuError::Io {
            path: md_path.clone(),
            source,
        })?;
        let xml = String::from_utf8(xml_bytes).map_err(|e| {
            FmuError::BadModelDescription(format!("modelDescription.xml is not UTF-8: {e}"))
        })?;
        let info = ModelInfo::parse(&xml)?;

        let platform = platform_folder().ok_or_else(|| FmuError::NoBinary {
            expected: "a platform FMI 2.0 names (linux64, darwin64, win64, linux32)".into(),
            found: "this host's platform has no FMI 2.0 binaries folder".into(),
        })?;
        // `ModelInfo::parse` made sure the identifier is a C identifier: `rel` has no `/`, `..`
        // or anything else that could leave `binaries/<platform>/`.
        let rel = format!(
            "binaries/{platform}/{}.{}",
            info.model_identifier,
            library_extension()
        );
        let found_binary = unpacker.extract_entry(&rel)?;
        let resources: Vec<String> = unpacker
            .archive
            .file_names()
            .filter_map(|n| n.ok().map(|n| n.into_owned()))
            .filter(|n| n.starts_with("resources/"))
            .collect();
        for name in &resources {
            unpacker.extract_entry(name)?;
        }
        if !found_binary {
            // Only regular files count as found: a symbolic link (or folder) under the expected
            // name is what was refused, so the message says so instead of listing it.
            let mut found = Vec::new();
            let mut not_regular = None;
            for i in 0..archive.len() {
                let Ok(entry) = archive.by_index_raw(i) else {
                    continue;
                };
                let Ok(name) = entry.name().map(|n| n.into_owned()) else {
                    continue;
                };
                if !name.starts_with("binaries/") || name.ends_with('/') {
                    continue;
                }
                if entry.is_file() {
                    found.push(name);
                } else if name == rel {
                    not_regular = Some(if entry.is_symlink() {
                        "a symbolic link"
                    } else {
                        "not a regular file"
                    });
                }
            }
            found.sort();
            let mut found = if found.is_empty() {
                "none".to_string()
            } else {
                found.join(", ")
            };
            if let Some(what) = not_regular {
                found.push_str(&format!("; `{rel}` is {what}: allowed a regular file"));
            }
            return Err(FmuError::NoBinary {
                expected: rel,
                found,
            });
        }
        let lib_path = root.join(&rel);
        // Belt and braces: the file loaded is a regular file inside binaries/<platform>/ of
        // this unpacked FMU, whatever links or names the archive held.
        let binaries = root.join("binaries").join(platform);
        let inside = match (lib_path.canonicalize(), binaries.canonicalize()) {
            (Ok(lib), Ok(bin)) => lib.starts_with(&bin) && lib.is_file(),
            _ => false,
        };
        if !inside {
            return Err(FmuError::Load {
                path: lib_path,
                reason: format!(
                    "the binary does not resolve to a regular file inside binaries/{platform}/ of the FMU"
                ),
            });
        }
        // SAFETY: loading runs the library's initialisers; an FMU binary is trusted code the
        // user chose to put in the loop.
        let library = unsafe { Library::new(&lib_path) }.map_err(|e| FmuError::Load {
            path: lib_path.clone(),
            reason: e.to_string(),
        })?;
        // SAFETY: the symbols have the standard FMI 2.0 signatures; `library` is kept in `Fmu`
        // for as long as the table is.
        let functions =
            unsafe { Fmi2Functions::resolve(&library) }.map_err(FmuError::MissingFunctions)?;
        Ok(Fmu {
            info,
            functions,
            _library: library,
            root,
            _dir: dir,
        })
    }

    /// The model description.
    pub fn info(&self) -> &ModelInfo {
        &self.info
    }

    /// Folder the FMU was unpacked into.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// `fmi2GetVersion`.
    pub fn version(&self) -> String {
        // SAFETY: returns a static NUL-terminated string per the standard.
        let p = unsafe { (self.functions.get_version)() };
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: non-NULL static string.
            unsafe { std::ffi::CStr::from_ptr(p) }
                .to_string_lossy()
                .into_owned()
        }
    }

    /// Instantiates a Co-Simulation slave whose messages go to `router`.
    pub fn instantiate(
        &self,
        instance_name: &str,
        router: Arc<LogRouter>,
        logging_on: bool,
    ) -> Result<Instance<'_>, FmuError> {
        let bad = |what: &str| FmuError::BadValue {
            name: what.into(),
            reason: "contains a NUL byte".into(),
        };
        let name_c = CString::new(instance_name).map_err(|_| bad("instance name"))?;
        let guid_c = CString::new(self.info.guid.as_str()).map_err(|_| bad("guid"))?;
        let resources_c = CString::new(file_uri(&self.root.join("resources")))
            .map_err(|_| bad("resource location"))?;
        let callbacks = Box::new(Fmi2CallbackFunctions {
            logger: Some(logger::callback()),
            allocate_memory: Some(calloc),
            free_memory: Some(free),
            step_finished: None,
            component_environment: Arc::as_ptr(&router) as *mut c_void,
        });
        // SAFETY: every pointer is valid for the call; `callbacks` (boxed, so its address is
        // stable) and `router` are kept in the instance for as long as the FMU may call back.
        let component = unsafe {
            (self.functions.instantiate)(
                name_c.as_ptr(),
                ffi::FMI2_COSIMULATION,
                guid_c.as_ptr(),
                resources_c.as_ptr(),
                &*callbacks,
                ffi::FMI2_FALSE,
                if logging_on {
                    ffi::FMI2_TRUE
                } else {
                    ffi::FMI2_FALSE
                },
            )
        };
        if component.is_null() {
            return Err(FmuError::Instantiate {
                instance: instance_name.into(),
                messages: router.problems(),
            });
        }
        Ok(Instance {
            fmu: self,
            component,
            _callbacks: callbacks,
            router,
            phase: Phase::Instantiated,
            worst: ffi::status::OK,
        })
    }
}

extern "C" {
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// Where an instance is in the FMI 2.0 Co-Simulation state machine, as far as the host drove
/// it successfully.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// After fmi2EnterInitializationMode.
    Initialization,
    /// After fmi2ExitInitializationMode: steps may be taken, fmi2Terminate is legal.
    Stepping,
    /// After fmi2Terminate.
    Terminated,
}

/// One Co-Simulation slave. Freed on drop, after `fmi2Terminate` when that call is legal
/// (steps were possible and nothing failed).
pub struct Instance<'a> {
    fmu: &'a Fmu,
    component: Fmi2Component,
    _callbacks: Box<Fmi2CallbackFunctions>,
    router: Arc<LogRouter>,
    phase: Phase,
    /// Worst status an FMI call returned since instantiation or the last successful fmi2Reset:
    /// after fmi2Error only fmi2Reset, getters and fmi2FreeInstance are legal, after fmi2Fatal
    /// no call at all (FMI 2.0.4 §2.1.3), so none is made.
    worst: Fmi2Status,
}

impl std::fmt::Debug for Instance<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("model", &self.fmu.info.model_name)
            .field("phase", &self.phase)
            .finish()
    }
}

impl<'a> Instance<'a> {
    /// The FMU this instance belongs to.
    pub fn fmu(&self) -> &'a Fmu {
        self.fmu
    }

    /// Where this instance's messages go.
    pub fn router(&self) -> &Arc<LogRouter> {
        &self.router
    }

    /// Refuses to call `function` after fmi2Fatal.
    fn guard(&self, function: &'static str) -> Result<(), FmuError> {
        if self.worst == ffi::status::FATAL {
            Err(FmuError::AfterFatal { function })
        } else {
            Ok(())
        }
    }

    fn check(&mut self, function: &'static str, status: Fmi2Status) -> Result<(), FmuError> {
        if matches!(status, ffi::status::ERROR | ffi::status::FATAL) {
            self.worst = self.worst.max(status);
        }
        match status {
            ffi::status::OK | ffi::status::WARNING => Ok(()),
            _ => Err(FmuError::Call {
                function,
                status,
                messages: self.router.problems(),
            }),
        }
    }

    fn f(&self) -> &Fmi2Functions {
        &self.fmu.functions
    }

    /// `fmi2SetDebugLogging(on, categories)`; an empty list means all categories.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), FmuError> {
        self.guard("fmi2SetDebugLogging")?;
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c))
            .collect::<Result<_, _>>()
            .map_err(|_| FmuError::BadValue {
                name: "log category".into(),
                reason: "contains a NUL byte".into(),
            })?;
        let ptrs: Vec<ffi::Fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `ptrs` points into `owned`, both alive for the call.
        let s = unsafe {
            (self.f().set_debug_logging)(
                self.component,
                on as ffi::Fmi2Boolean,
                ptrs.len(),
                if ptrs.is_empty() {
                    std::ptr::null()
                } else {
                    ptrs.as_ptr()
                },
            )
        };
        self.check("fmi2SetDebugLogging", s)
    }

    /// `fmi2SetupExperiment` with no tolerance and an optional stop time.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), FmuError> {
        self.guard("fmi2SetupExperiment")?;
        // SAFETY: valid component.
        let s = unsafe {
            (self.f().setup_experiment)(
                self.component,
                ffi::FMI2_FALSE,
                0.0,
                start,
                stop.is_some() as ffi::Fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        self.guard("fmi2EnterInitializationMode")?;
        // SAFETY: valid component.
        let s = unsafe { (self.f().enter_initialization_mode)(self.component) };
        self.check("fmi2EnterInitializationMode", s)?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        self.guard("fmi2ExitInitializationMode")?;
        // SAFETY: valid component.
        let s = unsafe { (self.f().exit_initialization_mode)(self.component) };
        self.check("fmi2ExitInitializationMode", s)?;
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuError> {
        self.guard("fmi2DoStep")?;
        // SAFETY: valid component.
        let s = unsafe { (self.f().do_step)(self.component, t, h, ffi::FMI2_TRUE) };
        self.check("fmi2DoStep", s)
    }

    /// Whether the instance may still be driven (no fmi2Error or fmi2Fatal so far).
    pub fn is_usable(&self) -> bool {
        self.worst < ffi::status::ERROR
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        self.guard("fmi2Terminate")?;
        // SAFETY: valid component.
        let s = unsafe { (self.f().terminate)(self.component) };
        self.check("fmi2Terminate", s)?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to the state right after instantiation.
    pub fn reset(&mut self) -> Result<(), FmuError> {
        self.guard("fmi2Reset")?;
        // SAFETY: valid component.
        let s = unsafe { (self.f().reset)(self.component) };
        self.check("fmi2Reset", s)?;
        // A successful reset makes the instance new: an error before it no longer counts.
        self.phase = Phase::Instantiated;
        self.worst = ffi::status::OK;
        Ok(())
    }

    /// `fmi2SetReal`.
    pub fn set_real(&mut self, vrs: &[Fmi2ValueReference], values: &[f64]) -> Result<(), FmuError> {
        self.guard("fmi2SetReal")?;
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both slices have `vrs.len()` elements.
        let s = unsafe {
            (self.f().set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetReal", s)
    }

    /// `fmi2GetReal`.
    pub fn get_real(
        &mut self,
        vrs: &[Fmi2ValueReference],
        values: &mut [f64],
    ) -> Result<(), FmuError> {
        self.guard("fmi2GetReal")?;
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both slices have `vrs.len()` elements.
        let s = unsafe {
            (self.f().get_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        self.check("fmi2GetReal", s)
    }

    /// `fmi2SetInteger`.
    pub fn set_integer(
        &mut self,
        vrs: &[Fmi2ValueReference],
        values: &[i32],
    ) -> Result<(), FmuError> {
        self.guard("fmi2SetInteger")?;
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both slices have `vrs.len()` elements.
        let s = unsafe {
            (self.f().set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetInteger", s)
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(
        &mut self,
        vrs: &[Fmi2ValueReference],
        values: &mut [i32],
    ) -> Result<(), FmuError> {
        self.guard("fmi2GetInteger")?;
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both slices have `vrs.len()` elements.
        let s = unsafe {
            (self.f().get_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        self.check("fmi2GetInteger", s)
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(
        &mut self,
        vrs: &[Fmi2ValueReference],
        values: &[bool],
    ) -> Result<(), FmuError> {
        self.guard("fmi2SetBoolean")?;
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        let raw: Vec<ffi::Fmi2Boolean> = values.iter().map(|&b| b as ffi::Fmi2Boolean).collect();
        // SAFETY: both slices have `vrs.len()` elements.
        let s = unsafe {
            (self.f().set_boolean)(self.component, vrs.as_ptr(), vrs.len(), raw.as_ptr())
        };
        self.check("fmi2SetBoolean", s)
    }

    /// `fmi2GetBoolean`.
    pub fn get_boolean(
        &mut self,
        vrs: &[Fmi2ValueReference],
        values: &mut [bool],
    ) -> Result<(), FmuError> {
        self.guard("fmi2GetBoolean")?;
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // The host reads one Boolean per step: a stack buffer for short lists, so the step
        // does not allocate.
        let mut small = [ffi::FMI2_FALSE; 8];
        let mut large = Vec::new();
        let raw: &mut [_] = if vrs.len() <= small.len() {
            &mut small[..vrs.len()]
        } else {
            large.resize(vrs.len(), ffi::FMI2_FALSE);
            &mut large
        };
        // SAFETY: both slices have `vrs.len()` elements.
        let s = unsafe {
            (self.f().get_boolean)(self.component, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr())
        };
        self.check("fmi2GetBoolean", s)?;
        for (v, r) in values.iter_mut().zip(raw.iter()) {
            *v = *r != ffi::FMI2_FALSE;
        }
        Ok(())
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if self.worst == ffi::status::FATAL {
            // The standard allows no further call at all: leak the instance.
            return;
        }
        // SAFETY: valid component, freed exactly once; errors here have nowhere to go.
        unsafe {
            // fmi2Terminate is legal only in stepComplete (and stepFailed): never in
            // initialization mode, after fmi2Terminate, or in the error state.
            if self.phase == Phase::Stepping && self.worst < ffi::status::ERROR {
                (self.fmu.functions.terminate)(self.component);
            }
            (self.fmu.functions.free_instance)(self.component);
        }
    }
}
