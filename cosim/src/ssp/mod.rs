//! SSP 1.0 (System Structure and Parameterization): the closed loop of controller, plant and
//! reference FMUs as one archive any SSP tool runs, written from a scenario, and a master that
//! runs such an archive here.
//!
//! An archive holds `SystemStructure.ssd` (one system with the three components, every input
//! connector connected from another component's output — no system-level connectors, which some
//! tools reject), the FMUs under `resources/`, and the scenario's parameter set twice: as
//! `resources/<Name>.ssv` bound to the system (names `component.variable`; what fmpy is handed)
//! and split per component, inline in each component's `ssd:ParameterBindings` (names relative
//! to the component; what libcosim applies). The reader takes both kinds, inline or from an
//! `.ssv`, and refuses a parameter bound at both levels to different values.
//!
//! Every archive entry is read under the unpack limits of FMU import
//! ([`fmi_import::UnpackLimits`]): streamed through a cap, never read whole first; symbolic
//! links are not read. A run whose step does not advance the clock or whose step count or
//! record is absurd ([`MAX_RUN_STEPS`], [`MAX_RECORDED_VALUES`]) is refused before it starts.
//!
//! Three masters, all at a fixed communication step h:
//! - [`Master::Jacobi`], exactly fmpy's `simulate_ssp`: every connector starts at 0.0 and no value
//!   moves at initialization; per step every component gets its inputs, steps from t, and gives
//!   its outputs, then values move along the connections; t is a running sum of h while
//!   t < stop. A command thus acts one step later than in the built-in run.
//! - [`Master::InitializedJacobi`], libcosim's fixed-step algorithm: in initialization mode, one
//!   round per component of every component taking its inputs and giving its outputs, values
//!   moving after each round; after initialization every output moves once more; then per step t_i = start + i·h every component
//!   steps with the inputs as they are, and only then do values move. Its first step equals the
//!   Gauss–Seidel one; later ones see the plant's state one step late, as in fmpy's.
//! - [`Master::GaussSeidel`]: after initialization every connector holds its component's output;
//!   per step t_i = start + i·h the components step in the order of the SSD, each taking its
//!   inputs from the outputs as they are at that moment — with the order controller, plant,
//!   reference of the generated archives this is the built-in run's sequence (state at t →
//!   controller → command → plant over [t, t + h)).

use crate::contract::StartValue;
use fmi_import::FmuError;

mod master;
mod read;
mod scenario_map;
mod write;

pub use master::*;
pub use scenario_map::*;
pub use write::*;

/// The SSD namespaces.
const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// Something went wrong reading, writing or running an SSP.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    /// The archive or its XML is not what this module reads.
    #[error("{path}: {message}")]
    Format {
        /// The archive or entry.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A component FMU failed.
    #[error("component `{component}`: {source}")]
    Fmu {
        /// Component name.
        component: String,
        /// The FMU error.
        source: FmuError,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// A scenario cannot be expressed with the three FMUs.
    #[error("{0}")]
    Scenario(String),
}

fn format_err(path: &str, message: impl Into<String>) -> SspError {
    SspError::Format {
        path: path.to_string(),
        message: message.into(),
    }
}

/// Direction of a connector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorKind {
    /// Set by the master.
    Input,
    /// Read by the master.
    Output,
}

/// One connector of a component.
#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    /// The FMU variable's name.
    pub name: String,
    /// Input or output.
    pub kind: ConnectorKind,
}

/// One component: an FMU inside the archive.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// Element name.
    pub name: String,
    /// Path of the FMU inside the archive (`resources/X.fmu`).
    pub source: String,
    /// Its connectors, in file order.
    pub connectors: Vec<Connector>,
}

/// One connection from an output connector to an input connector.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Connection {
    /// Start element and connector.
    pub from: (String, String),
    /// End element and connector.
    pub to: (String, String),
}

/// A parameter of the bound parameter set: `component.variable` and its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Full name, `component.variable`.
    pub name: String,
    /// Value.
    pub value: StartValue,
}

/// The parts of an SSD this module reads.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemStructure {
    /// `name` of the SSD.
    pub name: String,
    /// Components, in file order.
    pub components: Vec<Component>,
    /// Connections.
    pub connections: Vec<Connection>,
    /// The bound parameter set (inline or from an `.ssv` in the archive).
    pub parameters: Vec<Parameter>,
    /// `DefaultExperiment` start and stop time, s.
    pub start_time: f64,
    /// Stop time, s (None if the SSD sets none).
    pub stop_time: Option<f64>,
}

/// The master algorithm of [`run`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Master {
    /// fmpy's: all step, then values move (see the module docs).
    Jacobi,
    /// libcosim's: Jacobi after one exchange of the initialized outputs (see the module docs).
    InitializedJacobi,
    /// Components step in SSD order, each with the latest outputs.
    GaussSeidel,
}

impl std::str::FromStr for Parameter {
    type Err = String;
    /// `component.variable=value`: `true`/`false` a Boolean, a whole number an Integer (also
    /// accepted by a Real variable), any other number a Real.
    fn from_str(s: &str) -> Result<Self, String> {
        let Some((name, text)) = s.split_once('=') else {
            return Err(format!("`{s}` is not `component.variable=value`"));
        };
        let (name, text) = (name.trim(), text.trim());
        if !name.contains('.') {
            return Err(format!("`{name}` is not `component.variable`"));
        }
        let value = match text {
            "true" => StartValue::Boolean(true),
            "false" => StartValue::Boolean(false),
            _ => match text.parse::<i64>() {
                Ok(i) => StartValue::Integer(i),
                Err(_) => match text.parse::<f64>() {
                    Ok(x) if x.is_finite() => StartValue::Real(x),
                    _ => {
                        return Err(format!(
                        "`{name}` = `{text}`: allowed true, false, an integer or a finite number"
                    ))
                    }
                },
            },
        };
        Ok(Parameter {
            name: name.to_string(),
            value,
        })
    }
}

impl std::str::FromStr for Master {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "jacobi" => Ok(Master::Jacobi),
            "initialized-jacobi" | "initialized_jacobi" => Ok(Master::InitializedJacobi),
            "gauss-seidel" | "gauss_seidel" | "gs" => Ok(Master::GaussSeidel),
            _ => Err(format!(
                "unknown master `{s}`: allowed jacobi, initialized-jacobi, gauss-seidel"
            )),
        }
    }
}

/// Element names of the three components.
pub const CONTROLLER: &str = "controller";
/// The plant component.
pub const PLANT: &str = "plant";
/// The reference component.
pub const REFERENCE: &str = "reference";
