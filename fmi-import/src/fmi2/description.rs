//! The parts of an FMI 2.0 `modelDescription.xml` the host uses, read with `fmi-schema`, and the
//! version-neutral [`ModelInfo`] they go into.

use std::collections::BTreeMap;

use fmi_schema::fmi2::{Causality, Fmi2ModelDescription, ScalarVariableElement, Variability};

use super::ffi::Fmi2ValueReference;
use crate::FmuError;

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

/// The parts of `modelDescription.xml` the host uses, for FMI 2.0 and FMI 3.0 alike (an FMI 3.0
/// description is read into the same fields by `crate::fmi3::description`).
#[derive(Debug, Clone)]
pub struct ModelInfo {
    /// `fmiVersion` (`2.0`, `3.0`).
    pub fmi_version: String,
    /// `modelName`.
    pub model_name: String,
    /// `guid` (FMI 2.0) or `instantiationToken` (FMI 3.0), passed to the instantiation.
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
        check_fmi_version(&md.fmi_version, "2.", "this host imports FMI 2.0")?;
        let cs = co_simulation(md.co_simulation.as_ref())?;
        check_model_identifier(&cs.model_identifier)?;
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
            insert_variable(&mut variables, info)?;
        }
        Ok(ModelInfo {
            fmi_version: md.fmi_version.clone(),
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

/// Refuses an `fmiVersion` that does not start with `major`; `expected` says what is imported.
pub(crate) fn check_fmi_version(found: &str, major: &str, expected: &str) -> Result<(), FmuError> {
    if found.starts_with(major) {
        Ok(())
    } else {
        Err(FmuError::BadModelDescription(format!(
            "fmiVersion is \"{found}\", {expected}"
        )))
    }
}

/// The `<CoSimulation>` element, or the error that this host imports Co-Simulation FMUs only.
pub(crate) fn co_simulation<T>(element: Option<&T>) -> Result<&T, FmuError> {
    element.ok_or_else(|| {
        FmuError::BadModelDescription(
            "no <CoSimulation> element: this host imports Co-Simulation FMUs".into(),
        )
    })
}

/// Refuses a `modelIdentifier` that is not a C identifier: it names the binary that is loaded.
pub(crate) fn check_model_identifier(id: &str) -> Result<(), FmuError> {
    if is_c_identifier(id) {
        return Ok(());
    }
    Err(FmuError::BadModelDescription(format!(
        "modelIdentifier \"{}\" is not a C identifier (ASCII letters, digits and `_`, not starting with a digit): it names the binary binaries/<platform>/<modelIdentifier>.<ext>, and nothing else may be loaded",
        id.escape_default()
    )))
}

/// Adds `info` under its name; a name that appears twice is refused.
pub(crate) fn insert_variable(
    variables: &mut BTreeMap<String, VariableInfo>,
    info: VariableInfo,
) -> Result<(), FmuError> {
    let name = info.name.clone();
    if variables.insert(name.clone(), info).is_some() {
        return Err(FmuError::BadModelDescription(format!(
            "variable name `{name}` appears twice"
        )));
    }
    Ok(())
}

/// Whether `s` is a C identifier, as FMI 2.0.4 §2.2.1 requires of `modelIdentifier`.
pub fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}
