//! The parts of an FMI 3.0 `modelDescription.xml` the host uses, read with `fmi-schema` into the
//! same [`ModelInfo`] an FMI 2.0 description gives: `Float64` is a Real, `Int32` an Integer,
//! `Boolean` a Boolean, so a host connects either version's variables by name alike.

use std::collections::BTreeMap;

use fmi_schema::fmi2::{Causality, Variability};
use fmi_schema::fmi3::{
    self as md3, AbstractVariableTrait, Fmi3ModelDescription, InitializableVariableTrait,
};

use crate::fmi2::description::{
    check_fmi_version, check_model_identifier, co_simulation, insert_variable, ModelInfo, VarType,
    VariableInfo,
};
use crate::FmuError;

/// FMI 3.0 causality in FMI 2.0's terms: a structural parameter is a parameter to a host that
/// never changes array sizes; `dependent` has no FMI 2.0 counterpart and is refused.
fn causality(c: md3::Causality, name: &str) -> Result<Causality, FmuError> {
    Ok(match c {
        md3::Causality::Parameter | md3::Causality::StructuralParameter => Causality::Parameter,
        md3::Causality::CalculatedParameter => Causality::CalculatedParameter,
        md3::Causality::Input => Causality::Input,
        md3::Causality::Output => Causality::Output,
        md3::Causality::Local => Causality::Local,
        md3::Causality::Independent => Causality::Independent,
        md3::Causality::Dependent => {
            return Err(FmuError::BadModelDescription(format!(
                "variable `{name}` has causality \"dependent\": allowed parameter, \
                 calculatedParameter, structuralParameter, input, output, local, independent"
            )))
        }
    })
}

fn variability(v: md3::Variability) -> Variability {
    match v {
        md3::Variability::Constant => Variability::Constant,
        md3::Variability::Fixed => Variability::Fixed,
        md3::Variability::Tunable => Variability::Tunable,
        md3::Variability::Discrete => Variability::Discrete,
        md3::Variability::Continuous => Variability::Continuous,
    }
}

/// The one start value of a scalar, if declared (an array's start is not the host's business).
fn scalar_start<T: Copy>(start: Option<&[T]>) -> Option<T> {
    match start {
        Some([one]) => Some(*one),
        _ => None,
    }
}

/// Parses an FMI 3.0 model description; refuses other versions, FMUs without Co-Simulation and
/// variables of types the host cannot drive (only Float64, Int32 and Boolean are read; others are
/// listed by name in the error when the host asks for them, see [`ModelInfo::variable`]).
pub fn parse(xml: &str) -> Result<ModelInfo, FmuError> {
    let md: Fmi3ModelDescription =
        fmi_schema::deserialize(xml).map_err(|e| FmuError::BadModelDescription(format!("{e}")))?;
    check_fmi_version(&md.fmi_version, "3.", "expected 3.x here")?;
    let cs = co_simulation(md.co_simulation.as_ref())?;
    check_model_identifier(&cs.model_identifier)?;
    let mut variables = BTreeMap::new();
    for v in &md.model_variables.variables {
        let (var_type, start_real, start_integer) = match v {
            md3::Variable::Float64(f) => (VarType::Real, scalar_start(f.start()), None),
            md3::Variable::Int32(i) => (VarType::Integer, None, scalar_start(i.start())),
            md3::Variable::Boolean(_) => (VarType::Boolean, None, None),
            md3::Variable::String(_) => (VarType::String, None, None),
            // Types FMI 2.0 lacks: not listed, so a host asking for one by name is told it is
            // missing rather than handed a value of the wrong width.
            _ => continue,
        };
        let a: &dyn AbstractVariableTrait = match v {
            md3::Variable::Float64(f) => f,
            md3::Variable::Int32(i) => i,
            md3::Variable::Boolean(b) => b,
            md3::Variable::String(s) => s,
            _ => continue,
        };
        let name = a.name().to_string();
        let info = VariableInfo {
            name: name.clone(),
            value_reference: a.value_reference(),
            var_type,
            causality: causality(a.causality(), &name)?,
            variability: variability(a.variability()),
            start_real,
            start_integer,
        };
        insert_variable(&mut variables, info)?;
    }
    Ok(ModelInfo {
        fmi_version: md.fmi_version.clone(),
        model_name: md.model_name.clone(),
        guid: md.instantiation_token.clone(),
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
