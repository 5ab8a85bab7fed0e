//! FMI 2.0 Co-Simulation importer: unpacks a `.fmu`, reads its `modelDescription.xml` (with
//! `fmi-schema`), loads `binaries/linux64/<modelIdentifier>.so` (with `libloading`), resolves
//! the 34 functions and drives instances. Knows nothing of quadrotors: the controller's
//! variable contract lives in [`contract`].

pub mod contract;
pub mod ffi;
pub mod logger;

use std::collections::BTreeMap;
use std::ffi::{c_void, CString};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use fmi_schema::fmi2::{Causality, Fmi2ModelDescription, ScalarVariableElement, Variability};
use libloading::Library;

use ffi::{Fmi2CallbackFunctions, Fmi2Component, Fmi2Functions, Fmi2Status, Fmi2ValueReference};
pub use logger::{LogRecord, LogRouter};

/// Everything that can go wrong importing or driving an FMU; each message says what to do.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// The file is missing or unreadable.
    #[error("cannot read FMU `{path}`: {source}")]
    Io {
        /// The path given.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not a zip archive.
    #[error("`{path}` is not an FMU: not a zip archive ({reason})")]
    NotAZip {
        /// The path given.
        path: PathBuf,
        /// What the zip reader said.
        reason: String,
    },
    /// The archive has no `modelDescription.xml` at its root.
    #[error("`{path}` is not an FMU: no modelDescription.xml at the archive root")]
    NoModelDescription {
        /// The path given.
        path: PathBuf,
    },
    /// `modelDescription.xml` could not be parsed or is not FMI 2.0 Co-Simulation.
    #[error("invalid modelDescription.xml: {0}")]
    BadModelDescription(String),
    /// No binary for this platform in the archive.
    #[error("the FMU has no binary for this platform: expected `{expected}` in the archive (found: {found})")]
    NoBinary {
        /// The archive path expected.
        expected: String,
        /// The binaries present, comma-separated, or "none".
        found: String,
    },
    /// The shared library could not be loaded.
    #[error("cannot load the FMU binary `{path}`: {reason}")]
    Load {
        /// Unpacked path of the binary.
        path: PathBuf,
        /// What the dynamic loader said.
        reason: String,
    },
    /// Some of the 34 FMI 2.0 functions are not exported.
    #[error("the FMU binary does not export the FMI 2.0 function(s): {}", .0.join(", "))]
    MissingFunctions(Vec<&'static str>),
    /// Contract variables absent from the model description.
    #[error("the FMU lacks the variable(s) the host connects by name: {}", .0.join(", "))]
    MissingVariables(Vec<String>),
    /// A variable exists but with the wrong type or causality.
    #[error("FMU variable `{name}`: expected {expected}, found {found}")]
    WrongVariable {
        /// Variable name.
        name: String,
        /// What the host needs.
        expected: String,
        /// What the model description declares.
        found: String,
    },
    /// `fmi2Instantiate` returned NULL.
    #[error("fmi2Instantiate failed for `{instance}`{}", messages_suffix(.messages))]
    Instantiate {
        /// Instance name.
        instance: String,
        /// FMU log messages at warning or worse.
        messages: String,
    },
    /// An FMI call returned fmi2Discard, fmi2Error, fmi2Fatal or fmi2Pending.
    #[error("{function} returned {}{}", ffi::status::name(*.status), messages_suffix(.messages))]
    Call {
        /// The FMI function.
        function: &'static str,
        /// The status returned.
        status: Fmi2Status,
        /// FMU log messages at warning or worse.
        messages: String,
    },
    /// An archive entry, or the whole unpacked FMU, is larger than the importer accepts.
    #[error("`{path}`: {what} unpacks to more than {limit} bytes, the limit {name} (a zip bomb, or raise the limit with `Fmu::load_with_limits`)")]
    TooLarge {
        /// The archive.
        path: PathBuf,
        /// The entry (or "the FMU" for the total).
        what: String,
        /// The limit, bytes.
        limit: u64,
        /// Which limit (`UnpackLimits::max_entry_bytes` or `max_total_bytes`).
        name: &'static str,
    },
    /// A call was not made because an earlier one returned fmi2Fatal.
    #[error("{function} not called: an earlier call returned fmi2Fatal, after which FMI 2.0 allows no call to the instance")]
    AfterFatal {
        /// The FMI function that was not called.
        function: &'static str,
    },
    /// A value given for a variable has the wrong type or is out of range.
    #[error("FMU variable `{name}`: {reason}")]
    BadValue {
        /// Variable name.
        name: String,
        /// What is wrong.
        reason: String,
    },
}

fn messages_suffix(messages: &str) -> String {
    if messages.is_empty() {
        String::new()
    } else {
        format!("; FMU log:\n{messages}")
    }
}

/// Type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer`.
    Integer,
    /// `fmi2Boolean`.
    Boolean,
    /// `fmi2String`.
    String,
    /// Enumeration (an `fmi2Integer` on the wire).
    Enumeration,
}

/// What the host needs to know of one scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableInfo {
    /// Full name, e.g. `omega_cmd[3]`.
    pub name: String,
    /// Value reference.
    pub value_reference: Fmi2ValueReference,
    /// Type.
    pub var_type: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability (FMI's default is continuous).
    pub variability: Variability,
    /// Declared start value of a Real, if any.
    pub start_real: Option<f64>,
    /// Declared start value of an Integer, if any.
    pub start_integer: Option<i32>,
}

/// The parts of `modelDescription.xml` the host uses.
#[derive(Debug, Clone)]
pub struct ModelInfo {
    /// `modelName`.
    pub model_name: String,
    /// `guid`, passed to `fmi2Instantiate`.
    pub guid: String,
    /// Co-Simulation `modelIdentifier` (the binary's file stem).
    pub model_identifier: String,
    /// `DefaultExperiment/@stepSize`, s.
    pub default_step: Option<f64>,
    /// Variables by name.
    pub variables: BTreeMap<String, VariableInfo>,
    /// `<LogCategories>` names, in file order.
    pub log_categories: Vec<String>,
}

impl ModelInfo {
    /// Parses a model description; refuses non-2.0 and Model-Exchange-only FMUs.
    pub fn parse(xml: &str) -> Result<Self, FmuError> {
        let md: Fmi2ModelDescription = xml
            .parse()
            .map_err(|e| FmuError::BadModelDescription(format!("{e}")))?;
        if !md.fmi_version.starts_with("2.") {
            return Err(FmuError::BadModelDescription(format!(
                "fmiVersion is \"{}\", this host imports FMI 2.0",
                md.fmi_version
            )));
        }
        let cs = md.co_simulation.as_ref().ok_or_else(|| {
            FmuError::BadModelDescription(
                "no <CoSimulation> element: this host imports Co-Simulation FMUs".into(),
            )
        })?;
        if !is_c_identifier(&cs.model_identifier) {
            return Err(FmuError::BadModelDescription(format!(
                "modelIdentifier \"{}\" is not a C identifier (ASCII letters, digits and `_`, not starting with a digit): it names the binary binaries/<platform>/<modelIdentifier>.<ext>, and nothing else may be loaded",
                cs.model_identifier.escape_default()
            )));
        }
        let mut variables = BTreeMap::new();
        for v in &md.model_variables.variables {
            let (var_type, start_real, start_integer) = match &v.elem {
                ScalarVariableElement::Real(r) => (VarType::Real, r.start, None),
                ScalarVariableElement::Integer(i) => (VarType::Integer, None, i.start),
                ScalarVariableElement::Boolean(_) => (VarType::Boolean, None, None),
                ScalarVariableElement::String => (VarType::String, None, None),
                ScalarVariableElement::Enumeration => (VarType::Enumeration, None, None),
            };
            let info = VariableInfo {
                name: v.name.clone(),
                value_reference: v.value_reference,
                var_type,
                causality: v.causality.clone(),
                variability: v.variability.unwrap_or_default(),
                start_real,
                start_integer,
            };
            if variables.insert(v.name.clone(), info).is_some() {
                return Err(FmuError::BadModelDescription(format!(
                    "variable name `{}` appears twice",
                    v.name
                )));
            }
        }
        Ok(ModelInfo {
            model_name: md.model_name.clone(),
            guid: md.guid.clone(),
            model_identifier: cs.model_identifier.clone(),
            default_step: md.default_experiment.as_ref().and_then(|d| d.step_size),
            variables,
            log_categories: md
                .log_categories
                .as_ref()
                .map(|c| c.categories.iter().map(|c| c.name.clone()).collect())
                .unwrap_or_default(),
        })
    }

    /// A variable by name.
    pub fn variable(&self, name: &str) -> Option<&VariableInfo> {
        self.variables.get(name)
    }
}

/// Whether `s` is a C identifier, as FMI 2.0.4 §2.2.1 requires of `modelIdentifier`.
pub fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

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

fn library_extension() -> &'static str {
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
            let mut found: Vec<String> = archive
                .file_names()
                .filter_map(|n| n.ok().map(|n| n.into_owned()))
                .filter(|n| n.starts_with("binaries/") && !n.ends_with('/'))
                .collect();
            found.sort();
            return Err(FmuError::NoBinary {
                expected: rel,
                found: if found.is_empty() {
                    "none".into()
                } else {
                    found.join(", ")
                },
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

/// Reads entries of an FMU archive by exact name, within the size limits.
struct Unpacker<'a> {
    archive: &'a mut zip::ZipArchive<File>,
    archive_path: &'a Path,
    root: &'a Path,
    limits: UnpackLimits,
    total: u64,
}

impl Unpacker<'_> {
    fn not_a_zip(&self, reason: String) -> FmuError {
        FmuError::NotAZip {
            path: self.archive_path.to_path_buf(),
            reason,
        }
    }

    /// The bytes of regular file `name`, or None when the archive has no such file.
    fn read_entry(&mut self, name: &str) -> Result<Option<Vec<u8>>, FmuError> {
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
    fn extract_entry(&mut self, name: &str) -> Result<bool, FmuError> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uri_escapes_reserved_characters() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/c%d/resources")),
            "file:///tmp/a%20b/c%25d/resources"
        );
    }
}
