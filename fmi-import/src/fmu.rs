//! The loaded FMU and its Co-Simulation instances, for FMI 2.0 and FMI 3.0 archives alike:
//! [`Fmu::load`] reads `fmiVersion` and resolves that standard's functions, and every
//! [`Instance`] call goes to the version's counterpart (`fmi2SetReal` / `fmi3SetFloat64`, the
//! experiment of `fmi2SetupExperiment` passed on to `fmi3EnterInitializationMode`, ...), so a
//! host drives either through one API and one state machine.

use std::ffi::{c_void, CString};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use libloading::Library;

use crate::fmi2::ffi::{
    self, Fmi2CallbackFunctions, Fmi2Functions, Fmi2Status, Fmi2ValueReference,
};
use crate::fmi2::{logger, LogRouter, ModelInfo};
use crate::fmi3::ffi::Fmi3Functions;
use crate::fmi3::Environment;
use crate::unpack::{file_uri, library_extension, UnpackLimits, Unpacker};
use crate::FmuError;

/// The standard an FMU implements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Version {
    Fmi2,
    Fmi3,
}

/// The `fmiVersion` of a model description: 2.x or 3.x, anything else refused.
fn fmi_version(xml: &str) -> Result<Version, FmuError> {
    let md: fmi_schema::minimal::MinModelDescription =
        fmi_schema::deserialize(xml).map_err(|e| FmuError::BadModelDescription(format!("{e}")))?;
    if md.fmi_version.starts_with("2.") {
        Ok(Version::Fmi2)
    } else if md.fmi_version.starts_with("3.") {
        Ok(Version::Fmi3)
    } else {
        Err(FmuError::BadModelDescription(format!(
            "fmiVersion is \"{}\": allowed 2.x (FMI 2.0) or 3.x (FMI 3.0)",
            md.fmi_version.escape_default()
        )))
    }
}

/// The functions of the standard the FMU implements.
enum Api {
    Fmi2(Fmi2Functions),
    Fmi3(Fmi3Functions),
}

/// An unpacked, loaded FMU. Instances borrow it, so the library outlives them.
pub struct Fmu {
    info: ModelInfo,
    api: Api,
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
    /// Unpacks `path` into a temporary folder, parses its model description (FMI 2.0 or 3.0, by
    /// its `fmiVersion`) and loads its binary for this platform, with the default
    /// [`UnpackLimits`].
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
        let version = fmi_version(&xml)?;
        let (info, platform) = match version {
            Version::Fmi2 => (
                ModelInfo::parse(&xml)?,
                crate::fmi2::platform_folder().ok_or_else(|| FmuError::NoBinary {
                    expected: "a platform FMI 2.0 names (linux64, darwin64, win64, linux32)".into(),
                    found: "this host's platform has no FMI 2.0 binaries folder".into(),
                })?,
            ),
            Version::Fmi3 => (
                crate::fmi3::description::parse(&xml)?,
                crate::fmi3::platform_folder().ok_or_else(|| FmuError::NoBinary {
                    expected: "a platform FMI 3.0 names (x86_64-linux, aarch64-linux, \
                               x86_64-windows, x86_64-darwin, aarch64-darwin)"
                        .into(),
                    found: "this host's platform has no FMI 3.0 binaries folder".into(),
                })?,
            ),
        };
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
        // SAFETY: the symbols have the signatures of the standard the description declares;
        // `library` is kept in `Fmu` for as long as the table is.
        let api = match version {
            Version::Fmi2 => Api::Fmi2(
                unsafe { Fmi2Functions::resolve(&library) }.map_err(FmuError::MissingFunctions)?,
            ),
            Version::Fmi3 => Api::Fmi3(
                unsafe { Fmi3Functions::resolve(&library) }.map_err(FmuError::MissingFunctions)?,
            ),
        };
        Ok(Fmu {
            info,
            api,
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

    /// `fmi2GetVersion` / `fmi3GetVersion`.
    pub fn version(&self) -> String {
        // SAFETY: returns a static NUL-terminated string per the standard.
        let p = unsafe {
            match &self.api {
                Api::Fmi2(f) => (f.get_version)(),
                Api::Fmi3(f) => (f.get_version)(),
            }
        };
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: non-NULL static string.
            unsafe { std::ffi::CStr::from_ptr(p) }
                .to_string_lossy()
                .into_owned()
        }
    }

    /// Instantiates a Co-Simulation instance whose messages go to `router`.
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
        let (function, component, callbacks) = match &self.api {
            Api::Fmi2(f) => {
                let resources_c = CString::new(file_uri(&self.root.join("resources")))
                    .map_err(|_| bad("resource location"))?;
                let boxed = Box::new(Fmi2CallbackFunctions {
                    logger: Some(logger::callback()),
                    allocate_memory: Some(calloc),
                    free_memory: Some(free),
                    step_finished: None,
                    component_environment: Arc::as_ptr(&router) as *mut c_void,
                });
                // SAFETY: every pointer is valid for the call; `boxed` (boxed, so its address
                // is stable) and `router` are kept in the instance for as long as the FMU may
                // call back.
                let component = unsafe {
                    (f.instantiate)(
                        name_c.as_ptr(),
                        ffi::FMI2_COSIMULATION,
                        guid_c.as_ptr(),
                        resources_c.as_ptr(),
                        &*boxed,
                        ffi::FMI2_FALSE,
                        logging_on as ffi::Fmi2Boolean,
                    )
                };
                ("fmi2Instantiate", component, Callbacks::Fmi2(boxed))
            }
            Api::Fmi3(f) => {
                // FMI 3.0 passes a native path with a trailing separator, not a URI.
                let mut resources = self.root.join("resources").display().to_string();
                resources.push(std::path::MAIN_SEPARATOR);
                let resources_c = CString::new(resources).map_err(|_| bad("resource path"))?;
                let env = Box::new(Environment {
                    router: router.clone(),
                    instance: instance_name.to_string(),
                });
                // SAFETY: every pointer is valid for the call; `env` (boxed, so its address is
                // stable) is kept in the instance for as long as the FMU may call back. No
                // event mode, no early return, no intermediate variables.
                let component = unsafe {
                    (f.instantiate_co_simulation)(
                        name_c.as_ptr(),
                        guid_c.as_ptr(),
                        resources_c.as_ptr(),
                        false,
                        logging_on,
                        false,
                        false,
                        std::ptr::null(),
                        0,
                        crate::fmi3::environment_pointer(&env),
                        Some(crate::fmi3::log_message),
                        None,
                    )
                };
                (
                    "fmi3InstantiateCoSimulation",
                    component,
                    Callbacks::Fmi3(env),
                )
            }
        };
        if component.is_null() {
            return Err(FmuError::Instantiate {
                function,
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
            experiment: (0.0, None),
        })
    }
}

extern "C" {
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// What the FMU may call back through, kept alive (at a stable address) with the instance.
enum Callbacks {
    Fmi2(#[allow(dead_code)] Box<Fmi2CallbackFunctions>),
    Fmi3(#[allow(dead_code)] Box<Environment>),
}

/// Where an instance is in the Co-Simulation state machine, as far as the host drove it
/// successfully (the states FMI 2.0 and FMI 3.0 share for a CS instance without events).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// After instantiation or a reset.
    Instantiated,
    /// After EnterInitializationMode.
    Initialization,
    /// After ExitInitializationMode: steps may be taken, Terminate is legal.
    Stepping,
    /// After Terminate.
    Terminated,
}

/// One Co-Simulation instance. Freed on drop, after Terminate when that call is legal (steps
/// were possible and nothing failed).
pub struct Instance<'a> {
    fmu: &'a Fmu,
    component: *mut c_void,
    _callbacks: Callbacks,
    router: Arc<LogRouter>,
    phase: Phase,
    /// Worst status an FMI call returned since instantiation or the last successful reset:
    /// after Error only Reset, getters and FreeInstance are legal, after Fatal no call at all
    /// (FMI 2.0.4 §2.1.3, FMI 3.0 §2.3.1), so none is made.
    worst: Fmi2Status,
    /// Start and stop time of [`Instance::setup_experiment`], which FMI 3.0 takes in
    /// `fmi3EnterInitializationMode`.
    experiment: (f64, Option<f64>),
}

impl std::fmt::Debug for Instance<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("model", &self.fmu.info.model_name)
            .field("phase", &self.phase)
            .finish()
    }
}

/// Checks that `values` has one value per value reference (a programming error of the host, so
/// an error rather than a panic across the FMU boundary).
fn same_length(function: &'static str, vrs: usize, values: usize) -> Result<(), FmuError> {
    if vrs == values {
        Ok(())
    } else {
        Err(FmuError::BadValue {
            name: function.into(),
            reason: format!("{values} values for {vrs} value references: allowed one each"),
        })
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

    /// Makes the call of `v2` (FMI 2.0) or `v3` (FMI 3.0), named `names[0]` / `names[1]`,
    /// unless an earlier call returned Fatal, and records its status.
    fn call(
        &mut self,
        names: [&'static str; 2],
        v2: impl FnOnce(&Fmi2Functions, *mut c_void) -> Fmi2Status,
        v3: impl FnOnce(&Fmi3Functions, *mut c_void) -> Fmi2Status,
    ) -> Result<(), FmuError> {
        let function = self.name(names);
        self.guard(function)?;
        let status = match &self.fmu.api {
            Api::Fmi2(f) => v2(f, self.component),
            Api::Fmi3(f) => v3(f, self.component),
        };
        self.check(function, status)
    }

    /// The function of `names` (FMI 2.0, FMI 3.0) this instance's standard calls.
    fn name(&self, names: [&'static str; 2]) -> &'static str {
        match self.fmu.api {
            Api::Fmi2(_) => names[0],
            Api::Fmi3(_) => names[1],
        }
    }

    /// Refuses to call `function` after Fatal.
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

    /// `fmi2SetDebugLogging` / `fmi3SetDebugLogging(on, categories)`; an empty list means all
    /// categories.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), FmuError> {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c))
            .collect::<Result<_, _>>()
            .map_err(|_| FmuError::BadValue {
                name: "log category".into(),
                reason: "contains a NUL byte".into(),
            })?;
        let ptrs: Vec<ffi::Fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        let list = if ptrs.is_empty() {
            std::ptr::null()
        } else {
            ptrs.as_ptr()
        };
        // SAFETY: `ptrs` points into `owned`, both alive for the call.
        self.call(
            ["fmi2SetDebugLogging", "fmi3SetDebugLogging"],
            |f, c| unsafe { (f.set_debug_logging)(c, on as ffi::Fmi2Boolean, ptrs.len(), list) },
            |f, c| unsafe { (f.set_debug_logging)(c, on, ptrs.len(), list) },
        )
    }

    /// `fmi2SetupExperiment` with no tolerance and an optional stop time; for FMI 3.0 the times
    /// are kept for `fmi3EnterInitializationMode`, which takes them.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), FmuError> {
        if let Api::Fmi3(_) = self.fmu.api {
            self.guard("fmi3EnterInitializationMode")?;
            self.experiment = (start, stop);
            return Ok(());
        }
        // SAFETY: valid component.
        self.call(
            ["fmi2SetupExperiment", "fmi3EnterInitializationMode"],
            |f, c| unsafe {
                (f.setup_experiment)(
                    c,
                    ffi::FMI2_FALSE,
                    0.0,
                    start,
                    stop.is_some() as ffi::Fmi2Boolean,
                    stop.unwrap_or(0.0),
                )
            },
            |_, _| ffi::status::OK,
        )
    }

    /// `fmi2EnterInitializationMode` / `fmi3EnterInitializationMode` (with the experiment of
    /// [`Instance::setup_experiment`], no tolerance).
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        let (start, stop) = self.experiment;
        // SAFETY: valid component.
        self.call(
            ["fmi2EnterInitializationMode", "fmi3EnterInitializationMode"],
            |f, c| unsafe { (f.enter_initialization_mode)(c) },
            |f, c| unsafe {
                (f.enter_initialization_mode)(
                    c,
                    false,
                    0.0,
                    start,
                    stop.is_some(),
                    stop.unwrap_or(0.0),
                )
            },
        )?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `fmi2ExitInitializationMode` / `fmi3ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        // SAFETY: valid component.
        self.call(
            ["fmi2ExitInitializationMode", "fmi3ExitInitializationMode"],
            |f, c| unsafe { (f.exit_initialization_mode)(c) },
            |f, c| unsafe { (f.exit_initialization_mode)(c) },
        )?;
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)` / `fmi3DoStep` alike. An
    /// FMI 3.0 FMU that asks to end the simulation (`terminateSimulation`) or returns early
    /// (which this host does not allow it to) fails the step with `fmi3Discard`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuError> {
        let mut flags = [false; 3];
        let mut last = t;
        // SAFETY: valid component; the out-pointers are valid for the call.
        self.call(
            ["fmi2DoStep", "fmi3DoStep"],
            |f, c| unsafe { (f.do_step)(c, t, h, ffi::FMI2_TRUE) },
            |f, c| unsafe {
                let [event, terminate, early] = &mut flags;
                (f.do_step)(c, t, h, true, event, terminate, early, &mut last)
            },
        )?;
        let [_, terminate, early] = flags;
        if terminate || early {
            return Err(FmuError::Call {
                function: "fmi3DoStep",
                status: ffi::status::DISCARD,
                messages: format!(
                    "the FMU set {} (last successful time {last} s); this host runs fixed steps to the end{}",
                    if terminate { "terminateSimulation" } else { "earlyReturn" },
                    crate::error::messages_suffix(&self.router.problems())
                ),
            });
        }
        Ok(())
    }

    /// Whether the instance may still be driven (no Error or Fatal so far).
    pub fn is_usable(&self) -> bool {
        self.worst < ffi::status::ERROR
    }

    /// `fmi2Terminate` / `fmi3Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        // SAFETY: valid component.
        self.call(
            ["fmi2Terminate", "fmi3Terminate"],
            |f, c| unsafe { (f.terminate)(c) },
            |f, c| unsafe { (f.terminate)(c) },
        )?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// `fmi2Reset` / `fmi3Reset`: back to the state right after instantiation.
    pub fn reset(&mut self) -> Result<(), FmuError> {
        // SAFETY: valid component.
        self.call(
            ["fmi2Reset", "fmi3Reset"],
            |f, c| unsafe { (f.reset)(c) },
            |f, c| unsafe { (f.reset)(c) },
        )?;
        // A successful reset makes the instance new: an error before it no longer counts.
        self.phase = Phase::Instantiated;
        self.worst = ffi::status::OK;
        self.experiment = (0.0, None);
        Ok(())
    }

    /// `fmi2SetReal` / `fmi3SetFloat64`.
    pub fn set_real(&mut self, vrs: &[Fmi2ValueReference], values: &[f64]) -> Result<(), FmuError> {
        same_length("set_real", vrs.len(), values.len())?;
        let (n, v, p) = (vrs.len(), vrs.as_ptr(), values.as_ptr());
        // SAFETY: both slices have `n` elements.
        self.call(
            ["fmi2SetReal", "fmi3SetFloat64"],
            |f, c| unsafe { (f.set_real)(c, v, n, p) },
            |f, c| unsafe { (f.set_float64)(c, v, n, p, n) },
        )
    }

    /// `fmi2GetReal` / `fmi3GetFloat64`.
    pub fn get_real(
        &mut self,
        vrs: &[Fmi2ValueReference],
        values: &mut [f64],
    ) -> Result<(), FmuError> {
        same_length("get_real", vrs.len(), values.len())?;
        let (n, v, p) = (vrs.len(), vrs.as_ptr(), values.as_mut_ptr());
        // SAFETY: both slices have `n` elements.
        self.call(
            ["fmi2GetReal", "fmi3GetFloat64"],
            |f, c| unsafe { (f.get_real)(c, v, n, p) },
            |f, c| unsafe { (f.get_float64)(c, v, n, p, n) },
        )
    }

    /// `fmi2SetInteger` / `fmi3SetInt32`.
    pub fn set_integer(
        &mut self,
        vrs: &[Fmi2ValueReference],
        values: &[i32],
    ) -> Result<(), FmuError> {
        same_length("set_integer", vrs.len(), values.len())?;
        let (n, v, p) = (vrs.len(), vrs.as_ptr(), values.as_ptr());
        // SAFETY: both slices have `n` elements.
        self.call(
            ["fmi2SetInteger", "fmi3SetInt32"],
            |f, c| unsafe { (f.set_integer)(c, v, n, p) },
            |f, c| unsafe { (f.set_int32)(c, v, n, p, n) },
        )
    }

    /// `fmi2GetInteger` / `fmi3GetInt32`.
    pub fn get_integer(
        &mut self,
        vrs: &[Fmi2ValueReference],
        values: &mut [i32],
    ) -> Result<(), FmuError> {
        same_length("get_integer", vrs.len(), values.len())?;
        let (n, v, p) = (vrs.len(), vrs.as_ptr(), values.as_mut_ptr());
        // SAFETY: both slices have `n` elements.
        self.call(
            ["fmi2GetInteger", "fmi3GetInt32"],
            |f, c| unsafe { (f.get_integer)(c, v, n, p) },
            |f, c| unsafe { (f.get_int32)(c, v, n, p, n) },
        )
    }

    /// `fmi2SetBoolean` / `fmi3SetBoolean`.
    pub fn set_boolean(
        &mut self,
        vrs: &[Fmi2ValueReference],
        values: &[bool],
    ) -> Result<(), FmuError> {
        same_length("set_boolean", vrs.len(), values.len())?;
        let (n, v) = (vrs.len(), vrs.as_ptr());
        // FMI 2.0's Booleans are ints: converted in a stack buffer for short lists (a host sets
        // a few per step), as `get_boolean` reads them, so the step does not allocate.
        let mut small = [ffi::FMI2_FALSE; 8];
        let mut large = Vec::new();
        let raw: &mut [_] = match self.fmu.api {
            Api::Fmi3(_) => &mut small[..0],
            Api::Fmi2(_) if n <= small.len() => &mut small[..n],
            Api::Fmi2(_) => {
                large.resize(n, ffi::FMI2_FALSE);
                &mut large
            }
        };
        for (r, &b) in raw.iter_mut().zip(values) {
            *r = b as ffi::Fmi2Boolean;
        }
        let raw = raw.as_ptr();
        // SAFETY: the slices have `n` elements (`fmi3Boolean` is C's bool, as Rust's).
        self.call(
            ["fmi2SetBoolean", "fmi3SetBoolean"],
            |f, c| unsafe { (f.set_boolean)(c, v, n, raw) },
            |f, c| unsafe { (f.set_boolean)(c, v, n, values.as_ptr(), n) },
        )
    }

    /// `fmi2GetBoolean` / `fmi3GetBoolean`.
    pub fn get_boolean(
        &mut self,
        vrs: &[Fmi2ValueReference],
        values: &mut [bool],
    ) -> Result<(), FmuError> {
        same_length("get_boolean", vrs.len(), values.len())?;
        let (n, v) = (vrs.len(), vrs.as_ptr());
        if let Api::Fmi3(_) = self.fmu.api {
            let p = values.as_mut_ptr();
            // SAFETY: both slices have `n` elements (`fmi3Boolean` is C's bool, as Rust's).
            return self.call(
                ["fmi2GetBoolean", "fmi3GetBoolean"],
                |_, _| ffi::status::ERROR,
                |f, c| unsafe { (f.get_boolean)(c, v, n, p, n) },
            );
        }
        // The host reads one Boolean per step: a stack buffer for short lists, so the step
        // does not allocate.
        let mut small = [ffi::FMI2_FALSE; 8];
        let mut large = Vec::new();
        let raw: &mut [_] = if n <= small.len() {
            &mut small[..n]
        } else {
            large.resize(n, ffi::FMI2_FALSE);
            &mut large
        };
        let p = raw.as_mut_ptr();
        // SAFETY: both slices have `n` elements.
        self.call(
            ["fmi2GetBoolean", "fmi3GetBoolean"],
            |f, c| unsafe { (f.get_boolean)(c, v, n, p) },
            |_, _| ffi::status::ERROR,
        )?;
        for (v, r) in values.iter_mut().zip(raw.iter()) {
            *v = *r != ffi::FMI2_FALSE;
        }
        Ok(())
    }
}

impl Instance<'_> {
    /// The instance's state as bytes: `GetFMUState`, `SerializedFMUStateSize`,
    /// `SerializeFMUState`, `FreeFMUState` of the instance's standard. The bytes belong to this
    /// FMU (same binary) and go back in with [`Instance::restore_state`].
    pub fn save_state(&mut self) -> Result<Vec<u8>, FmuError> {
        let mut state: *mut c_void = std::ptr::null_mut();
        let out: *mut *mut c_void = &mut state;
        // SAFETY: valid component and out-pointer.
        self.call(
            ["fmi2GetFMUstate", "fmi3GetFMUState"],
            |f, c| unsafe { (f.get_fmu_state)(c, out) },
            |f, c| unsafe { (f.get_fmu_state)(c, out) },
        )?;
        let saved = self.serialize(state);
        self.free_state(state)?;
        saved
    }

    fn serialize(&mut self, state: *mut c_void) -> Result<Vec<u8>, FmuError> {
        let mut size = 0usize;
        let out: *mut usize = &mut size;
        // SAFETY: valid component, a state it returned, and an out-pointer.
        self.call(
            ["fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"],
            |f, c| unsafe { (f.serialized_fmu_state_size)(c, state, out) },
            |f, c| unsafe { (f.serialized_fmu_state_size)(c, state, out) },
        )?;
        let mut bytes = vec![0u8; size];
        let p = bytes.as_mut_ptr();
        // SAFETY: `bytes` has the `size` bytes the FMU asked for.
        self.call(
            ["fmi2SerializeFMUstate", "fmi3SerializeFMUState"],
            |f, c| unsafe { (f.serialize_fmu_state)(c, state, p.cast(), size) },
            |f, c| unsafe { (f.serialize_fmu_state)(c, state, p, size) },
        )?;
        Ok(bytes)
    }

    fn free_state(&mut self, mut state: *mut c_void) -> Result<(), FmuError> {
        let handle: *mut *mut c_void = &mut state;
        // SAFETY: valid component and a state it returned, freed once.
        self.call(
            ["fmi2FreeFMUstate", "fmi3FreeFMUState"],
            |f, c| unsafe { (f.free_fmu_state)(c, handle) },
            |f, c| unsafe { (f.free_fmu_state)(c, handle) },
        )
    }

    /// Puts the instance back into the state `bytes` of [`Instance::save_state`] describe:
    /// `DeserializeFMUState`, `SetFMUState`, `FreeFMUState`. Bytes the FMU does not accept are
    /// refused by it (an error naming the call, with its message).
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<(), FmuError> {
        let mut state: *mut c_void = std::ptr::null_mut();
        let out: *mut *mut c_void = &mut state;
        let (p, n) = (bytes.as_ptr(), bytes.len());
        // SAFETY: `bytes` is valid for `n` bytes; valid component and out-pointer.
        self.call(
            ["fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"],
            |f, c| unsafe { (f.deserialize_fmu_state)(c, p.cast(), n, out) },
            |f, c| unsafe { (f.deserialize_fmu_state)(c, p, n, out) },
        )?;
        // SAFETY: valid component and the state it just made.
        let set = self.call(
            ["fmi2SetFMUstate", "fmi3SetFMUState"],
            |f, c| unsafe { (f.set_fmu_state)(c, state) },
            |f, c| unsafe { (f.set_fmu_state)(c, state) },
        );
        let freed = self.free_state(state);
        set.and(freed)
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if self.worst == ffi::status::FATAL {
            // The standard allows no further call at all: leak the instance.
            return;
        }
        // Terminate is legal only after initialization (stepping): never in initialization
        // mode, after Terminate, or in the error state.
        let terminate = self.phase == Phase::Stepping && self.worst < ffi::status::ERROR;
        // SAFETY: valid component, freed exactly once; errors here have nowhere to go.
        unsafe {
            match &self.fmu.api {
                Api::Fmi2(f) => {
                    if terminate {
                        (f.terminate)(self.component);
                    }
                    (f.free_instance)(self.component);
                }
                Api::Fmi3(f) => {
                    if terminate {
                        (f.terminate)(self.component);
                    }
                    (f.free_instance)(self.component);
                }
            }
        }
    }
}
